// The seed simulator's approach check: rays through the tool's outline against the scene.
#include "mechsearch/sim/approach_check.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"

#include "mechsearch/sim/heap.h"

namespace mechsearch {
namespace {

class ApproachCheckTest : public testing::MujocoTest {
 protected:
  // upright boxes of the given sizes centred at (x, 0) on the bin floor
  static HeapSim Boxes(const std::vector<Eigen::Vector3d>& sizes, const std::vector<double>& x) {
    std::vector<ObjectModel> models;
    std::vector<Eigen::Vector3d> positions;
    for (size_t i = 0; i < sizes.size(); ++i) {
      models.push_back(testing::BoxObject("box" + std::to_string(i), sizes[i], 400));
      positions.emplace_back(x[i], 0, sizes[i].z() / 2 + 0.001);
    }
    return HeapSim(SceneFromPoses(
        std::move(models), positions,
        std::vector<Eigen::Quaterniond>(sizes.size(), Eigen::Quaterniond::Identity())));
  }
  static Action Suction(const Eigen::Vector3d& point) {
    Action a;
    a.primitive = Primitive::kSuction;
    a.valid = true;
    a.position = point;
    a.direction = {0, 0, -1};
    return a;
  }
  // fingers closing along x, coming straight down (or along `approach`)
  static Action Jaw(const Eigen::Vector3d& centre,
                    const Eigen::Vector3d& approach = Eigen::Vector3d(0, 0, -1)) {
    Action a;
    a.primitive = Primitive::kParallelJaw;
    a.valid = true;
    a.position = centre;
    a.direction = {1, 0, 0};
    a.approach = approach;
    return a;
  }
};

TEST_F(ApproachCheckTest, SuctionOnAFreeTopFaceIsClear) {
  const HeapSim sim = Boxes({{0.06, 0.06, 0.06}}, {0});
  EXPECT_EQ(ApproachCollision(sim, Suction({0.01, 0.01, 0.061}), 0), "");
}

TEST_F(ApproachCheckTest, TheCupsAxisMustMeetTheGoalFirstAtThePoint) {
  // a low goal and a tall neighbour (x 0.08-0.12)
  const HeapSim sim = Boxes({{0.04, 0.04, 0.03}, {0.04, 0.04, 0.08}}, {0, 0.1});
  EXPECT_EQ(ApproachCollision(sim, Suction({0, 0, 0.031}), 0), "");
  // a point in the air beside the goal, one under the neighbour's top, one inside the goal
  EXPECT_EQ(ApproachCollision(sim, Suction({0.05, 0, 0.031}), 0),
            "the cup's axis misses the goal object");
  EXPECT_EQ(ApproachCollision(sim, Suction({0.085, 0, 0.031}), 0), "the cup's axis meets object 1");
  EXPECT_EQ(ApproachCollision(sim, Suction({0, 0, 0.015}), 0),
            "the cup's axis meets the goal object early");
}

TEST_F(ApproachCheckTest, SuctionWhoseLipOverhangsOntoANeighbourIsBlocked) {
  // a taller neighbour 4 mm from the goal's edge: the lip (7.5 mm) meets its top first
  const HeapSim sim = Boxes({{0.04, 0.04, 0.03}, {0.04, 0.04, 0.05}}, {0, 0.044});
  EXPECT_EQ(ApproachCollision(sim, Suction({0.017, 0, 0.031}), 0), "the cup's lip meets object 1");
  EXPECT_EQ(ApproachCollision(sim, Suction({-0.01, 0, 0.031}), 0), "");
}

TEST_F(ApproachCheckTest, TheMarginGrowsOrThinsTheCupsLip) {
  // the neighbour of the overhang case spans x 0.024-0.064
  const HeapSim sim = Boxes({{0.04, 0.04, 0.03}, {0.04, 0.04, 0.05}}, {0, 0.044});
  ApproachCheckConfig thin, wide;
  thin.margin = -0.005;  // a 2.5 mm ring reaches x 0.0195
  wide.margin = 0.04;    // a 47.5 mm ring from x -0.01 reaches x 0.0375
  EXPECT_EQ(ApproachCollision(sim, Suction({0.017, 0, 0.031}), 0, thin), "");
  EXPECT_EQ(ApproachCollision(sim, Suction({-0.01, 0, 0.031}), 0, wide),
            "the cup's lip meets object 1");
  EXPECT_EQ(ApproachCollision(sim, Suction({-0.01, 0, 0.031}), 0), "");
}

TEST_F(ApproachCheckTest, AWideMarginsRingHasNoGapsAPoleCanStandIn) {
  // a 3 cm goal, and a 7 mm pole standing on the floor on the 27.5 mm ring of a 20 mm margin,
  // at 16 angles: 8 rays on that ring are 22 mm apart and would miss most of them
  ApproachCheckConfig wide;
  wide.margin = 0.02;
  const double ring = 0.0075 + wide.margin;
  for (int i = 0; i < 16; ++i) {
    const double phi = 2 * 3.14159265358979 * i / 16;
    std::vector<ObjectModel> models = {testing::BoxObject("goal", {0.03, 0.03, 0.03}, 400),
                                       testing::BoxObject("pole", {0.007, 0.007, 0.06}, 400)};
    const std::vector<Eigen::Vector3d> at = {{0, 0, 0.016},
                                             {ring * std::cos(phi), ring * std::sin(phi), 0.031}};
    const HeapSim sim(SceneFromPoses(
        std::move(models), at, std::vector<Eigen::Quaterniond>(2, Eigen::Quaterniond::Identity())));
    EXPECT_EQ(ApproachCollision(sim, Suction({0, 0, 0.031}), 0, wide),
              "the cup's lip meets object 1")
        << "pole at " << 360.0 * i / 16 << " degrees";
    EXPECT_EQ(ApproachCollision(sim, Suction({0, 0, 0.031}), 0), "") << "the cup alone clears it";
  }
}

TEST_F(ApproachCheckTest, TheMarginThickensTheFingersOutwards) {
  // the right finger's outer face is at x 0.033, a neighbour's near side at 0.04
  const HeapSim sim = Boxes({{0.03, 0.03, 0.06}, {0.04, 0.04, 0.04}}, {0, 0.06});
  ApproachCheckConfig wide;
  wide.margin = 0.01;
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.04}), 0), "");
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.04}), 0, wide), "a finger meets object 1");
  // the inner faces stay: the goal still fits between them
  const HeapSim narrow = Boxes({{0.03, 0.03, 0.06}}, {0});
  EXPECT_EQ(ApproachCollision(narrow, Jaw({0, 0, 0.04}), 0, wide), "");
}

TEST_F(ApproachCheckTest, AMarginThinnerThanTheToolsLeavesTheAxisAndAOneMillimetreFinger) {
  // the overhang case: at -10 mm the ring is the axis alone, so only the axis decides
  const HeapSim sim = Boxes({{0.04, 0.04, 0.03}, {0.04, 0.04, 0.05}}, {0, 0.044});
  ApproachCheckConfig thinnest;
  thinnest.margin = -0.01;
  EXPECT_EQ(ApproachCollision(sim, Suction({0.0195, 0, 0.031}), 0, thinnest), "");
  // a finger thinned to 1 mm (outer face at x 0.026) clears a neighbour whose near side is at
  // 0.028, which the modelled 8 mm finger (to 0.033) meets
  const HeapSim jaw = Boxes({{0.03, 0.03, 0.06}, {0.04, 0.04, 0.04}}, {0, 0.048});
  EXPECT_EQ(ApproachCollision(jaw, Jaw({0, 0, 0.04}), 0), "a finger meets object 1");
  EXPECT_EQ(ApproachCollision(jaw, Jaw({0, 0, 0.04}), 0, thinnest), "");
}

TEST_F(ApproachCheckTest, JawAroundANarrowObjectIsClear) {
  const HeapSim sim = Boxes({{0.03, 0.03, 0.06}}, {0});
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.04}), 0), "");
}

TEST_F(ApproachCheckTest, JawOnAnObjectWiderThanTheOpeningMeetsIt) {
  const HeapSim sim = Boxes({{0.07, 0.03, 0.06}}, {0});
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.04}), 0), "a finger meets the goal object");
}

TEST_F(ApproachCheckTest, JawBesideANeighbourMeetsIt) {
  // the right finger (x 0.025-0.033) comes down onto a box spanning x 0.03-0.07
  const HeapSim sim = Boxes({{0.03, 0.03, 0.06}, {0.04, 0.04, 0.04}}, {0, 0.05});
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.04}), 0), "a finger meets object 1");
  // higher up, the fingertips stay above it
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.05}), 0), "");
}

TEST_F(ApproachCheckTest, FingertipsBelowTheFloorMeetTheBin) {
  const HeapSim sim = Boxes({{0.03, 0.03, 0.06}}, {0});
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.002}), 0), "a finger meets the bin");
}

TEST_F(ApproachCheckTest, ATiltedApproachSweepsWhereTheTiltTakesIt) {
  // a tall neighbour (x 0.03-0.07) beside the goal; the fingers close along y. Straight down
  // is clear; tilted 30 degrees, coming in from the neighbour's side, they pass through it
  const HeapSim sim = Boxes({{0.03, 0.03, 0.04}, {0.04, 0.04, 0.12}}, {0, 0.05});
  Action down = Jaw({0, 0, 0.03});
  down.direction = Eigen::Vector3d(0, 1, 0);
  EXPECT_EQ(ApproachCollision(sim, down, 0), "");
  Action tilted = down;
  tilted.approach = Eigen::Vector3d(-0.5, 0, -std::sqrt(0.75));
  // the fingers (y 0.025-0.033) pass beside it (y -0.02-0.02), the palm between them not
  EXPECT_EQ(ApproachCollision(sim, tilted, 0), "the palm meets object 1");
  // from the other side it is clear again
  tilted.approach.x() = 0.5;
  EXPECT_EQ(ApproachCollision(sim, tilted, 0), "");
}

TEST_F(ApproachCheckTest, AParkedGoalIsRefused) {
  HeapSim sim = Boxes({{0.03, 0.03, 0.06}}, {0});
  sim.Park(0);
  EXPECT_EQ(ApproachCollision(sim, Jaw({0, 0, 0.04}), 0), "the goal object is not in the bin");
}

}  // namespace
}  // namespace mechsearch
