// The rollout loop of a search trial and its record's JSON form.
#include "mechsearch/policies/search_trial.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <type_traits>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_fields.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/perception/target_views.h"
#include "mechsearch/policies/oracle.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

constexpr TrialEnd kAllEnds[] = {
    TrialEnd::kSuccess,   TrialEnd::kNoAction, TrialEnd::kPushLimit,  TrialEnd::kTargetRemoved,
    TrialEnd::kStepLimit, TrialEnd::kSimError, TrialEnd::kHeapFailed, TrialEnd::kWrongTarget};

// what the policy sees, and which object of the heap each of its labels is
struct PolicyView {
  Observation obs;
  std::vector<int> object_of_label;  // index = label; -1: no object (or not a label)
  bool target_visible = false;       // ground truth
  double render_ms = 0, perceive_ms = 0;
};

PolicyView Observe(HeapSim& sim, Renderer& renderer, const PerceptionConfig& config,
                   const TargetRecognizer* recognizer) {
  PolicyView v;
  const int target = sim.scene().heap.target;
  const auto t0 = Clock::now();
  if (config.mode == PerceptionMode::kOracle) {
    v.obs = OracleObservation(sim, renderer);
    v.render_ms = MillisecondsSince(t0);
    v.object_of_label.assign(static_cast<size_t>(sim.num_objects()) + 1, -1);
    for (int l : v.obs.Labels()) v.object_of_label[static_cast<size_t>(l)] = l - 1;
    v.target_visible = v.obs.target_label > 0;
    return v;
  }
  if (!recognizer) throw std::invalid_argument("RGB-D perception needs a target recogniser");
  const Camera& cam = sim.scene().spec.camera;
  const Frame f =
      renderer.Render(sim.model(), sim.data(), cam, kRenderDepth | kRenderModal | kRenderRgb);
  v.render_ms = MillisecondsSince(t0);
  const auto t1 = Clock::now();
  const Perception p = Perceive(f.depth, f.rgb, cam, sim.bin(), *recognizer, config.segmentation);
  v.perceive_ms = MillisecondsSince(t1);
  cv::Mat labels;
  p.segmentation.labels.convertTo(labels, CV_16UC1);
  v.obs = MakeObservation(f.depth, f.rgb, labels, cam, sim.bin(), p.recognition.target);
  // each segment is the object it mostly covers
  const int objects = sim.num_objects();
  std::vector<int> votes(static_cast<size_t>((p.segmentation.count + 1) * (objects + 1)), 0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* seg = p.segmentation.labels.ptr<int>(r);
    const uint16_t* gt = f.modal.ptr<uint16_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (seg[c] > 0 && seg[c] <= p.segmentation.count && gt[c] <= objects)
        ++votes[static_cast<size_t>(seg[c] * (objects + 1) + gt[c])];
    }
  }
  v.object_of_label.assign(static_cast<size_t>(p.segmentation.count) + 1, -1);
  for (int k = 1; k <= p.segmentation.count; ++k) {
    int best = 0;
    for (int o = 1; o <= objects; ++o) {
      if (votes[static_cast<size_t>(k * (objects + 1) + o)] > best)
        best = votes[static_cast<size_t>(k * (objects + 1) + o)],
        v.object_of_label[static_cast<size_t>(k)] = o - 1;
    }
  }
  v.target_visible = target >= 0 && cv::countNonZero(f.modal == target + 1) > 0;
  return v;
}

// a field of a trial line, with the field named when it is missing or mistyped
template <typename T>
T Field(const nlohmann::json& j, const char* name) {
  const auto it = j.find(name);
  if (it == j.end())
    throw std::invalid_argument(std::string("trial record has no field '") + name + "'");
  try {
    if constexpr (std::is_same_v<T, nlohmann::json>) {
      return *it;
    } else {
      // strict: an integer must be one and fit, 1.7 or 2^32 + 1 is not a heap index
      T value{};
      json_fields::ReadValue(*it, value);
      return value;
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("trial record field '") + name + "': " + e.what());
  }
}

// a decision's label shows in the view (its object may be none: an RGB-D segment over no
// object, which the executor then reports, as RunTrial always did), and its action's vectors
// are finite and its directions not zero; throws std::invalid_argument saying which not
void CheckDecision(const Observation& obs, const Decision& decision) {
  const Action& action = decision.action;
  if (decision.label <= 0 || decision.label > 65535 ||
      cv::countNonZero(obs.labels == decision.label) == 0) {
    throw std::invalid_argument("label " + std::to_string(decision.label) +
                                " is not in the current observation");
  }
  for (const Eigen::Vector3d* v : {&action.position, &action.direction, &action.approach}) {
    if (!v->allFinite()) throw std::invalid_argument("the action has a non-finite vector");
  }
  if (action.primitive == Primitive::kPush && !action.end.allFinite())
    throw std::invalid_argument("the push has a non-finite end point");
  if (action.direction.norm() < 1e-9 || action.approach.norm() < 1e-9)
    throw std::invalid_argument("the action has a zero-length direction");
}

// the record of an executed action on object `goal` of a trial whose target is `target`
ActionRecord RecordOf(const Decision& decision, int goal, int target, const ActionOutcome& outcome,
                      const PolicyView& view) {
  const Action& action = decision.action;
  ActionRecord a;
  a.primitive = action.primitive;
  a.object = goal;
  a.on_target = goal == target;
  a.quality = action.quality;
  a.success = a.primitive == Primitive::kPush ? outcome.executed : outcome.success;
  a.reason = outcome.reason;
  a.removed = outcome.removed;
  for (Removal r : outcome.removal_kind) a.removal.emplace_back(RemovalName(r));
  a.sim_steps = outcome.steps;
  a.settle_steps = outcome.settle_steps;
  a.phases = outcome.phases;
  a.plan_ms = decision.plan_ms;
  a.render_ms = view.render_ms;
  a.perceive_ms = view.perceive_ms;
  a.execute_ms = outcome.wall_seconds * 1000.0;
  return a;
}

}  // namespace

const char* PerceptionModeName(PerceptionMode mode) {
  return mode == PerceptionMode::kOracle ? "oracle" : "rgbd";
}

PerceptionMode ParsePerceptionMode(const std::string& name) {
  if (name == "oracle") return PerceptionMode::kOracle;
  if (name == "rgbd") return PerceptionMode::kRgbd;
  throw std::invalid_argument("unknown perception '" + name + "' (oracle, rgbd)");
}

const char* TrialEndName(TrialEnd end) {
  switch (end) {
    case TrialEnd::kSuccess:
      return "success";
    case TrialEnd::kNoAction:
      return "no_action";
    case TrialEnd::kPushLimit:
      return "push_limit";
    case TrialEnd::kTargetRemoved:
      return "target_removed";
    case TrialEnd::kStepLimit:
      return "step_limit";
    case TrialEnd::kSimError:
      return "sim_error";
    case TrialEnd::kHeapFailed:
      return "heap_failed";
    case TrialEnd::kWrongTarget:
      return "wrong_target";
  }
  return "?";
}

TrialEnd ParseTrialEnd(const std::string& name) {
  for (TrialEnd e : kAllEnds) {
    if (name == TrialEndName(e)) return e;
  }
  throw std::invalid_argument("unknown trial end '" + name + "'");
}

TargetRecognizer MakeTargetRecognizer(const ObjectModel& target, const PerceptionConfig& config,
                                      const HeapConfig& heap, uint64_t seed, Renderer& renderer) {
  TargetViewParams vp;
  vp.k = config.target_views;
  vp.tilted = config.target_views_tilted;
  vp.seed = seed;
  vp.bin = heap.bin;
  vp.camera = heap.camera;
  vp.physics = heap.physics;
  vp.max_settle_time = config.target_view_settle_time;
  vp.margin = config.target_view_margin;
  return TargetRecognizer(RenderTargetViews(target, vp, renderer), config.recognition);
}

void CheckSimulationConfig(const HeapConfig& heap, SimulatorMode simulator) {
  if (PlanningInputOf(simulator) == PlanningInput::kFullState && heap.max_object_mass > 0.0) {
    throw std::invalid_argument(
        "heap.max_object_mass works only with the physical simulator: the seed simulator's "
        "grasp tables are computed at the object set's masses");
  }
}

OwnedPlanners MakeTrialPlanners(const HeapConfig& heap, const TrialConfig& config,
                                const GraspTableStore* tables,
                                const PrimitiveRegistry& primitives) {
  CheckSimulationConfig(heap, config.simulator);
  // the image planners' calibrations are checked in every mode, used or not
  config.planner.suction_calibration.Validate();
  config.planner.jaw_calibration.Validate();
  // each primitive's planner for what the mode plans from
  return OwnedPlanners(primitives,
                       PlannerContext{PlanningInputOf(config.simulator), heap.tools, config.planner,
                                      config.seed_simulator.rollout.approach, tables});
}

uint64_t TrialSeed(uint64_t heap_seed, const std::string& policy) {
  // FNV-1a of the name: a policy's stream does not depend on which others run
  const uint64_t h = Fnv1a(policy, kFnvOffsetOfRecords);
  return DeriveSeed(heap_seed, h);
}

struct SearchTrial::View {
  PolicyView v;
};

SearchTrial::SearchTrial(HeapSim& sim, Renderer& renderer, const TrialConfig& config, uint64_t seed,
                         const TargetRecognizer* recognizer)
    : sim_(sim),
      renderer_(renderer),
      config_(config),
      seed_(seed),
      recognizer_(recognizer),
      executor_(
          MakeActionExecutor(config.simulator, config.execution, config.seed_simulator.rollout)),
      start_(Clock::now()),
      spin_limited_before_(sim.spin_limited_steps()),
      rng_(DeriveSeed(seed, 1)) {
  if (config.perception.mode == PerceptionMode::kRgbd && !recognizer) {
    throw std::invalid_argument("RGB-D perception needs a target recogniser");
  }
  record_.target = sim.scene().heap.target;
  for (int k = 0; k < sim.num_objects(); ++k) record_.num_objects += !sim.parked(k);
  max_actions_ = config.search.actions_per_object * record_.num_objects;
  CheckLimits();
}

uint64_t SearchTrial::decision_seed() const {
  return DeriveSeed(seed_, 100 + static_cast<uint64_t>(record_.num_actions()));
}

void SearchTrial::Finish(TrialEnd end, std::string reason) {
  record_.end = end;
  record_.success = end == TrialEnd::kSuccess;
  record_.reason = std::move(reason);
  record_.spin_limited = sim_.spin_limited_steps() - spin_limited_before_;
  record_.wall_s = MillisecondsSince(start_) / 1000.0;
  done_ = true;
}

void SearchTrial::End(TrialEnd end, std::string reason) {
  if (!done_) Finish(end, std::move(reason));
}

void SearchTrial::CheckLimits() {
  if (record_.target < 0 || sim_.parked(record_.target)) {
    Finish(TrialEnd::kTargetRemoved, "the target is not in the bin");
  } else if (record_.num_actions() >= max_actions_) {
    Finish(TrialEnd::kStepLimit,
           std::to_string(max_actions_) + " actions without extracting the target");
  }
}

const Observation& SearchTrial::observation() {
  if (done_) throw std::logic_error("the trial is over: it has no observation");
  if (view_ && !stale_) return view_->v.obs;
  // observe (oracle or RGB-D perception) and count what perception saw
  view_ = std::make_shared<View>();
  stale_ = false;
  view_->v = Observe(sim_, renderer_, config_.perception, recognizer_);
  if (PlanningInputOf(config_.simulator) == PlanningInput::kFullState) view_->v.obs.state = &sim_;
  view_->v.obs.history = history_;
  const PolicyView& v = view_->v;
  record_.views_target_visible += v.target_visible;
  record_.views_target_missed += v.target_visible && v.obs.target_label == 0;
  if (v.obs.target_label > 0) {
    ++record_.views_target_recognised;
    record_.views_wrong_target +=
        v.object_of_label[static_cast<size_t>(v.obs.target_label)] != record_.target;
  }
  return v.obs;
}

int SearchTrial::ObjectOfLabel(int label) {
  if (done_) return -1;
  observation();
  const std::vector<int>& of = view_->v.object_of_label;
  if (label <= 0 || static_cast<size_t>(label) >= of.size()) return -1;
  return of[static_cast<size_t>(label)];
}

const ActionRecord* SearchTrial::Apply(const Decision& decision) {
  if (done_) throw std::logic_error("the trial is over: no more actions");
  const Observation& obs = observation();
  if (!decision.act) {
    Finish(decision.stop == StopReason::kPushLimit ? TrialEnd::kPushLimit : TrialEnd::kNoAction,
           decision.reason);
    return nullptr;
  }
  // a decision made outside SelectAction is checked before anything moves
  const Action& action = decision.action;
  CheckDecision(obs, decision);
  const int goal = ObjectOfLabel(decision.label);
  if (action.primitive == Primitive::kPush &&
      consecutive_pushes_ >= config_.search.max_consecutive_pushes) {
    Finish(TrialEnd::kPushLimit, "more than " +
                                     std::to_string(config_.search.max_consecutive_pushes) +
                                     " consecutive pushes");
    return nullptr;
  }
  // execute by the trial's simulator, randomised (the robot's pose error) from the trial's
  // stream; the next observation is rendered anew
  const PolicyView& view = view_->v;
  stale_ = true;
  const bool believed_target = decision.label == obs.target_label;
  ActionOutcome outcome;
  try {
    outcome = executor_->Execute(
        sim_, action, goal,
        DeriveSeed(seed_, 1000000 + static_cast<uint64_t>(record_.num_actions())));
  } catch (const std::exception& e) {
    // the simulation may have moved: the trial ends here, on record
    Finish(TrialEnd::kSimError, e.what());
    throw;
  }
  const ActionRecord a = RecordOf(decision, goal, record_.target, outcome, view);
  record_.sim_steps += outcome.steps;
  record_.actions.push_back(a);
  history_.push_back({a.primitive, decision.label, action.position, a.success});
  consecutive_pushes_ = a.primitive == Primitive::kPush ? consecutive_pushes_ + 1 : 0;
  // the seed's ends after an action, then the limits before the next
  if (outcome.reason.rfind("physics unstable", 0) == 0) {
    Finish(TrialEnd::kSimError, outcome.reason);
  } else if (a.on_target && a.primitive != Primitive::kPush && outcome.success) {
    Finish(TrialEnd::kSuccess, "");
  } else if (believed_target && a.primitive != Primitive::kPush && outcome.success) {
    // RGB-D: the policy lifted out what it took for the target, and it was not
    Finish(TrialEnd::kWrongTarget,
           "lifted object " + std::to_string(goal) + ", taken for the target");
  } else if (std::find(a.removed.begin(), a.removed.end(), record_.target) != a.removed.end()) {
    Finish(TrialEnd::kTargetRemoved, std::string("the target left the bin during a ") +
                                         PrimitiveName(a.primitive) + " on object " +
                                         std::to_string(goal));
  } else {
    CheckLimits();
  }
  return &record_.actions.back();
}

TrialRecord RunTrial(HeapSim& sim, Renderer& renderer, const SearchPolicy& policy,
                     const PlannerSet& planners, const TrialConfig& config, uint64_t seed,
                     const ActionObserver& observer, const TargetRecognizer* recognizer) {
  SearchTrial trial(sim, renderer, config, seed, recognizer);
  while (!trial.done()) {
    // observe, rank, select, execute
    const Observation obs = trial.observation();
    const std::vector<int> priority = policy.Prioritize(obs, trial.policy_rng());
    const Decision decision = SelectAction(policy, config.search, obs, priority, planners,
                                           trial.consecutive_pushes(), trial.decision_seed());
    const ActionRecord* executed = trial.Apply(decision);
    if (executed && observer) observer(obs, decision, *executed);
  }
  return trial.record();
}

namespace {

nlohmann::json PhaseStepsJson(const PhaseSteps& p) {
  return {{"approach", p.approach}, {"skipped", p.skipped}, {"grip", p.grip},    {"lift", p.lift},
          {"held", p.held},         {"settle", p.settle},   {"asleep", p.asleep}};
}

nlohmann::json PhaseMsJson(const PhaseSteps& p) {
  return {{"approach", p.approach_ms},
          {"grip", p.grip_ms},
          {"lift", p.lift_ms},
          {"held", p.held_ms},
          {"settle", p.settle_ms}};
}

PhaseSteps PhaseStepsFromJson(const nlohmann::json& steps, const nlohmann::json& ms) {
  PhaseSteps p;
  p.approach = Field<int>(steps, "approach");
  p.skipped = Field<int>(steps, "skipped");
  p.grip = Field<int>(steps, "grip");
  p.lift = Field<int>(steps, "lift");
  p.held = Field<int>(steps, "held");
  p.settle = Field<int>(steps, "settle");
  p.asleep = steps.value("asleep", 0L);
  p.approach_ms = ms.value("approach", 0.0);
  p.grip_ms = ms.value("grip", 0.0);
  p.lift_ms = ms.value("lift", 0.0);
  p.held_ms = ms.value("held", 0.0);
  p.settle_ms = ms.value("settle", 0.0);
  return p;
}

}  // namespace

nlohmann::json TrialToJson(const TrialRecord& t) {
  nlohmann::json actions = nlohmann::json::array();
  for (const ActionRecord& a : t.actions) {
    actions.push_back({{"primitive", PrimitiveName(a.primitive)},
                       {"object", a.object},
                       {"on_target", a.on_target},
                       {"quality", a.quality},
                       {"success", a.success},
                       {"reason", a.reason},
                       {"removed", a.removed},
                       {"removal", a.removal},
                       {"sim_steps", a.sim_steps},
                       {"settle_steps", a.settle_steps},
                       {"phase_steps", PhaseStepsJson(a.phases)},
                       {"phase_ms", PhaseMsJson(a.phases)},
                       {"plan_ms", a.plan_ms},
                       {"render_ms", a.render_ms},
                       {"execute_ms", a.execute_ms},
                       {"perceive_ms", a.perceive_ms}});
  }
  return {{"policy", t.policy},
          {"num_objects", t.num_objects},
          {"heap_index", t.heap_index},
          {"heap_seed", t.heap_seed},
          {"target", t.target},
          {"success", t.success},
          {"end", TrialEndName(t.end)},
          {"reason", t.reason},
          {"num_actions", t.num_actions()},
          {"actions", actions},
          {"sim_steps", t.sim_steps},
          {"spin_limited", t.spin_limited},
          {"wall_s", t.wall_s},
          {"views_target_visible", t.views_target_visible},
          {"views_target_recognised", t.views_target_recognised},
          {"views_wrong_target", t.views_wrong_target},
          {"views_target_missed", t.views_target_missed},
          {"heap_s", t.heap_s}};
}

nlohmann::json TrialOutcomeJson(const TrialRecord& t) {
  nlohmann::json j = TrialToJson(t);
  j.erase("wall_s");
  j.erase("heap_s");
  for (auto& a : j["actions"]) {
    for (const char* k : {"plan_ms", "render_ms", "execute_ms", "perceive_ms", "phase_ms"})
      a.erase(k);
  }
  return j;
}

TrialRecord TrialFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("trial record is not a JSON object");
  TrialRecord t;
  t.policy = Field<std::string>(j, "policy");
  t.num_objects = Field<int>(j, "num_objects");
  t.heap_index = Field<int>(j, "heap_index");
  if (t.num_objects < 1 || t.num_objects > kMaxHeapObjects)
    throw std::invalid_argument("trial record field 'num_objects' outside 1.." +
                                std::to_string(kMaxHeapObjects));
  if (t.heap_index < 0) throw std::invalid_argument("trial record field 'heap_index' is negative");
  t.heap_seed = Field<uint64_t>(j, "heap_seed");
  t.target = Field<int>(j, "target");
  t.success = Field<bool>(j, "success");
  t.end = ParseTrialEnd(Field<std::string>(j, "end"));
  t.reason = Field<std::string>(j, "reason");
  t.sim_steps = Field<int>(j, "sim_steps");
  t.spin_limited = Field<long>(j, "spin_limited");
  t.views_target_visible = j.value("views_target_visible", 0);
  t.views_target_recognised = j.value("views_target_recognised", 0);
  t.views_wrong_target = j.value("views_wrong_target", 0);
  t.views_target_missed = j.value("views_target_missed", 0);
  t.wall_s = Field<double>(j, "wall_s");
  t.heap_s = Field<double>(j, "heap_s");
  for (const nlohmann::json& aj : Field<nlohmann::json>(j, "actions")) {
    ActionRecord a;
    a.primitive = ParsePrimitive(Field<std::string>(aj, "primitive"));
    a.object = Field<int>(aj, "object");
    a.on_target = Field<bool>(aj, "on_target");
    a.quality = Field<double>(aj, "quality");
    a.success = Field<bool>(aj, "success");
    a.reason = Field<std::string>(aj, "reason");
    a.removed = Field<std::vector<int>>(aj, "removed");
    a.removal = Field<std::vector<std::string>>(aj, "removal");
    a.sim_steps = Field<int>(aj, "sim_steps");
    a.settle_steps = Field<int>(aj, "settle_steps");
    // phases: recorded since 0.2.0+issue 14; older trials have none
    if (aj.contains("phase_steps"))
      a.phases =
          PhaseStepsFromJson(aj["phase_steps"], aj.value("phase_ms", nlohmann::json::object()));
    a.plan_ms = Field<double>(aj, "plan_ms");
    a.render_ms = Field<double>(aj, "render_ms");
    a.execute_ms = Field<double>(aj, "execute_ms");
    a.perceive_ms = aj.value("perceive_ms", 0.0);
    t.actions.push_back(std::move(a));
  }
  return t;
}

}  // namespace mechsearch
