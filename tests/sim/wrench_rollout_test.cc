// The seed's grasp execution: the threshold, the lift by a constant force at the centre of
// mass, and what leaves the bin with the lifted object.
#include "mechsearch/sim/wrench_rollout.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"

#include "mechsearch/sim/heap.h"

namespace mechsearch {
namespace {

class WrenchRolloutTest : public testing::MujocoTest {
 protected:
  // boxes (400 kg/m^3) placed upright at the given positions, settled
  static HeapSim Boxes(const std::vector<Eigen::Vector3d>& sizes,
                       const std::vector<Eigen::Vector3d>& positions) {
    std::vector<ObjectModel> models;
    for (size_t i = 0; i < sizes.size(); ++i)
      models.push_back(testing::BoxObject("box" + std::to_string(i), sizes[i], 400));
    HeapSim sim(SceneFromPoses(
        std::move(models), positions,
        std::vector<Eigen::Quaterniond>(sizes.size(), Eigen::Quaterniond::Identity())));
    sim.Settle(1.0);
    return sim;
  }
  // a suction grasp straight down on the top face of box k, `offset` from its centre
  static Action Grasp(HeapSim& sim, int k, double quality,
                      const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
    Action a;
    a.primitive = Primitive::kSuction;
    a.valid = true;
    a.quality = quality;
    a.position = sim.ObjectPosition(k) + offset;
    a.position.z() = sim.ObjectBox(k).max().z();
    return a;
  }
};

TEST_F(WrenchRolloutTest, LiftsTheObjectOutAtTheLiftsAcceleration) {
  for (LiftModel lift : {LiftModel::kMotion, LiftModel::kForce}) {
    SCOPED_TRACE(lift == LiftModel::kMotion ? "motion" : "force");
    HeapSim sim = Boxes({{0.06, 0.06, 0.06}}, {{0, 0, 0.031}});
    const double bottom = sim.ObjectBox(0).min().z();
    WrenchRolloutConfig config;
    config.lift = lift;
    const ActionOutcome out = ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9), 0, config);
    EXPECT_TRUE(out.success) << out.reason;
    ASSERT_EQ(out.removed, std::vector<int>{0});
    EXPECT_EQ(out.removal_kind[0], Removal::kGrasped);
    EXPECT_TRUE(sim.parked(0));
    // both accelerate at a net: the rim plus clearance is reached after sqrt(2 d / a) seconds
    const double distance = sim.bin().height + config.lift_clearance - bottom;
    const double expected =
        std::sqrt(2.0 * distance / config.lift_acceleration) / sim.model()->opt.timestep;
    EXPECT_NEAR(out.phases.lift + out.phases.held, expected, 0.03 * expected + 2);
  }
}

TEST_F(WrenchRolloutTest, TheClosedFormEndOfALiftLeavesTheSameOutcomeAndHeap) {
  // a box lifted from between two others that lean on nothing: once it touches nothing the
  // rest of the lift is closed form, the same removals, lift length and heap as simulating it
  auto run = [](bool finish, ActionOutcome& out) {
    HeapSim sim = Boxes({{0.06, 0.06, 0.06}, {0.05, 0.05, 0.05}, {0.05, 0.05, 0.05}},
                        {{0, 0, 0.031}, {0.09, 0, 0.026}, {-0.09, 0, 0.026}});
    WrenchRolloutConfig config;
    config.finish_clear_lift = finish;
    out = ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9), 0, config);
    return std::vector<Eigen::Vector3d>{sim.ObjectPosition(1), sim.ObjectPosition(2)};
  };
  ActionOutcome simulated, closed;
  const std::vector<Eigen::Vector3d> a = run(false, simulated), b = run(true, closed);
  ASSERT_TRUE(simulated.success && closed.success) << simulated.reason << closed.reason;
  EXPECT_EQ(simulated.removed, closed.removed);
  EXPECT_EQ(simulated.phases.held, 0);
  EXPECT_GT(closed.phases.held, simulated.phases.lift / 2) << "most of the lift is closed form";
  EXPECT_NEAR(closed.phases.lift + closed.phases.held, simulated.phases.lift, 1);
  // the neighbours rest where they would have (within the contacts' creep over the lift)
  for (size_t k = 0; k < a.size(); ++k) EXPECT_LT((a[k] - b[k]).norm(), 5e-4) << "box " << k + 1;
}

TEST_F(WrenchRolloutTest, ANeighbourInMotionKeepsTheLiftSimulatedLonger) {
  // the same lift beside a box at rest and beside one sliding towards the lifted box: the
  // sliding one could reach it, so less of the lift is closed form
  auto held = [](double speed) {
    HeapSim sim = Boxes({{0.06, 0.06, 0.06}, {0.05, 0.05, 0.05}}, {{0, 0, 0.031}, {0.2, 0, 0.026}});
    const int dof = sim.model()->jnt_dofadr[sim.model()->body_jntadr[sim.ObjectBody(1)]];
    sim.data()->qvel[dof] = -speed;
    const ActionOutcome out = ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9), 0);
    EXPECT_TRUE(out.success) << out.reason;
    return out.phases.held;
  };
  const int resting = held(0.0), sliding = held(1.0);
  EXPECT_GT(resting, 0);
  EXPECT_LT(sliding, resting);
}

TEST_F(WrenchRolloutTest, AHeavyLoadKeepsAForceLiftInTheBinAndRidesOutOnAMotionLift) {
  // a light box under one five times its mass: m a / g is about half the box's own mass
  for (LiftModel lift : {LiftModel::kMotion, LiftModel::kForce}) {
    SCOPED_TRACE(lift == LiftModel::kMotion ? "motion" : "force");
    std::vector<ObjectModel> models = {testing::BoxObject("light", {0.08, 0.08, 0.03}, 200),
                                       testing::BoxObject("heavy", {0.06, 0.06, 0.06}, 400 * 2.5)};
    HeapSim sim(SceneFromPoses(std::move(models), {{0, 0, 0.016}, {0.015, 0, 0.062}},
                               std::vector<Eigen::Quaterniond>(2, Eigen::Quaterniond::Identity())));
    sim.Settle(1.0);
    ASSERT_GT(sim.ObjectBox(1).min().z(), 0.025) << "the heavy box rests on the light one";
    WrenchRolloutConfig config;
    config.lift = lift;
    // the cup on the light box's rim, beside the heavy one
    const ActionOutcome out =
        ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9, Eigen::Vector3d(-0.03, 0, 0)), 0, config);
    if (lift == LiftModel::kForce) {
      EXPECT_FALSE(out.success);
      EXPECT_EQ(out.reason, "not clear of the bin after the lift");
      EXPECT_TRUE(sim.InBin(0));
    } else {
      EXPECT_TRUE(out.success) << out.reason << " steps " << out.phases.lift << " z "
                               << sim.ObjectPosition(0).z();
      ASSERT_FALSE(out.removed.empty());
      EXPECT_EQ(out.removed[0], 0);
    }
  }
}

TEST_F(WrenchRolloutTest, AGraspUnderTheThresholdMovesNothing) {
  HeapSim sim = Boxes({{0.06, 0.06, 0.06}}, {{0, 0, 0.031}});
  const Eigen::Vector3d before = sim.ObjectPosition(0);
  const ActionOutcome out = ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.1), 0);
  EXPECT_TRUE(out.executed);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.reason, "grasp quality under the rollout threshold");
  EXPECT_EQ(out.steps, 0);
  EXPECT_TRUE(out.removed.empty());
  EXPECT_EQ(sim.ObjectPosition(0), before);
}

TEST(RolloutQuality, FreshSamplesAtEachExecutionHoldAtTheRobustQualitysRate) {
  // no samples: the planner's quality itself
  EXPECT_EQ(RolloutQuality(0.3, 0, 5), 0.3);
  // ten samples of a 0.3 grasp: k of 10 hold, binomially; at least 2 of 10 (the 0.15
  // threshold) with probability 1 - 0.7^10 - 3 * 0.7^9 = 0.8507
  const int runs = 20000;
  int over = 0;
  double mean = 0;
  for (int s = 0; s < runs; ++s) {
    const double q = RolloutQuality(0.3, 10, static_cast<uint64_t>(s));
    EXPECT_EQ(q * 10, std::round(q * 10));
    mean += q / runs;
    over += q >= 0.15 ? 1 : 0;
  }
  EXPECT_NEAR(mean, 0.3, 0.005);
  EXPECT_NEAR(static_cast<double>(over) / runs, 0.8507, 0.01);
  // a pure function of its seed; certain grasps stay certain
  EXPECT_EQ(RolloutQuality(0.3, 10, 42), RolloutQuality(0.3, 10, 42));
  EXPECT_EQ(RolloutQuality(1.0, 10, 42), 1.0);
  EXPECT_EQ(RolloutQuality(0.0, 10, 42), 0.0);
}

TEST_F(WrenchRolloutTest, WithExecutionSamplesARefusedGraspCanHoldOnAnotherDraw) {
  WrenchRolloutConfig config;
  config.execution_samples = 10;
  // a 0.12 grasp (under the 0.15 threshold) holds when 2 or more of its 10 samples do
  int refused_seed = -1, held_seed = -1;
  for (int s = 0; s < 100 && (refused_seed < 0 || held_seed < 0); ++s) {
    (RolloutQuality(0.12, 10, static_cast<uint64_t>(s)) >= 0.15 ? held_seed : refused_seed) = s;
  }
  ASSERT_GE(refused_seed, 0);
  ASSERT_GE(held_seed, 0);
  HeapSim a = Boxes({{0.06, 0.06, 0.06}}, {{0, 0, 0.031}});
  const ActionOutcome refused = ExecuteWrenchRollout(a, Grasp(a, 0, 0.12), 0, config, {},
                                                     static_cast<uint64_t>(refused_seed));
  EXPECT_EQ(refused.reason, "the sampled grasp quality is under the rollout threshold");
  HeapSim b = Boxes({{0.06, 0.06, 0.06}}, {{0, 0, 0.031}});
  const ActionOutcome held =
      ExecuteWrenchRollout(b, Grasp(b, 0, 0.12), 0, config, {}, static_cast<uint64_t>(held_seed));
  EXPECT_TRUE(held.success) << held.reason;
}

TEST_F(WrenchRolloutTest, WhatRidesOnTheLiftedObjectIsDraggedAndItsNeighbourStays) {
  // a small box on one half of a large one, a third beside them; the cup on the other half
  HeapSim sim = Boxes({{0.08, 0.08, 0.08}, {0.035, 0.035, 0.035}, {0.05, 0.05, 0.05}},
                      {{0, 0, 0.041}, {0.02, 0, 0.1}, {0.12, 0, 0.026}});
  ASSERT_GT(sim.ObjectBox(1).min().z(), 0.07) << "the small box rests on the large one";
  const ActionOutcome out =
      ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9, Eigen::Vector3d(-0.025, 0, 0)), 0);
  EXPECT_TRUE(out.success) << out.reason;
  ASSERT_EQ(out.removed, (std::vector<int>{0, 1}));
  EXPECT_EQ(out.removal_kind[0], Removal::kGrasped);
  EXPECT_EQ(out.removal_kind[1], Removal::kDragged);
  EXPECT_FALSE(sim.parked(2));
  EXPECT_TRUE(sim.InBin(2));
}

TEST_F(WrenchRolloutTest, RidersThatDoNotLeaveDropBackIntoTheBinAndComeToRest) {
  // the scene above, the small box riding at three places on the half the cup leaves free
  for (double x : {0.01, 0.02, 0.025}) {
    HeapSim sim = Boxes({{0.08, 0.08, 0.08}, {0.035, 0.035, 0.035}, {0.05, 0.05, 0.05}},
                        {{0, 0, 0.041}, {x, 0, 0.1}, {0.12, 0, 0.026}});
    WrenchRolloutConfig config;
    config.riders_leave = false;
    const ActionOutcome out =
        ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9, Eigen::Vector3d(-0.025, 0, 0)), 0, config);
    EXPECT_TRUE(out.success) << out.reason;
    EXPECT_EQ(out.removed, (std::vector<int>{0})) << "rider at x = " << x;
    EXPECT_FALSE(sim.parked(1));
    EXPECT_TRUE(sim.InBin(1));
    // back on the floor, at rest (not caught at the top of a bounce)
    EXPECT_LT(sim.ObjectBox(1).min().z(), 0.01) << "rider at x = " << x;
    const int dof = sim.model()->jnt_dofadr[sim.model()->body_jntadr[sim.ObjectBody(1)]];
    EXPECT_LT(std::abs(sim.data()->qvel[dof + 2]), 0.05) << "rider at x = " << x;
  }
}

TEST_F(WrenchRolloutTest, AnApproachThatMeetsAnotherObjectFailsAndMovesNothing) {
  // the small box lies on the large one, right where the cup would come down
  HeapSim sim = Boxes({{0.08, 0.08, 0.08}, {0.035, 0.035, 0.035}}, {{0, 0, 0.041}, {0.0, 0, 0.1}});
  const Eigen::Vector3d before = sim.ObjectPosition(1);
  const ActionOutcome out = ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9), 0);
  EXPECT_TRUE(out.executed);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.reason, "the approach collides: the cup's axis meets object 1");
  EXPECT_EQ(out.steps, 0);
  EXPECT_EQ(sim.ObjectPosition(1), before);
}

TEST_F(WrenchRolloutTest, AnObjectNotClearInTimeFallsBackAndStays) {
  HeapSim sim = Boxes({{0.06, 0.06, 0.06}}, {{0, 0, 0.031}});
  WrenchRolloutConfig config;
  config.max_lift_time = 0.05;
  const ActionOutcome out = ExecuteWrenchRollout(sim, Grasp(sim, 0, 0.9), 0, config);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.reason, "not clear of the bin after the lift");
  EXPECT_TRUE(out.removed.empty());
  EXPECT_TRUE(sim.InBin(0));
  EXPECT_GT(out.settle_steps, 0);
}

}  // namespace
}  // namespace mechsearch
