#include "mechsearch/sim/action_executor.h"

#include <stdexcept>

namespace mechsearch {

const char* SimulatorModeName(SimulatorMode mode) {
  return mode == SimulatorMode::kSeed ? "seed" : "physical";
}

SimulatorMode ParseSimulatorMode(const std::string& name) {
  if (name == "physical") return SimulatorMode::kPhysical;
  if (name == "seed") return SimulatorMode::kSeed;
  throw std::invalid_argument("unknown simulator '" + name + "' (physical, seed)");
}

PlanningInput PlanningInputOf(SimulatorMode mode) {
  switch (mode) {
    case SimulatorMode::kPhysical:
      return PlanningInput::kImages;
    case SimulatorMode::kSeed:
      return PlanningInput::kFullState;
  }
  throw std::invalid_argument("unknown simulator mode");
}

namespace {

// the cup and fingers in MuJoCo, with the robot's pose error
class PhysicalExecutor final : public ActionExecutor {
 public:
  explicit PhysicalExecutor(const ExecutionConfig& c) : config_(c) {}
  SimulatorMode mode() const override { return SimulatorMode::kPhysical; }
  ActionOutcome Execute(HeapSim& sim, const Action& action, int goal,
                        uint64_t seed) const override {
    const Action executed =
        PerturbAction(action, ExecutionPoseError(config_, action.primitive), seed);
    return mechsearch::Execute(sim, executed, goal, config_);
  }

 private:
  const ExecutionConfig config_;
};

// the seed's wrench-space rollout (the seed draws its execution samples, if it takes any)
class WrenchRolloutExecutor final : public ActionExecutor {
 public:
  WrenchRolloutExecutor(const ExecutionConfig& e, const WrenchRolloutConfig& r)
      : execution_(e), rollout_(r) {}
  SimulatorMode mode() const override { return SimulatorMode::kSeed; }
  ActionOutcome Execute(HeapSim& sim, const Action& action, int goal,
                        uint64_t seed) const override {
    return ExecuteWrenchRollout(sim, action, goal, rollout_, execution_, seed);
  }

 private:
  const ExecutionConfig execution_;
  const WrenchRolloutConfig rollout_;
};

}  // namespace

std::unique_ptr<ActionExecutor> MakeActionExecutor(SimulatorMode mode,
                                                   const ExecutionConfig& execution,
                                                   const WrenchRolloutConfig& rollout) {
  switch (mode) {
    case SimulatorMode::kPhysical:
      return std::make_unique<PhysicalExecutor>(execution);
    case SimulatorMode::kSeed:
      return std::make_unique<WrenchRolloutExecutor>(execution, rollout);
  }
  throw std::invalid_argument("unknown simulator mode");
}

}  // namespace mechsearch
