// The grasp evaluation in the seed's simulator: each grasp is planned and executed on the
// same saved heap, so a planned grasp above the rollout threshold always lifts its object.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/evaluation/grasp_eval.h"

namespace mechsearch {
namespace {

class GraspEvalTest : public testing::MujocoTest {};

TEST_F(GraspEvalTest, InTheSeedsSimulatorEveryPlannedGraspAboveTheThresholdLiftsItsObject) {
  GraspEvalConfig config;
  config.heap.num_objects = 8;
  config.heaps = 2;
  config.objects_per_heap = 5;
  config.primitives = {Primitive::kSuction, Primitive::kParallelJaw};
  config.simulator = SimulatorMode::kSeed;
  const GraspEvalResult r = RunGraspEval(testing::SmallObjectSet(), config);
  int planned = 0;
  for (const GraspTrial& t : r.trials) {
    if (!t.planned) continue;
    ++planned;
    if (t.quality >= config.seed_simulator.rollout.quality_threshold) {
      EXPECT_TRUE(t.success) << PrimitiveName(t.primitive) << " on object " << t.object
                             << " of heap " << t.heap_index << ": " << t.reason;
    }
  }
  EXPECT_GT(planned, 3);
  // a mass cap is refused here as in a trial: the grasp tables use the set's masses
  config.heap.max_object_mass = 0.5;
  EXPECT_THROW(RunGraspEval(testing::SmallObjectSet(), config), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
