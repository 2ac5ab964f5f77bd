#include "mechsearch/sim/wrench_rollout.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "clear_of_heap.h"
#include "mechsearch/base/random.h"
#include "outcome_internal.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;
using internal::MsSince;

// with the motion lift and nothing touching the object: how many more steps until its lowest
// point `low` is above `clear`, stepping from step index `s` on (each step's velocity is
// a dt (s + 1) less what gravity takes within the step; the free joint's damping is
// neglected); -1 when that is not before max_steps
int StepsToClear(double low, double clear, double a, double g, double dt, int s, int max_steps) {
  int n = 0;
  for (; low <= clear; ++n, ++s) {
    if (s >= max_steps) return -1;
    low += dt * dt * (a * (s + 1) - g);
  }
  return n;
}

// records object k as removed and takes it out of play
void Remove(HeapSim& sim, int k, Removal kind, ActionOutcome& out) {
  out.removed.push_back(k);
  out.removal_kind.push_back(kind);
  sim.Park(k);
}

// lifts object `goal` until it is clear of the rim: m (g + a) upward at the centre of mass,
// or the motion of that acceleration with the object's turning held, whatever its load.
// Counts the steps (and those taken in closed form) into out; true when it got clear
bool LiftOut(HeapSim& sim, int goal, const WrenchRolloutConfig& config,
             const ExecutionConfig& physical, ActionOutcome& out) {
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  const int body = sim.ObjectBody(goal);
  const int dof = m->jnt_dofadr[m->body_jntadr[body]];
  const double dt = m->opt.timestep;
  const double force = m->body_mass[body] * (-m->opt.gravity[2] + config.lift_acceleration);
  const double clear = sim.bin().height + config.lift_clearance;
  const int max_steps = static_cast<int>(std::ceil(config.max_lift_time / dt));
  const double g = -m->opt.gravity[2];
  const bool may_finish = config.finish_clear_lift && config.lift == LiftModel::kMotion;
  const auto lift_start = Clock::now();
  bool lifted = false;
  for (int s = 0; s < max_steps && !lifted; ++s) {
    if (config.lift == LiftModel::kMotion) {
      // the free joint's velocity: straight up at a t, no turning (a held object)
      for (int i = 0; i < 6; ++i) d->qvel[dof + i] = 0.0;
      d->qvel[dof + 2] = config.lift_acceleration * dt * (s + 1);
    } else {
      d->xfrc_applied[6 * body + 2] = force;
    }
    sim.Step();
    ++out.phases.lift;
    const double low = sim.ObjectBox(goal).min().z();
    lifted = low > clear;
    if (lifted || !may_finish || !internal::TouchesOnlyTheTool(sim, goal, {})) continue;
    // touching nothing, the object rises straight out: when nothing else can reach it
    // before it is out, the rest of the lift is taken in closed form, the heap held for it
    const int left = StepsToClear(low, clear, config.lift_acceleration, g, dt, s + 1, max_steps);
    if (left < 0) continue;
    const std::vector<Eigen::AlignedBox3d> heap =
        internal::HeapBoxes(sim, goal, left * dt, physical.clear_gap);
    if (internal::Overlaps(sim.ObjectBox(goal), heap)) continue;
    out.phases.held = left;
    lifted = true;
  }
  d->xfrc_applied[6 * body + 2] = 0.0;
  out.phases.lift_ms = MsSince(lift_start);
  out.steps = out.phases.lift + out.phases.held;
  return lifted;
}

// lets the riders of a lifted object go at rest where they are, once it has left, and steps
// until each is back below the rim (or out of the bin) or max_lift_time has passed: the
// heap's settle, which stops at the first step at rest, must not find one at the top of a
// bounce; returns the steps taken
int DropRiders(HeapSim& sim, const std::vector<int>& riders, const WrenchRolloutConfig& config) {
  if (riders.empty()) return 0;
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  for (int k : riders) {
    const int dof = m->jnt_dofadr[m->body_jntadr[sim.ObjectBody(k)]];
    for (int i = 0; i < 6; ++i) d->qvel[dof + i] = 0.0;
  }
  auto above_rim = [&] {
    return std::any_of(riders.begin(), riders.end(), [&](int k) {
      return !sim.parked(k) && sim.ObjectBox(k).min().z() >= sim.bin().height;
    });
  };
  const int max_steps = static_cast<int>(std::ceil(config.max_lift_time / m->opt.timestep));
  int steps = 0;
  for (; steps < max_steps && above_rim(); ++steps) sim.Step();
  return steps;
}

}  // namespace

double RolloutQuality(double quality, int samples, uint64_t seed) {
  if (samples <= 0) return quality;
  Rng rng(DeriveSeed(seed, 1));  // the rollout's own stream of the execution's seed
  int held = 0;
  for (int i = 0; i < samples; ++i) held += rng.Uniform() < quality ? 1 : 0;
  return static_cast<double>(held) / samples;
}

ActionOutcome ExecuteWrenchRollout(HeapSim& sim, const Action& action, int goal,
                                   const WrenchRolloutConfig& config,
                                   const ExecutionConfig& physical, uint64_t seed) {
  // pushes move a tool through the heap, as in the physical mode
  if (action.primitive == Primitive::kPush) return Execute(sim, action, goal, physical);
  const auto start = Clock::now();
  ActionOutcome out;
  if (!action.valid) {
    out.reason = "no action: " + action.reason;
    return out;
  }
  if (goal < 0 || goal >= sim.num_objects() || sim.parked(goal)) {
    out.reason = "the goal object is not in the bin";
    return out;
  }
  out.executed = true;
  // the wrench-space check: under the threshold the grasp does not hold and nothing moves
  if (RolloutQuality(action.quality, config.execution_samples, seed) < config.quality_threshold) {
    out.reason = config.execution_samples > 0
                     ? "the sampled grasp quality is under the rollout threshold"
                     : "grasp quality under the rollout threshold";
    out.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
  }
  // the straight approach of the tool must meet nothing but the goal
  if (const std::string why = ApproachCollision(sim, action, goal, config.approach); !why.empty()) {
    out.reason = "the approach collides: " + why;
    out.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
  }
  std::vector<char> in_play(static_cast<size_t>(sim.num_objects()));
  for (int k = 0; k < sim.num_objects(); ++k) in_play[static_cast<size_t>(k)] = !sim.parked(k);
  if (LiftOut(sim, goal, config, physical, out)) {
    // what rides out above the rim with it leaves with it, or stays to drop back
    std::vector<int> riders;
    for (int k = 0; k < sim.num_objects(); ++k) {
      if (k == goal || sim.parked(k) || sim.ObjectBox(k).min().z() < sim.bin().height) continue;
      riders.push_back(k);
    }
    if (config.riders_leave) {
      for (int k : riders) {
        in_play[static_cast<size_t>(k)] = 0;
        Remove(sim, k, Removal::kDragged, out);
      }
    }
    in_play[static_cast<size_t>(goal)] = 0;
    Remove(sim, goal, Removal::kGrasped, out);
    if (!config.riders_leave) out.steps += DropRiders(sim, riders, config);
    out.success = true;
  } else {
    out.reason = "not clear of the bin after the lift";
  }
  // the rest settles; whatever left the bin meanwhile fell out
  const auto settle_start = Clock::now();
  // the heap settles for as much longer as it was held
  out.settle_steps = sim.Settle(physical.settle_time + out.phases.held * sim.model()->opt.timestep,
                                physical.settle_linear, physical.settle_angular);
  out.phases.settle = out.settle_steps;
  out.phases.settle_ms = MsSince(settle_start);
  out.steps += out.settle_steps;
  for (int k = 0; k < sim.num_objects(); ++k) {
    if (in_play[static_cast<size_t>(k)] && !sim.InBin(k)) Remove(sim, k, Removal::kFell, out);
  }
  internal::CloseOutcome(sim, out);
  out.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace mechsearch
