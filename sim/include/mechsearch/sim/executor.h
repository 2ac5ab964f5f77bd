// Executes planned actions physically in MuJoCo: whether a grasp worked is decided by the
// simulation (contacts, friction, a force-limited suction seal), never by the planner.
#pragma once

#include "mechsearch/base/json_fields.h"
#include "mechsearch/sim/action.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {

struct ExecutionConfig {
  double speed = 0.3;               // lift speed, m/s (average of a minimum-jerk move)
  double approach_speed = 0.5;      // approach (and withdrawal) speed, m/s
  double approach_distance = 0.12;  // start this far back along the approach, m
  double lift_clearance = 0.08;     // lift until the object's centre is this far above the rim, m
  double suction_force = 12.0;      // maximum vacuum force of the cup, N
  double seal_tolerance = 0.003;    // ring points must lie this close to the centre's plane, m
  double seal_break = 0.008;        // the seal breaks when the contact point drifts this far, m
  double grip_force = 25.0;         // squeezing force per finger, N
  double close_time = 0.3;          // s to close the jaws
  double push_speed = 0.15;         // m/s
  double settle_time = 1.0;         // s at most for the heap to settle afterwards
  double settle_linear = 0.01;      // m/s: at rest enough to look again (2x the heap's final test)
  double settle_angular = 0.2;      // rad/s
  // speed-ups that leave what the physics decides alone (docs/throughput.md)
  // suction: the approach is simulated only from where the cup (and its shaft), inflated by
  // free_margin, first touches something; the free stretch before it is skipped
  bool skip_free_approach = true;
  double free_margin = 0.005;  // m
  // grasps: once the lifted object and the tool touch nothing but each other and the object's
  // lowest point is clear_gap above every other object, the rest of the heap is held (and
  // its contacts are off) for the rest of the lift, and settles afterwards for as much
  // longer as it was held
  bool hold_clear_heap = true;
  double clear_gap = 0.005;  // m
  // objects at rest sleep during the action and its settling (HeapSim's SleepConfig): held,
  // their contacts with the bin and with each other skipped, woken by a touch from a tool
  // or from a moving object. Off: measured 5% faster per suction, slower jaws, and pushes
  // separated their object less often (docs/throughput.md)
  bool sleep_at_rest = false;
  double sleep_linear = 0.005;  // m/s
  double sleep_angular = 0.1;   // rad/s
  int sleep_steps = 10;         // steps in a row at rest
};
MECHSEARCH_DECLARE_JSON(ExecutionConfig);

// runs `action` on object `goal` of the heap, then lets the heap settle. Objects that
// left the bin are taken out of play and listed in the outcome. Deterministic: the same
// state and action give the same outcome.
ActionOutcome Execute(HeapSim& sim, const Action& action, int goal,
                      const ExecutionConfig& config = {});

}  // namespace mechsearch
