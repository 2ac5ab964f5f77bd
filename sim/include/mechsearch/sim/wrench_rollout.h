// Grasps executed as the seed's simulator executed them (../shared/seed-rollouts.md, after
// Mahler & Goldberg, CoRL 2017): no gripper is simulated. A grasp whose robust quality (on
// the object alone, from the planner) is under the rollout threshold fails and nothing
// moves; neither when the tool's straight approach meets anything but the goal
// (approach_check.h); otherwise a constant upward force at the object's centre of mass lifts it
// until it is clear of the bin, and the heap settles. Whatever rides out above the rim with it is
// recorded as dragged (a dragged target fails its trial, as in the seed). Pushes are
// executed physically, as in the physical mode.
#pragma once

#include "mechsearch/sim/action.h"
#include "mechsearch/sim/approach_check.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {

// how the lifted object is carried out
enum class LiftModel {
  // the centre of mass driven straight up at lift_acceleration, the object's turning held:
  // the seed's "a constant upward force ... until it leaves the bin", whatever lies on it
  // (what rests on it is carried or slides off)
  kMotion,
  // exactly m (g + a) upward at the centre of mass: a load heavier than about m a / g, or a
  // wedged object, keeps it in the bin (543 of 958 grasps on 60 trials, docs/study/README.md)
  kForce,
};

// Sources: the seed (section VI-A: the object "can be lifted" by a wrench-space check, then
// is carried "until it leaves the bin"), the same lab's public 2019 environment
// configurations (threshold 0.25-0.5, an upward acceleration of 5 m/s^2, settling to
// |v| < 0.005 m/s). Two are choices, named and measured in docs/study/README.md: the
// threshold is the seed's own t_thresh, 0.15, and the lift is kMotion. The seed reports no
// trial at its step limit; at 0.25, or with kForce, a refused grasp (nothing moved) is
// planned again unchanged by the full-state planner until the 2N limit.
struct WrenchRolloutConfig {
  double quality_threshold = 0.15;  // robust quality a grasp needs to hold
  // 0: the planner's robust quality is compared with the threshold, so a grasp holds or
  // fails every time; k > 0: it is estimated again at each execution from k fresh
  // perturbation samples, each holding with the planner's robust quality (Dex-Net's robust
  // metric is a mean over such samples), so a retried grasp can hold where it failed
  int execution_samples = 0;
  LiftModel lift = LiftModel::kMotion;
  double lift_acceleration = 5.0;  // m/s^2 upward (kForce: above gravity, the force m (g + a))
  double lift_clearance =
      0.08;                    // lift until the object's lowest point is this far above the rim, m
  double max_lift_time = 1.0;  // s; an object still in the bin then has not been lifted out
  // kMotion: once the lifted object touches nothing and its box is apart (by the execution's
  // clear_gap) from every other object's box grown by how far that object could move before
  // the lift ends, the rest of the lift is taken in closed form: the object leaves, and the
  // heap, held meanwhile, settles for as much longer (docs/throughput.md)
  bool finish_clear_lift = true;
  // true: what rides out above the rim with the lifted object leaves with it, recorded as
  // dragged (the seed: a dragged target fails the trial). false: the lifted object alone
  // leaves; its riders are let go at rest where they are, fall back below the rim (for at
  // most max_lift_time) and settle with the heap (no source has it: a bound on the actions
  // riders save, issue 38)
  bool riders_leave = true;
  ApproachCheckConfig approach;  // the straight approach that must not collide
};

// the robust quality one execution sees: `quality` itself when samples is 0, else the
// fraction of `samples` draws from `seed` that hold, each with probability `quality`
double RolloutQuality(double quality, int samples, uint64_t seed);

// executes `action` on object `goal` as above (pushes through Execute with `physical`), then
// lets the heap settle with physical's settle parameters. A pure function of its inputs:
// `seed` draws the execution's samples (unused when execution_samples is 0).
ActionOutcome ExecuteWrenchRollout(HeapSim& sim, const Action& action, int goal,
                                   const WrenchRolloutConfig& config = {},
                                   const ExecutionConfig& physical = {}, uint64_t seed = 0);

}  // namespace mechsearch
