// Action primitives: planners on hand-made scenes, executed physically in MuJoCo.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/models/procedural.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

using testing::LyingCylinder;

ObjectModel Box(const std::string& name, const Eigen::Vector3d& size, double density = 400) {
  return testing::BoxObject(name, size, density);
}

class ActionTest : public testing::MujocoTest {
 protected:
  // a settled scene of the given objects at the given poses
  HeapSim Scene(std::vector<ObjectModel> models, std::vector<Eigen::Vector3d> positions,
                std::vector<Eigen::Quaterniond> rotations = {}) {
    if (rotations.empty()) rotations.assign(models.size(), Eigen::Quaterniond::Identity());
    HeapSim sim(SceneFromPoses(std::move(models), positions, rotations));
    sim.Settle(1.0);
    return sim;
  }
  // the planners' own quality scale, which these tests check (no calibration)
  static PlannerConfig Own() {
    PlannerConfig c;
    c.suction_calibration = {};
    c.jaw_calibration = {};
    return c;
  }
  Renderer renderer_;
};

TEST_F(ActionTest, SuctionOnALoneFlatBoxScoresHighAndSucceeds) {
  HeapSim sim = Scene({Box("box", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}});
  Observation obs = OracleObservation(sim, renderer_);
  Action a = MakeSuctionPlanner({}, Own())->Plan(obs, obs.Mask(1), 1);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_GT(a.quality, 0.8);
  EXPECT_NEAR(a.position.z(), 0.04, 0.003);
  ActionOutcome out = Execute(sim, a, 0);
  EXPECT_TRUE(out.executed) << out.reason;
  EXPECT_TRUE(out.success) << out.reason;
  ASSERT_EQ(out.removed.size(), 1u);
  EXPECT_EQ(out.removal_kind[0], Removal::kGrasped);
}

TEST_F(ActionTest, ParallelJawOnALoneLyingCylinderSucceeds) {
  HeapSim sim = Scene({LyingCylinder(0.018, 0.12)}, {{0.05, 0.02, 0.0185}});
  Observation obs = OracleObservation(sim, renderer_);
  Action a = MakeParallelJawPlanner({}, Own())->Plan(obs, obs.Mask(1), 3);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_GT(a.quality, 0.5);
  // the jaws close across the cylinder, not along it
  EXPECT_LT(std::abs(a.direction.x()), 0.3);
  ActionOutcome out = Execute(sim, a, 0);
  EXPECT_TRUE(out.success) << out.reason;
}

TEST_F(ActionTest, PlannersTakeTheToolSizesFromTheToolSpec) {
  // a cylinder 3.6 cm across: the default 5 cm jaws fit around it, 3 cm jaws do not
  HeapSim sim = Scene({LyingCylinder(0.018, 0.12)}, {{0.05, 0.02, 0.0185}});
  Observation obs = OracleObservation(sim, renderer_);
  ASSERT_TRUE(MakeParallelJawPlanner()->Plan(obs, obs.Mask(1), 3).valid);
  ToolSpec narrow;
  narrow.jaw_opening = 0.03;
  const Action a = MakeParallelJawPlanner(narrow)->Plan(obs, obs.Mask(1), 3);
  EXPECT_FALSE(a.valid) << "3 cm jaws around a 3.6 cm cylinder, q=" << a.quality;
  // a cup wider than the cylinder's top strip finds no seal ring on it
  ToolSpec wide_cup;
  wide_cup.cup_radius = 0.03;
  EXPECT_TRUE(MakeSuctionPlanner()->Plan(obs, obs.Mask(1), 1).valid);
  EXPECT_FALSE(MakeSuctionPlanner(wide_cup)->Plan(obs, obs.Mask(1), 1).valid);
}

TEST_F(ActionTest, SqueezedFingersStopAtTheObjectsSides) {
  // a 3 cm wide box squeezed with the full grip force: the fingers rest on its sides
  // (light fingers with soft contacts sank 8 mm and more into objects and through thin ones)
  HeapSim sim = Scene({Box("box", {0.03, 0.08, 0.04})}, {{0.0, 0.0, 0.0205}});
  const ToolIndex& t = sim.tools();
  sim.PlaceGripper({0.0, 0.0, 0.015}, Eigen::Quaterniond::Identity());
  mjData* d = sim.data();
  for (int s = 0; s < 2; ++s) d->ctrl[t.finger_actuator[s]] = -ExecutionConfig{}.grip_force;
  for (int i = 0; i < 150; ++i) sim.Step();
  for (int s = 0; s < 2; ++s)
    EXPECT_NEAR(d->qpos[t.finger_qpos[s]], 0.015, 0.001) << "finger " << s;
}

TEST_F(ActionTest, ParallelJawOpenFingersClearNeighbours) {
  // a narrow box between two tall ones 12 mm from its sides: the open fingers (2.5 cm
  // from the centre) would come down on the neighbours
  HeapSim sim = Scene({Box("goal", {0.016, 0.10, 0.04}), Box("left", {0.02, 0.10, 0.08}),
                       Box("right", {0.02, 0.10, 0.08})},
                      {{0.0, 0.0, 0.0205}, {-0.030, 0.0, 0.0405}, {0.030, 0.0, 0.0405}});
  Observation obs = OracleObservation(sim, renderer_);
  Action a = MakeParallelJawPlanner()->Plan(obs, obs.Mask(1), 3);
  if (a.valid) {
    ActionOutcome out = Execute(sim, a, 0);
    EXPECT_NE(out.reason, "jaw: a finger landed on something on the way down") << a.reason;
    EXPECT_NE(out.reason, "jaw: start pose in collision") << a.reason;
  }
}

TEST_F(ActionTest, SuctionPlannerKeepsTheCupsWayDownClearOfAnOverhang) {
  // a low box on the floor, its outer half under a shelf 8 cm up (a plate on a post): the
  // overhead camera, 0.8 m up and 15 cm to the side, sees about a centimetre under the
  // shelf's edge, where a cup coming straight down would stop on the shelf
  HeapSim sim = Scene({Box("goal", {0.05, 0.08, 0.02}), Box("post", {0.03, 0.08, 0.08}),
                       Box("shelf", {0.10, 0.10, 0.01})},
                      {{0.15, 0.0, 0.0101}, {0.205, 0.0, 0.0401}, {0.20, 0.0, 0.0852}});
  const SimSnapshot start = sim.Save();
  Observation obs = OracleObservation(sim, renderer_);
  ASSERT_GT(cv::countNonZero(obs.Mask(1)), 100);
  const double shelf_edge = sim.ObjectPosition(2).x() - 0.05;
  PlannerConfig unchecked_config = Own();
  unchecked_config.cup_path_tolerance = 0.0;
  const Action unchecked = MakeSuctionPlanner({}, unchecked_config)->Plan(obs, obs.Mask(1), 7);
  const Action clear = MakeSuctionPlanner()->Plan(obs, obs.Mask(1), 7);
  ASSERT_TRUE(unchecked.valid) << unchecked.reason;
  ASSERT_TRUE(clear.valid) << clear.reason;
  // unchecked, the best seal lies where the cup's footprint reaches under the shelf, and
  // the cup stops on it; checked, the footprint stays out and the box is lifted
  const double cup = ToolSpec{}.cup_radius;
  EXPECT_GT(unchecked.position.x() + cup, shelf_edge);
  EXPECT_LT(clear.position.x() + cup, shelf_edge);
  ActionOutcome blocked = Execute(sim, unchecked, 0);
  EXPECT_EQ(blocked.reason, "suction: no seal (the cup did not reach the object)");
  sim.Restore(start);
  ActionOutcome lifted = Execute(sim, clear, 0);
  EXPECT_TRUE(lifted.success) << lifted.reason;
}

TEST_F(ActionTest, SuctionPlannerSaysWhenEveryWayDownIsBlocked) {
  // the box entirely under a shelf 14 cm above it: the camera sees 3 cm of it under the
  // shelf's edge, room for the cup's lip, but no cup coming down can reach it
  HeapSim sim = Scene({Box("goal", {0.05, 0.08, 0.02}), Box("post", {0.03, 0.08, 0.16}),
                       Box("shelf", {0.16, 0.10, 0.01})},
                      {{0.165, 0.0, 0.0101}, {0.22, 0.0, 0.0801}, {0.22, 0.0, 0.1652}});
  Observation obs = OracleObservation(sim, renderer_);
  ASSERT_GT(cv::countNonZero(obs.Mask(1)), 100);
  // unchecked, the planner finds a good seal
  PlannerConfig unchecked_config = Own();
  unchecked_config.cup_path_tolerance = 0.0;
  const Action unchecked = MakeSuctionPlanner({}, unchecked_config)->Plan(obs, obs.Mask(1), 7);
  ASSERT_TRUE(unchecked.valid) << unchecked.reason;
  EXPECT_GT(unchecked.quality, 0.5);
  // checked (the default), nothing that seals is left: no action, or one of the planner's
  // own quality 0 (a tilted way down past the shelf's edge, onto a ring that does not seal)
  const PlannerConfig checked = Own();
  const Action a = MakeSuctionPlanner({}, checked)->Plan(obs, obs.Mask(1), 7);
  if (a.valid) {
    EXPECT_EQ(a.quality, 0.0) << "at " << a.position.transpose();
  }
  // within 5 degrees of the camera axis only the box's flat top is left, all of it under
  // the shelf: no action, and the planner says why
  PlannerConfig steep;
  steep.max_approach_angle = 5.0;
  const Action none = MakeSuctionPlanner({}, steep)->Plan(obs, obs.Mask(1), 7);
  EXPECT_FALSE(none.valid) << "q=" << none.quality << " at " << none.position.transpose();
  EXPECT_EQ(none.reason,
            "something lies in the cup's way down to every sampled point within the approach "
            "limit");
}

TEST_F(ActionTest, BuriedObjectScoresLowOrFailsPhysically) {
  // a small box pinned under a steel plate that leaves only a strip of it visible
  HeapSim sim = Scene({Box("small", {0.08, 0.06, 0.03}), Box("plate", {0.16, 0.14, 0.015}, 7800)},
                      {{0.0, 0.0, 0.016}, {-0.06, 0.0, 0.04}});
  Observation obs = OracleObservation(sim, renderer_);
  ASSERT_GT(cv::countNonZero(obs.Mask(1)), 100);
  const SimSnapshot start = sim.Save();
  // each grasp either scores low or, executed, fails
  for (Primitive p : {Primitive::kSuction, Primitive::kParallelJaw}) {
    const Action a = MakePlanner(p, {}, Own())->Plan(obs, obs.Mask(1), 5);
    const bool scored_low = !a.valid || a.quality < 0.3;
    bool failed = false;
    if (!scored_low) {
      sim.Restore(start);
      failed = !Execute(sim, a, 0).success;
    }
    EXPECT_TRUE(scored_low || failed)
        << PrimitiveName(p) << " q=" << a.quality << " lifted the buried box";
  }
}

TEST_F(ActionTest, PushMovesAnObjectAgainstAWallTowardFreeSpace) {
  const double wall_x = BinSpec().InnerHalfX();
  HeapSim sim = Scene({Box("box", {0.06, 0.06, 0.05})}, {{wall_x - 0.032, 0.0, 0.026}});
  Observation obs = OracleObservation(sim, renderer_);
  Action a = MakePushPlanner()->Plan(obs, obs.Mask(1), 0);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_EQ(a.quality, 1.0);
  const double before = wall_x - sim.ObjectPosition(0).x();
  ActionOutcome out = Execute(sim, a, 0);
  ASSERT_TRUE(out.executed) << out.reason;
  EXPECT_GT(wall_x - sim.ObjectPosition(0).x(), before + 0.03);  // moved away from the wall
}

TEST_F(ActionTest, PushWithNoCollisionFreeStartScoresZero) {
  // a box boxed in by four tall neighbours touching it on every side
  std::vector<ObjectModel> models = {Box("centre", {0.05, 0.05, 0.03})};
  std::vector<Eigen::Vector3d> at = {{0, 0, 0.0151}};
  const Eigen::Vector3d offsets[4] = {{0.051, 0, 0}, {-0.051, 0, 0}, {0, 0.051, 0}, {0, -0.051, 0}};
  for (int i = 0; i < 4; ++i) {
    models.push_back(
        Box("wall" + std::to_string(i), {i < 2 ? 0.05 : 0.152, i < 2 ? 0.152 : 0.05, 0.08}));
    at.push_back(offsets[i] * (i < 2 ? 1.0 : 1.0) + Eigen::Vector3d(0, 0, 0.0401));
  }
  // the two long walls sit further out so the four do not overlap
  at[1].x() = -0.051;
  at[3].y() = -0.051;
  HeapSim sim(SceneFromPoses(std::move(models), at,
                             std::vector<Eigen::Quaterniond>(5, Eigen::Quaterniond::Identity())));
  Observation obs = OracleObservation(sim, renderer_);
  Action a = MakePushPlanner()->Plan(obs, obs.Mask(1), 0);
  EXPECT_FALSE(a.valid);
  EXPECT_EQ(a.quality, 0.0);
  EXPECT_FALSE(a.reason.empty());
}

TEST_F(ActionTest, ExecutionFromASavedStateIsDeterministic) {
  HeapConfig config;
  config.num_objects = 8;
  HeapGenerator generator(testing::SmallObjectSet(), config);
  HeapSim sim(generator.Generate(21, renderer_));
  const SimSnapshot start = sim.Save();
  Observation obs = OracleObservation(sim, renderer_);
  // each primitive on the first object it has a valid action for
  int executed = 0;
  for (Primitive p : {Primitive::kSuction, Primitive::kPush}) {
    Action a;
    int object = -1;
    for (int label : obs.Labels()) {
      a = MakePlanner(p)->Plan(obs, obs.Mask(label), 9);
      object = label - 1;
      if (a.valid) break;
    }
    ASSERT_TRUE(a.valid) << PrimitiveName(p) << ": no valid action on any object of the heap";
    ++executed;
    // the defaults (with the executor's shortcuts) and with sleeping at rest as well
    for (const bool sleep : {false, true}) {
      ExecutionConfig execution;
      execution.sleep_at_rest = sleep;
      std::vector<std::vector<mjtNum>> finals;
      for (int run = 0; run < 2; ++run) {
        sim.Restore(start);
        (void)Execute(sim, a, object, execution);
        EXPECT_FALSE(sim.holding_heap());
        finals.push_back(std::vector<mjtNum>(sim.data()->qpos, sim.data()->qpos + sim.model()->nq));
      }
      EXPECT_EQ(finals[0], finals[1]) << PrimitiveName(p) << (sleep ? ", sleeping" : "");
    }
  }
  EXPECT_EQ(executed, 2);
}

TEST_F(ActionTest, BadInputsGiveNoActionWithAReason) {
  HeapSim sim = Scene({Box("box", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}});
  Observation obs = OracleObservation(sim, renderer_);
  cv::Mat empty(obs.depth.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat wrong_size(10, 10, CV_8UC1, cv::Scalar(255));
  cv::Mat border = obs.Mask(1).clone();
  border(cv::Rect(0, 150, 4, 60)) = 255;  // touches the image border where the wall has depth
  Observation no_depth = obs;
  // a new buffer: assigning cv::Mat::zeros would overwrite the pixels obs shares
  no_depth.depth = cv::Mat(obs.depth.size(), CV_32FC1, cv::Scalar(0));
  for (Primitive p : {Primitive::kSuction, Primitive::kParallelJaw, Primitive::kPush}) {
    auto planner = MakePlanner(p);
    for (const auto& [o, m, why] :
         std::vector<std::tuple<const Observation*, cv::Mat, std::string>>{
             {&obs, empty, "empty mask"},
             {&obs, wrong_size, "mask size"},
             {&obs, border, "image border"},
             {&no_depth, obs.Mask(1), "no valid depth"}}) {
      Action a = planner->Plan(*o, m, 0);
      EXPECT_FALSE(a.valid) << PrimitiveName(p) << " " << why;
      EXPECT_NE(a.reason.find(why), std::string::npos)
          << PrimitiveName(p) << " " << why << ": " << a.reason;
    }
  }
  // and executing "no action" moves nothing
  Action none;
  EXPECT_FALSE(Execute(sim, none, 0).executed);
}

}  // namespace
}  // namespace mechsearch
