// The executor seam: each simulator mode's executor does what its mode's functions do, the
// physical one with the robot's pose error drawn from the seed it is given.
#include "mechsearch/sim/action_executor.h"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"

#include "mechsearch/sim/heap.h"

namespace mechsearch {
namespace {

class ActionExecutorTest : public testing::MujocoTest {
 protected:
  // a 6 cm box on the floor and a suction grasp on its top face, off its centre
  static HeapSim Box() {
    std::vector<ObjectModel> models = {
        testing::BoxObject("box", Eigen::Vector3d(0.08, 0.06, 0.05), 400)};
    HeapSim sim(
        SceneFromPoses(std::move(models), {{0.0, 0.0, 0.026}}, {Eigen::Quaterniond::Identity()}));
    sim.Settle(1.0);
    return sim;
  }
  static Action Grasp(const HeapSim& sim) {
    Action a;
    a.primitive = Primitive::kSuction;
    a.valid = true;
    a.quality = 0.9;
    a.position = sim.ObjectPosition(0) + Eigen::Vector3d(0.01, 0.005, 0.0);
    a.position.z() = sim.ObjectBox(0).max().z();
    return a;
  }
  // what a comparison of outcomes needs
  static void ExpectSame(const ActionOutcome& a, const ActionOutcome& b) {
    EXPECT_EQ(a.success, b.success);
    EXPECT_EQ(a.executed, b.executed);
    EXPECT_EQ(a.reason, b.reason);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.removed, b.removed);
  }
};

TEST_F(ActionExecutorTest, ThePhysicalExecutorIsExecuteWithThePoseErrorOfItsSeed) {
  const ExecutionConfig execution;
  const std::unique_ptr<ActionExecutor> executor =
      MakeActionExecutor(SimulatorMode::kPhysical, execution, {});
  EXPECT_EQ(executor->mode(), SimulatorMode::kPhysical);
  HeapSim a = Box(), b = Box();
  const Action grasp = Grasp(a);
  const ActionOutcome through_seam = executor->Execute(a, grasp, 0, 42);
  const Action perturbed =
      PerturbAction(grasp, ExecutionPoseError(execution, Primitive::kSuction), 42);
  ASSERT_NE(perturbed.position, grasp.position);  // the seed is used
  ExpectSame(through_seam, Execute(b, perturbed, 0, execution));
  EXPECT_TRUE(through_seam.success) << through_seam.reason;
  // the same seed, the same outcome; the heap ends where the other did
  EXPECT_LT((a.ObjectPosition(0) - b.ObjectPosition(0)).norm(), 1e-12);
}

TEST_F(ActionExecutorTest, WithExecutionSamplesTheSeedExecutorPassesItsSeedToTheRollout) {
  const ExecutionConfig execution;
  WrenchRolloutConfig rollout;
  rollout.execution_samples = 10;
  const std::unique_ptr<ActionExecutor> executor =
      MakeActionExecutor(SimulatorMode::kSeed, execution, rollout);
  // seeds at which a 0.2 grasp's ten samples fall under and over the 0.15 threshold
  uint64_t under = 0, over = 0;
  bool found_under = false, found_over = false;
  for (uint64_t s = 0; s < 200 && !(found_under && found_over); ++s) {
    const bool holds = RolloutQuality(0.2, 10, s) >= rollout.quality_threshold;
    if (holds && !found_over) over = s, found_over = true;
    if (!holds && !found_under) under = s, found_under = true;
  }
  ASSERT_TRUE(found_under && found_over);
  for (const uint64_t seed : {under, over}) {
    HeapSim a = Box(), b = Box();
    Action ga = Grasp(a), gb = Grasp(b);
    ga.quality = gb.quality = 0.2;
    const ActionOutcome through_seam = executor->Execute(a, ga, 0, seed);
    ExpectSame(through_seam, ExecuteWrenchRollout(b, gb, 0, rollout, execution, seed));
    EXPECT_EQ(through_seam.success, seed == over) << through_seam.reason;
  }
}

TEST_F(ActionExecutorTest, TheSeedExecutorIsTheWrenchRolloutAndIgnoresTheSeed) {
  // at execution_samples 0 (the default)
  const ExecutionConfig execution;
  WrenchRolloutConfig rollout;
  rollout.quality_threshold = 0.5;
  const std::unique_ptr<ActionExecutor> executor =
      MakeActionExecutor(SimulatorMode::kSeed, execution, rollout);
  EXPECT_EQ(executor->mode(), SimulatorMode::kSeed);
  HeapSim a = Box(), b = Box(), c = Box();
  const ActionOutcome one = executor->Execute(a, Grasp(a), 0, 1);
  ExpectSame(one, executor->Execute(c, Grasp(c), 0, 99));
  ExpectSame(one, ExecuteWrenchRollout(b, Grasp(b), 0, rollout, execution));
  EXPECT_TRUE(one.success) << one.reason;
  // its threshold is the rollout's: below it nothing moves
  HeapSim d = Box();
  Action weak = Grasp(d);
  weak.quality = 0.4;
  EXPECT_FALSE(executor->Execute(d, weak, 0, 1).success);
}

TEST_F(ActionExecutorTest, ModesHaveNamesAndAnUnknownNameIsRefused) {
  for (SimulatorMode m : {SimulatorMode::kPhysical, SimulatorMode::kSeed})
    EXPECT_EQ(ParseSimulatorMode(SimulatorModeName(m)), m);
  EXPECT_STREQ(SimulatorModeName(SimulatorMode::kSeed), "seed");
  EXPECT_THROW(ParseSimulatorMode("bullet"), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
