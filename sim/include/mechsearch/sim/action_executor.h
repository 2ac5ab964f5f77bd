// The seam between the planners and the simulators: how a planned action is carried out.
// A trial (or a grasp evaluation) chooses its executor once, from trial.simulator, and then
// only calls Execute; adding a simulator mode is a new ActionExecutor and a line in
// MakeActionExecutor, and its PlanningInput in PlanningInputOf.
#pragma once

#include <memory>
#include <string>

#include "mechsearch/sim/action.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/wrench_rollout.h"

namespace mechsearch {

// which simulator executes a trial's grasps
enum class SimulatorMode {
  kPhysical,  // a suction cup with a seal and a vacuum limit, fingers that squeeze (ours)
  kSeed,      // full-state planners and wrench-space rollouts (the seed's)
};
const char* SimulatorModeName(SimulatorMode mode);
// "physical" or "seed"; throws std::invalid_argument otherwise
SimulatorMode ParseSimulatorMode(const std::string& name);

// what a mode's grasp planners plan from: the one property of a mode that the planners see
// (policies/primitive_registry.h chooses each primitive's planner by it)
enum class PlanningInput {
  kImages,     // the rendered observation (the physical mode)
  kFullState,  // the simulation's state and each object's grasp table (the seed's mode)
};
PlanningInput PlanningInputOf(SimulatorMode mode);

// carries out actions in a simulation. Implementations hold only their configuration: they
// are immutable, thread-safe, and not copyable (owned through MakeActionExecutor).
class ActionExecutor {
 public:
  virtual ~ActionExecutor() = default;
  virtual SimulatorMode mode() const = 0;
  PlanningInput planning_input() const { return PlanningInputOf(mode()); }
  // executes `action` on object `goal`; `seed` draws whatever the execution randomises (the
  // physical robot's pose error), so an outcome is a pure function of its inputs
  virtual ActionOutcome Execute(HeapSim& sim, const Action& action, int goal,
                                uint64_t seed) const = 0;
};

// kPhysical: the robot's pose error (ExecutionPoseError), then Execute with `execution`.
// kSeed: ExecuteWrenchRollout with `rollout` (pushes and settling by `execution`); the seed
// draws the rollout's execution samples (rollout.execution_samples > 0).
std::unique_ptr<ActionExecutor> MakeActionExecutor(SimulatorMode mode,
                                                   const ExecutionConfig& execution,
                                                   const WrenchRolloutConfig& rollout);

}  // namespace mechsearch
