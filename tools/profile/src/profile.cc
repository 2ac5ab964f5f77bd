#include "mechsearch/profile/profile.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "mechsearch/base/statistics.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/perception/target_views.h"
#include "mechsearch/policies/oracle.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// MuJoCo's timers in microseconds of the steady clock
mjtNum MicrosecondsNow() {
  return static_cast<mjtNum>(
      std::chrono::duration<double, std::micro>(Clock::now().time_since_epoch()).count());
}

// MuJoCo's step timers: the indented ones add up to the step (collision is broad and narrow
// phase, shown under it); the integrator's advance is timed apart since MuJoCo 3
constexpr std::pair<int, const char*> kMujocoTimers[] = {
    {mjTIMER_STEP, "mj_step (all)"},
    {mjTIMER_POS_KINEMATICS, "  kinematics"},
    {mjTIMER_POS_INERTIA, "  inertia"},
    {mjTIMER_POS_COLLISION, "  collision (broad + narrow)"},
    {mjTIMER_COL_BROAD, "    broad phase"},
    {mjTIMER_COL_NARROW, "    narrow phase"},
    {mjTIMER_POS_MAKE, "  make constraints"},
    {mjTIMER_POS_PROJECT, "  project constraints"},
    {mjTIMER_VELOCITY, "  velocity"},
    {mjTIMER_ACTUATION, "  actuation"},
    {mjTIMER_CONSTRAINT, "  constraint solve"},
    {mjTIMER_ADVANCE, "  advance (integrator)"},
};

// the phases' costs, listed where each first appeared
struct PhaseTable {
  std::map<std::string, PhaseCost> phases;
  std::vector<std::string> order;  // first appearance, the table's order

  PhaseCost& Entry(const std::string& key) {
    if (!phases.count(key)) order.push_back(key);
    return phases[key];
  }
  void Add(const std::string& name, const char* group, double ms) {
    PhaseCost& p = Entry(name);
    p.name = name;
    p.group = group;
    p.ms.push_back(ms);
    p.total_ms += ms;
  }
  // heap phases, rollout phases, details, MuJoCo timers
  std::vector<PhaseCost> Ordered() {
    std::vector<PhaseCost> out;
    for (const char* group : {"heap", "rollout", "detail", "mujoco"}) {
      for (const std::string& name : order) {
        if (phases[name].group == group) out.push_back(phases[name]);
      }
      for (auto& [name, p] : phases) {
        if (p.group == group && std::find(order.begin(), order.end(), name) == order.end())
          out.push_back(p);
      }
    }
    return out;
  }
};

// where an action's steps went, per primitive and phase
using ActionPhases = std::map<std::pair<std::string, std::string>, ActionPhaseCost>;

// the per-step figure of each MuJoCo timer accumulated in d since `before`
void AddMujocoTimers(const mjData* d, const std::vector<mjTimerStat>& before, const char* scope,
                     PhaseTable& table) {
  const int steps = d->timer[mjTIMER_STEP].number - before[mjTIMER_STEP].number;
  if (steps <= 0) return;
  for (const auto& [id, name] : kMujocoTimers) {
    const double us = d->timer[id].duration - before[static_cast<size_t>(id)].duration;
    const std::string key = std::string(scope) + name;
    PhaseCost& p = table.Entry(key);
    p.name = std::string(scope) + ": " + name;
    p.group = "mujoco";
    p.ms.push_back(us / 1000.0 / steps);  // per step
    p.total_ms += us / 1000.0;
  }
}

std::vector<mjTimerStat> Timers(const mjData* d) { return {d->timer, d->timer + mjNTIMER}; }

// MuJoCo's global timer callback, set for one scope and restored however it ends (a throw
// included). Neither copyable nor movable.
class ScopedMujocoTimer {
 public:
  explicit ScopedMujocoTimer(mjfTime timer) : previous_(mjcb_time) { mjcb_time = timer; }
  ~ScopedMujocoTimer() { mjcb_time = previous_; }
  ScopedMujocoTimer(const ScopedMujocoTimer&) = delete;
  ScopedMujocoTimer& operator=(const ScopedMujocoTimer&) = delete;

 private:
  mjfTime previous_;
};

// the stages of one action timed again on the same observation: the mask, the point image,
// the render's parts, perception, and each planner once
void TimeActionDetails(const ProfileConfig& cfg, HeapSim& sim, Renderer& renderer,
                       const OwnedPlanners& planners, const TargetRecognizer* recognizer,
                       const Observation& obs, const Decision& d, PhaseTable& table) {
  auto t0 = Clock::now();
  const cv::Mat mask = obs.Mask(d.label);
  auto t1 = Clock::now();
  table.Add("  detail: mask extraction (one label)", "detail", Ms(t0, t1));
  const Observation again =
      MakeObservation(obs.depth, obs.rgb, obs.labels, obs.camera, obs.bin, obs.target_label);
  auto t2 = Clock::now();
  table.Add("  detail: deproject + normals", "detail", Ms(t1, t2));
  // the render again, split into its stages
  const Frame f = renderer.Render(sim.model(), sim.data(), sim.scene().spec.camera,
                                  kRenderDepth | kRenderModal);
  table.Add("  detail: render: scene update", "detail", f.timings.scene);
  table.Add("  detail: render: draw (depth + ids)", "detail", f.timings.draw);
  table.Add("  detail: render: readback", "detail", f.timings.readback);
  table.Add("  detail: render: decode depth + ids", "detail", f.timings.decode);
  // perception on a colour render of the same state
  if (recognizer) {
    const Frame c = renderer.Render(sim.model(), sim.data(), sim.scene().spec.camera,
                                    kRenderDepth | kRenderRgb);
    const Perception p = Perceive(c.depth, c.rgb, sim.scene().spec.camera, sim.bin(), *recognizer);
    table.Add("  detail: perception: segment depth", "detail", p.segment_ms);
    table.Add("  detail: perception: recognise target", "detail", p.recognize_ms);
  }
  const PlannerSet view = planners.view();
  for (const PlannerSlot& slot : view.slots) {
    const ActionPlanner* p = slot.planner;
    // the full-state planners read the simulation, which the action has since changed:
    // their cost is in the rollout's plan rows, not re-timed here
    if (PlanningInputOf(cfg.trial.simulator) == PlanningInput::kFullState &&
        slot.role == SelectionRole::kGrasp)
      continue;
    auto p0 = Clock::now();
    (void)p->Plan(again, mask, 7);
    table.Add(std::string("  detail: plan ") + PrimitiveName(p->primitive()) + " (one object)",
              "detail", Ms(p0, Clock::now()));
  }
}

// the rollout's own figures of one action, and where its steps went
void AddActionRows(const ProfileConfig& cfg, const Decision& d, const ActionRecord& a,
                   PhaseTable& table, ActionPhases& action_phases) {
  const bool rgbd = cfg.trial.perception.mode == PerceptionMode::kRgbd;
  table.Add(rgbd ? "rollout: observe (render depth + colour + ids, deproject)"
                 : "rollout: observe (render depth + masks, deproject)",
            "rollout", a.render_ms);
  if (rgbd) table.Add("rollout: perceive (segment + recognise)", "rollout", a.perceive_ms);
  table.Add("rollout: select (all planner calls)", "rollout", d.plan_ms);
  table.Add(std::string("rollout: execute ") + PrimitiveName(a.primitive) + " (motion + settle)",
            "rollout", a.execute_ms);
  const PhaseSteps& ph = a.phases;
  const std::pair<const char*, std::pair<int, double>> parts[] = {
      {"approach", {ph.approach, ph.approach_ms}},
      {"grip", {ph.grip, ph.grip_ms}},
      {"lift", {ph.lift, ph.lift_ms}},
      {"lift, heap held", {ph.held, ph.held_ms}},
      {"settle", {ph.settle, ph.settle_ms}}};
  for (const auto& [phase, cost] : parts) {
    ActionPhaseCost& c = action_phases[{PrimitiveName(a.primitive), phase}];
    c.primitive = PrimitiveName(a.primitive);
    c.phase = phase;
    ++c.actions;
    c.steps += cost.first;
    c.total_ms += cost.second;
    if (std::string(phase) == "approach") c.skipped += ph.skipped;
  }
}

// primitives in their enum order, phases in the order of an action
std::vector<ActionPhaseCost> OrderedActionPhases(const ActionPhases& action_phases) {
  std::vector<ActionPhaseCost> out;
  for (const char* primitive : {"suction", "jaw", "push"}) {
    for (const char* phase : {"approach", "grip", "lift", "lift, heap held", "settle"}) {
      const auto it = action_phases.find({primitive, phase});
      if (it != action_phases.end() && (it->second.steps > 0 || it->second.skipped > 0))
        out.push_back(it->second);
    }
  }
  return out;
}

}  // namespace

ProfileResult RunProfile(const ObjectSet& objects, const ProfileConfig& cfg,
                         const std::function<void(int, int)>& progress) {
  const auto start = Clock::now();
  const ScopedMujocoTimer timer(MicrosecondsNow);
  ProfileResult r;
  PhaseTable table;
  ActionPhases action_phases;
  HeapConfig hc = cfg.heap;
  hc.num_objects = cfg.num_objects;
  HeapGenerator generator(objects, hc);
  Renderer renderer;
  // the seed's simulator: its grasp tables (their loading is part of the first plans)
  const std::unique_ptr<GraspTableStore> tables =
      MakeGraspTableStore(objects, cfg.trial.simulator, cfg.trial.seed_simulator, cfg.heap.tools);
  const OwnedPlanners planners = MakeTrialPlanners(cfg.heap, cfg.trial, tables.get());
  const std::unique_ptr<SearchPolicy> policy = MakeSearchPolicy(cfg.policy);
  for (int h = 0; h < cfg.heaps; ++h) {
    const uint64_t seed = DeriveSeed(cfg.seed, static_cast<uint64_t>(h));
    // heap generation: its own phase timers, and MuJoCo's during the drop and settle
    HeapScene scene = generator.Generate(seed, renderer);
    const HeapTimings& t = scene.heap.timings;
    table.Add("heap: load objects", "heap", 1e3 * t.load);
    table.Add("heap: MJCF build", "heap", 1e3 * t.build);
    table.Add("heap: model compile", "heap", 1e3 * t.compile);
    table.Add("heap: drop + settle steps", "heap", 1e3 * t.settle);
    table.Add("heap: render masks (target choice)", "heap", 1e3 * t.render);
    r.steps_heap += t.steps;
    HeapSim sim(std::move(scene));
    AddMujocoTimers(sim.data(), std::vector<mjTimerStat>(mjNTIMER, mjTimerStat{0, 0}), "heap",
                    table);
    // the target's images for recognition (perception details, and the policy under rgbd)
    std::optional<TargetRecognizer> recognizer;
    if (sim.scene().heap.target >= 0) {
      const auto v0 = Clock::now();
      recognizer.emplace(
          MakeTargetRecognizer(sim.scene().models[static_cast<size_t>(sim.scene().heap.target)],
                               cfg.trial.perception, cfg.heap, DeriveSeed(seed, 55), renderer));
      table.Add("heap: target images (k = " + std::to_string(cfg.trial.perception.target_views) +
                    ", for recognition)",
                "heap", Ms(v0, Clock::now()));
    }
    sim.Restore(sim.Save());
    const std::vector<mjTimerStat> before = Timers(sim.data());
    // the rollout, with each stage of an action timed again on the same observation
    const TargetRecognizer* rec = recognizer ? &*recognizer : nullptr;
    const TrialRecord trial = RunTrial(
        sim, renderer, *policy, planners.view(), cfg.trial, TrialSeed(seed, cfg.policy),
        [&](const Observation& obs, const Decision& d, const ActionRecord& a) {
          TimeActionDetails(cfg, sim, renderer, planners, rec, obs, d, table);
          AddActionRows(cfg, d, a, table, action_phases);
          ++r.actions;
        },
        rec);
    r.steps_rollout += trial.sim_steps;
    AddMujocoTimers(sim.data(), before, "rollout", table);
    ++r.heaps;
    if (progress) progress(h + 1, cfg.heaps);
  }
  r.phases = table.Ordered();
  r.action_phases = OrderedActionPhases(action_phases);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  r.peak_rss_kb = usage.ru_maxrss;
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

nlohmann::json ProfileToJson(const ProfileResult& r, const ProfileConfig& cfg) {
  nlohmann::json phases = nlohmann::json::array();
  for (const PhaseCost& p : r.phases) {
    phases.push_back({{"phase", p.name},
                      {"group", p.group},
                      {"samples", p.ms.size()},
                      {"median_ms", Median(p.ms)},
                      {"p95_ms", Quantile(p.ms, 0.95)},
                      {"total_ms", p.total_ms}});
  }
  nlohmann::json action_phases = nlohmann::json::array();
  for (const ActionPhaseCost& c : r.action_phases) {
    action_phases.push_back({{"primitive", c.primitive},
                             {"phase", c.phase},
                             {"actions", c.actions},
                             {"steps", c.steps},
                             {"skipped_steps", c.skipped},
                             {"total_ms", c.total_ms}});
  }
  return {{"num_objects", cfg.num_objects},
          {"heaps", r.heaps},
          {"action_phases", action_phases},
          {"policy", cfg.policy},
          {"actions", r.actions},
          {"steps_heap", r.steps_heap},
          {"steps_rollout", r.steps_rollout},
          {"wall_s", r.wall_s},
          {"peak_rss_kb", r.peak_rss_kb},
          {"phases", phases}};
}

std::string ProfileTable(const ProfileResult& r) {
  std::map<std::string, double> group_total;
  for (const PhaseCost& p : r.phases) {
    // shares: heap and rollout phases of the wall time; MuJoCo timers of mj_step
    if (p.group == "mujoco") {
      if (p.name.find("mj_step") != std::string::npos)
        group_total["mujoco " + p.name.substr(0, p.name.find(':'))] = p.total_ms;
    } else if (p.group != "detail") {
      group_total[p.group] += p.total_ms;
    }
  }
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-52s %7s %10s %10s %9s %7s\n", "phase", "calls", "median_ms",
                "p95_ms", "total_s", "share");
  out += line;
  for (const PhaseCost& p : r.phases) {
    // details are shares of the rollout they are part of
    const std::string key = p.group == "mujoco"   ? "mujoco " + p.name.substr(0, p.name.find(':'))
                            : p.group == "detail" ? "rollout"
                                                  : p.group;
    const double total = group_total[key];
    std::snprintf(line, sizeof(line), "%-52s %7zu %10.3f %10.3f %9.2f %6.1f%%\n", p.name.c_str(),
                  p.ms.size(), Median(p.ms), Quantile(p.ms, 0.95), p.total_ms / 1000.0,
                  total > 0 ? 100.0 * p.total_ms / total : 0.0);
    out += line;
  }
  return out;
}

std::string ActionPhaseTable(const ProfileResult& r) {
  long all_steps = 0;
  double all_ms = 0;
  for (const ActionPhaseCost& c : r.action_phases) all_steps += c.steps, all_ms += c.total_ms;
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-26s %8s %14s %14s %11s %9s %7s\n", "action phase", "actions",
                "steps/action", "skipped/action", "ms/step", "total_s", "share");
  out += line;
  for (const ActionPhaseCost& c : r.action_phases) {
    const std::string name = c.primitive + ": " + c.phase;
    std::snprintf(line, sizeof(line), "%-26s %8d %14.1f %14.1f %11.3f %9.2f %6.1f%%\n",
                  name.c_str(), c.actions, static_cast<double>(c.steps) / c.actions,
                  static_cast<double>(c.skipped) / c.actions,
                  c.steps > 0 ? c.total_ms / static_cast<double>(c.steps) : 0.0,
                  c.total_ms / 1000.0, all_ms > 0 ? 100.0 * c.total_ms / all_ms : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof(line),
                "(%ld steps in all; ms/step is the phase's wall time per simulated step)\n",
                all_steps);
  out += line;
  return out;
}

}  // namespace mechsearch
