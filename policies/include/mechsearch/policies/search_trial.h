// One search trial: a policy acts on a heap until the target is extracted or a termination
// rule of the seed ends it. Actions are executed in the configured simulator mode
// (physically, or as the seed's wrench-space rollouts); the record keeps them all.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/perception/recognition.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/policies/seed_simulator.h"
#include "mechsearch/sim/action_executor.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch {

// how a trial ended. The seed's failure modes: (1) no action, (2) target removed,
// (3) step limit; push limit is its "more than three consecutive pushes"; a simulation
// error (an unstable step) or a heap that could not be generated are ours, and so is
// wrong target: with RGB-D perception, the policy lifted out an object it took for the target.
enum class TrialEnd {
  kSuccess,
  kNoAction,
  kPushLimit,
  kTargetRemoved,
  kStepLimit,
  kSimError,
  kHeapFailed,
  kWrongTarget
};
const char* TrialEndName(TrialEnd end);
// throws std::invalid_argument for an unknown name
TrialEnd ParseTrialEnd(const std::string& name);

// where masks and the target's identity come from
enum class PerceptionMode {
  kOracle,  // the renderer's ground truth (the seed's simulation)
  kRgbd,    // depth-only segmentation and RGB target recognition (perception/)
};
const char* PerceptionModeName(PerceptionMode mode);
// "oracle" or "rgbd"; throws std::invalid_argument otherwise
PerceptionMode ParsePerceptionMode(const std::string& name);

// JSON: the mode's name ("oracle" or "rgbd")
void to_json(nlohmann::json& j, const PerceptionMode& mode);
void from_json(const nlohmann::json& j, PerceptionMode& mode);

// how the policy sees the heap. The RGB-D stack recognises the target from `target_views`
// images of it alone, dropped onto the empty bin of the heap's bin, camera and physics, and
// `target_views_tilted` more of it turned at random (RenderTargetViews).
struct PerceptionConfig {
  PerceptionMode mode = PerceptionMode::kOracle;
  SegmentationParams segmentation;       // the depth-only segmenter (rgbd)
  RecognitionParams recognition;         // the target comparator (rgbd)
  int target_views = 8;                  // images of the target at rest per heap (rgbd)
  int target_views_tilted = 24;          // and turned at random, as in a heap (rgbd)
  double target_view_settle_time = 2.0;  // s simulated per target drop at most
  int target_view_margin = 4;            // px around the target in its crops
};
MECHSEARCH_DECLARE_JSON(PerceptionConfig);

// everything a trial depends on besides the heap, the policy and the seed
struct TrialConfig {
  // physical: grasps executed by the simulated tools (execution); seed: full-state planners
  // and wrench-space rollouts (seed_simulator). Pushes are the same in both
  SimulatorMode simulator = SimulatorMode::kPhysical;
  PerceptionConfig perception;
  SearchConfig search;
  PlannerConfig planner;
  ExecutionConfig execution;
  SeedSimulatorConfig seed_simulator;
};
MECHSEARCH_DECLARE_JSON(TrialConfig);

// one executed action. Value type.
struct ActionRecord {
  Primitive primitive = Primitive::kSuction;
  int object = -1;  // object index in the heap
  bool on_target = false;
  double quality = 0;
  bool success = false;              // grasps: lifted out; pushes: executed
  std::string reason;                // the outcome's failure cause, if any
  std::vector<int> removed;          // objects that left the bin
  std::vector<std::string> removal;  // how (grasped, dragged, pushed_out, fell)
  int sim_steps = 0;
  int settle_steps = 0;  // of sim_steps, settling after the action
  PhaseSteps phases;     // sim_steps by phase, and the phases' wall time
  double plan_ms = 0, render_ms = 0, execute_ms = 0;
  double perceive_ms = 0;  // RGB-D: segmentation and recognition
};

// a whole trial. Value type.
struct TrialRecord {
  std::string policy;
  int num_objects = 0;  // N, objects in the heap at the start
  int heap_index = 0;
  uint64_t heap_seed = 0;
  int target = -1;
  bool success = false;
  TrialEnd end = TrialEnd::kNoAction;
  std::string reason;
  std::vector<ActionRecord> actions;
  int sim_steps = 0;
  long spin_limited = 0;  // object-steps slowed by HeapSim's angular-speed cap
  // RGB-D perception, over the observations of the trial: the target was visible (ground
  // truth), a mask was taken for the target, and that mask was really another object
  int views_target_visible = 0, views_target_recognised = 0, views_wrong_target = 0;
  int views_target_missed = 0;  // visible, yet no mask taken for the target (no mask matched)
  double wall_s = 0;
  double heap_s = 0;  // wall time of generating the heap (shared by its trials)

  int num_actions() const { return static_cast<int>(actions.size()); }
};

// called after each executed action with what the policy saw and did (for pictures)
using ActionObserver =
    std::function<void(const Observation&, const Decision&, const ActionRecord&)>;

// a trial driven one decision at a time: what RunTrial does, with each decision made by the
// caller (RunTrial's loop, a program's own policy, the Python environment). It starts on the
// heap's current state and ends by the seed's rules; record() is what RunTrial returns.
// Holds references to sim, renderer and recognizer, which must outlive it; copies config. Not
// copyable or movable (the observation refers into it).
class SearchTrial {
 public:
  // throws std::invalid_argument for RGB-D perception without a recogniser
  SearchTrial(HeapSim& sim, Renderer& renderer, const TrialConfig& config, uint64_t seed,
              const TargetRecognizer* recognizer = nullptr);
  SearchTrial(const SearchTrial&) = delete;
  SearchTrial& operator=(const SearchTrial&) = delete;

  // true once the trial has ended (record().end says how)
  bool done() const { return done_; }
  // what the policy sees now: rendered on the first call after each action, then the same
  // object, which stays valid and unchanged until this is called after the next action.
  // Throws std::logic_error once the trial is done.
  const Observation& observation();
  // the heap object a label of the current observation stands for; -1: none (or no label)
  int ObjectOfLabel(int label);
  // actions executed so far, and pushes among the last of them in a row
  int actions() const { return record_.num_actions(); }
  int consecutive_pushes() const { return consecutive_pushes_; }
  // the most actions the trial may take (the seed's 2N)
  int max_actions() const { return max_actions_; }
  // the policy's random stream (SearchPolicy::Prioritize) and the seed of the current
  // decision (SelectAction's): both as RunTrial draws them
  Rng& policy_rng() { return rng_; }
  uint64_t decision_seed() const;

  // executes a decision on the current observation. A decision not to act ends the trial
  // (push limit when it says so, else no action); so does a push that would be one more than
  // max_consecutive_pushes in a row, unexecuted. Returns the executed action's record, or null
  // when nothing was executed. Throws std::logic_error once done, std::invalid_argument
  // (nothing executed, the trial goes on) for a label not in the observation or an action
  // with non-finite or zero-length vectors. An exception from the executor ends the trial as
  // a sim error before it propagates.
  const ActionRecord* Apply(const Decision& decision);
  // ends the trial now, unexecuted, as `end` with `reason` (a no-op once done)
  void End(TrialEnd end, std::string reason);

  // the trial so far; once done, with its spin count and wall time
  const TrialRecord& record() const { return record_; }

 private:
  struct View;
  // ends the trial when the target is out of the bin or the actions are used up
  void CheckLimits();
  void Finish(TrialEnd end, std::string reason);

  HeapSim& sim_;
  Renderer& renderer_;
  TrialConfig config_;
  uint64_t seed_;
  const TargetRecognizer* recognizer_;
  std::shared_ptr<const ActionExecutor> executor_;  // chosen once from config_.simulator
  std::chrono::steady_clock::time_point start_;
  long spin_limited_before_ = 0;
  int max_actions_ = 0;
  Rng rng_;
  int consecutive_pushes_ = 0;
  bool done_ = false;
  std::vector<PastAction> history_;  // what each observation carries of the actions so far
  std::shared_ptr<View> view_;       // the last observation; null: none rendered yet
  bool stale_ = false;               // an action ran since view_ was rendered
  TrialRecord record_;
};

// the planners of a trial configuration for heaps of `heap` (its tools), one per primitive of
// `primitives`, each made for what the trial's simulator plans from (PlanningInputOf): the
// image planners in the physical mode; in the seed's, the full-state grasp planners on
// `tables` (required: throws std::invalid_argument without) and the image push planner.
// `tables` must outlive them. Checks the pair first (CheckSimulationConfig).
OwnedPlanners MakeTrialPlanners(const HeapConfig& heap, const TrialConfig& config,
                                const GraspTableStore* tables = nullptr,
                                const PrimitiveRegistry& primitives = PrimitiveRegistry::Builtin());

// throws std::invalid_argument, naming the setting, where the heap and trial
// configurations cannot run together: heap.max_object_mass under the seed's simulator,
// whose grasp tables are computed at the object set's masses
void CheckSimulationConfig(const HeapConfig& heap, SimulatorMode simulator);

// the policy acts on the heap from its current state until the trial ends; renders with
// the oracle (ground-truth masks and target identity, planning on rendered depth).
// In the seed's simulator mode the observation carries the simulation (obs.state) for the
// full-state planners, and grasps are wrench-space rollouts. A pure function of the heap
// state, policy, config and seed.
// With PerceptionMode::kRgbd a recogniser built from the target's images is required.
TrialRecord RunTrial(HeapSim& sim, Renderer& renderer, const SearchPolicy& policy,
                     const PlannerSet& planners, const TrialConfig& config, uint64_t seed,
                     const ActionObserver& observer = {},
                     const TargetRecognizer* recognizer = nullptr);

// the RGB-D recogniser of a heap's target: config.target_views images of it alone in the
// empty bin (the heap's bin, camera and physics), drawn from `seed`
TargetRecognizer MakeTargetRecognizer(const ObjectModel& target, const PerceptionConfig& config,
                                      const HeapConfig& heap, uint64_t seed, Renderer& renderer);

// the trial seed of a policy on a heap: independent streams per policy
uint64_t TrialSeed(uint64_t heap_seed, const std::string& policy);

// one JSON object per trial (the lines of trials.jsonl) and back; throws
// std::invalid_argument naming the field for a malformed record
nlohmann::json TrialToJson(const TrialRecord& trial);
TrialRecord TrialFromJson(const nlohmann::json& json);
// the JSON of a trial without its wall-clock figures: equal for two runs of the same trial
nlohmann::json TrialOutcomeJson(const TrialRecord& trial);

}  // namespace mechsearch
