#include "mechsearch/sim/executor.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "clear_of_heap.h"
#include "outcome_internal.h"
#include "suction_seal.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;
using internal::HeapBoxes;
using internal::LiftedBox;
using internal::MsSince;
using internal::Overlaps;
using internal::TouchesOnlyTheTool;

// a quaternion turning the tool's +z axis onto `axis`
Eigen::Quaterniond ToolUp(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized());
}

void SetMocap(mjData* d, int mocap, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  mju_copy3(d->mocap_pos + 3 * mocap, p.data());
  d->mocap_quat[4 * mocap] = q.w(), d->mocap_quat[4 * mocap + 1] = q.x();
  d->mocap_quat[4 * mocap + 2] = q.y(), d->mocap_quat[4 * mocap + 3] = q.z();
}

// true when any contact involves one of the given geoms
bool Touches(const mjData* d, std::initializer_list<int> geoms, int* other = nullptr) {
  for (int c = 0; c < d->ncon; ++c) {
    for (int g : geoms) {
      if (d->contact[c].geom1 == g || d->contact[c].geom2 == g) {
        if (other) *other = d->contact[c].geom1 == g ? d->contact[c].geom2 : d->contact[c].geom1;
        return true;
      }
    }
  }
  return false;
}

// a straight tool move with a minimum-jerk profile at average `speed` (no jumps in
// velocity for what the tool carries), one point per step
struct ToolPath {
  Eigen::Vector3d from, to;
  int steps = 1;
  ToolPath(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed, double dt)
      : from(a),
        to(b),
        steps(std::max(1, static_cast<int>(std::ceil((b - a).norm() / (speed * dt))))) {}
  // where the tool is after step s (0: the start)
  Eigen::Vector3d At(int s) const {
    const double tau = static_cast<double>(s) / steps;
    const double smooth = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    return from + (to - from) * smooth;
  }
};

// moves a mocap tool along `path` from step first + 1 on, calling `each` after every step;
// stops early when `each` returns false. Returns the steps simulated.
template <typename F>
int MoveTool(HeapSim& sim, int mocap, const ToolPath& path, const Eigen::Quaterniond& q, F&& each,
             int first = 0) {
  for (int s = first + 1; s <= path.steps; ++s) {
    SetMocap(sim.data(), mocap, path.At(s), q);
    sim.Step();
    if (!each()) return s - first;
  }
  return path.steps - first;
}

template <typename F>
int MoveTool(HeapSim& sim, int mocap, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
             const Eigen::Quaterniond& q, double speed, F&& each) {
  return MoveTool(sim, mocap, ToolPath(from, to, speed, sim.model()->opt.timestep), q,
                  std::forward<F>(each));
}

// the last step of `path` up to which the tool is in free space: its geoms, inflated by
// `margin`, touch nothing at every `margin` of travel up to there, so the tool touches
// nothing in between either (the heap as it is now). 0 when it is close at the start.
int FreeSteps(HeapSim& sim, int mocap, std::initializer_list<int> geoms, const ToolPath& path,
              const Eigen::Quaterniond& q, double margin) {
  mjModel* m = sim.world().model();
  mjData* d = sim.data();
  std::vector<mjtNum> old_margin;
  for (int g : geoms) old_margin.push_back(m->geom_margin[g]), m->geom_margin[g] = margin;
  // only the tool's pairs are collided: every other geom keeps its affinity but offers no
  // type, so the heap's own pairs are skipped
  const std::vector<int> old_contype(m->geom_contype, m->geom_contype + m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    if (std::find(geoms.begin(), geoms.end(), g) == geoms.end()) m->geom_contype[g] = 0;
  }
  int free = 0;
  for (int s = 0; s <= path.steps;) {
    // collisions of the tool at this point only (kinematics places it)
    SetMocap(d, mocap, path.At(s), q);
    mj_kinematics(m, d);
    mj_collision(m, d);
    if (Touches(d, geoms)) break;
    free = s;
    // the next check a margin further on (at least one step)
    int next = s + 1;
    while (next < path.steps && (path.At(next + 1) - path.At(s)).norm() <= margin) ++next;
    s = next;
  }
  size_t i = 0;
  for (int g : geoms) m->geom_margin[g] = old_margin[i++];
  std::copy(old_contype.begin(), old_contype.end(), m->geom_contype);
  SetMocap(d, mocap, path.At(free), q);
  return free;
}

// counts the steps of a lift along `path`, and holds the rest of the heap while the lifted
// object and the tool are clear of it: touching nothing but each other, their box apart by
// clear_gap from every other object's box grown by how far that object could move in the
// time left of the lift. The held heap is let go (for good) when the box comes that close.
class LiftAccounting {
 public:
  LiftAccounting(HeapSim& sim, int goal, std::vector<int> tool_geoms, const ToolPath& path,
                 double stop_z, const ExecutionConfig& cfg, PhaseSteps& phases)
      : sim_(sim),
        goal_(goal),
        tools_(std::move(tool_geoms)),
        path_(path),
        stop_z_(stop_z),
        cfg_(cfg),
        phases_(phases),
        start_(Clock::now()) {}
  // after each lift step
  void Stepped() {
    if (sim_.holding_heap()) {
      ++phases_.held;
      // the lifted object came near the held heap (it swung, dropped, slipped): the heap goes
      // on from where it was held, before anything can touch it
      if (Overlaps(LiftedBox(sim_, goal_, tools_), held_boxes_)) {
        phases_.held_ms += MsSince(start_);
        start_ = Clock::now();
        sim_.ReleaseHeld();
        released_ = true;
      }
      return;
    }
    ++phases_.lift;
    if (!cfg_.hold_clear_heap || released_) return;
    if (!TouchesOnlyTheTool(sim_, goal_, tools_)) return;
    std::vector<Eigen::AlignedBox3d> boxes = HeapBoxes(sim_, goal_, TimeLeft(), cfg_.clear_gap);
    if (Overlaps(LiftedBox(sim_, goal_, tools_), boxes)) return;
    phases_.lift_ms += MsSince(start_);
    start_ = Clock::now();
    held_boxes_ = std::move(boxes);
    sim_.HoldHeap(goal_);
  }
  // the time until the lift ends: the tool must rise as far as the object still has to
  // reach its stop height (the end of the path at most)
  double TimeLeft() const {
    const int now = phases_.lift + phases_.held;
    const double rise = stop_z_ - sim_.ObjectPosition(goal_).z();
    int s = now;
    while (s < path_.steps && path_.At(s).z() - path_.At(now).z() < rise) ++s;
    return (s - now) * sim_.model()->opt.timestep;
  }
  // the lift is over: the heap goes on from where it was held
  void Finish() {
    (sim_.holding_heap() ? phases_.held_ms : phases_.lift_ms) += MsSince(start_);
    if (sim_.holding_heap()) sim_.ReleaseHeld();
  }

 private:
  HeapSim& sim_;
  int goal_;
  std::vector<int> tools_;
  const ToolPath& path_;
  double stop_z_;  // the lift ends when the object's centre is this high
  const ExecutionConfig& cfg_;
  PhaseSteps& phases_;
  Clock::time_point start_;
  std::vector<Eigen::AlignedBox3d> held_boxes_;  // the held objects' grown boxes
  bool released_ = false;  // held once and let go: the lift goes on with the heap
};

// lists the objects that left the bin, takes them out of play, and settles the rest
void FinishAction(HeapSim& sim, int goal, bool goal_grasped, Primitive primitive,
                  const std::vector<char>& was_in_play, const ExecutionConfig& cfg,
                  ActionOutcome& out) {
  sim.ParkTools();
  // the heap settles for as much longer as it was held during the lift
  const auto start = Clock::now();
  const double held_s = out.phases.held * sim.model()->opt.timestep;
  out.settle_steps = sim.Settle(cfg.settle_time + held_s, cfg.settle_linear, cfg.settle_angular);
  out.phases.settle = out.settle_steps;
  out.phases.settle_ms = MsSince(start);
  out.steps += out.settle_steps;
  for (int k = 0; k < sim.num_objects(); ++k) {
    if (!was_in_play[static_cast<size_t>(k)] || sim.InBin(k)) continue;
    Removal kind = Removal::kFell;
    if (k == goal && goal_grasped) {
      kind = Removal::kGrasped;
    } else if (primitive == Primitive::kPush) {
      kind = Removal::kPushedOut;
    } else {
      kind = Removal::kDragged;
    }
    out.removed.push_back(k);
    out.removal_kind.push_back(kind);
    sim.Park(k);
  }
}

bool BodyIsGoal(const HeapSim& sim, int geom, int goal) {
  return geom >= 0 && sim.ObjectOfBody(sim.model()->geom_bodyid[geom]) == goal;
}

// the seal test at `tip` along `dir`: rays from the cup's centre and lip ring must all meet
// the goal object within the tolerance of a plane (the simulated surface, not the depth
// image). `centre`: the centre ray's distance; `reason` says why not when it fails.
bool TestSeal(const HeapSim& sim, const Eigen::Vector3d& tip, const Eigen::Vector3d& dir, int goal,
              const ExecutionConfig& cfg, double& centre, std::string& reason) {
  const mjModel* m = sim.model();
  const mjData* d = sim.data();
  const ToolIndex& t = sim.tools();
  // every geom but the cup's own body's; an object's visual and hull geoms share its body
  const int cup_body = m->geom_bodyid[t.cup_geom];
  const Eigen::Vector3d u = dir.unitOrthogonal(), v = dir.cross(u);
  const double radius = sim.scene().spec.tools.cup_radius;
  auto ray = [&](const Eigen::Vector3d& origin, int* geom) {
    Eigen::Vector3d o = origin - 0.005 * dir;
    return mj_ray(m, d, o.data(), dir.data(), nullptr, 1, cup_body, geom, nullptr);
  };
  int centre_geom = -1;
  centre = ray(tip, &centre_geom);
  if (centre < 0 || centre > 0.025 || !BodyIsGoal(sim, centre_geom, goal)) {
    reason = "suction: no seal (the cup did not reach the object)";
    return false;
  }
  for (int i = 0; i < 8; ++i) {
    const double phi = 2.0 * M_PI * i / 8;
    int geom = -1;
    const double dist = ray(tip + radius * (std::cos(phi) * u + std::sin(phi) * v), &geom);
    if (dist < 0 || !BodyIsGoal(sim, geom, goal)) {
      reason = "suction: no seal (the cup's lip leaves the object)";
      return false;
    }
    if (std::abs(dist - centre) > cfg.seal_tolerance) {
      reason = "suction: no seal (the surface under the cup is not flat)";
      return false;
    }
  }
  return true;
}

// suction: approach along the planned direction, test the seal on the simulated surface,
// then lift with a force-limited attachment
bool ExecuteSuction(HeapSim& sim, const Action& a, int goal, const ExecutionConfig& cfg,
                    ActionOutcome& out) {
  const ToolIndex& t = sim.tools();
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  const Eigen::Vector3d dir = a.direction.normalized();
  const Eigen::Quaterniond q = ToolUp(-dir);
  const Eigen::Vector3d start = a.position - cfg.approach_distance * dir;
  SetMocap(d, t.cup_mocap, start, q);
  mj_forward(m, d);
  if (Touches(d, {t.cup_geom, t.cup_geom + 1})) {
    out.reason = "suction: start pose in collision";
    return false;
  }
  out.executed = true;
  // approach until the cup touches something, simulated from where it comes near anything
  const auto approach_start = Clock::now();
  const ToolPath approach(start, a.position + 0.01 * dir, cfg.approach_speed, m->opt.timestep);
  const int skipped =
      cfg.skip_free_approach
          ? FreeSteps(sim, t.cup_mocap, {t.cup_geom, t.cup_geom + 1}, approach, q, cfg.free_margin)
          : 0;
  Eigen::Vector3d tip = approach.At(skipped);
  out.phases.skipped = skipped;
  out.phases.approach = MoveTool(
      sim, t.cup_mocap, approach, q,
      [&] {
        tip = Eigen::Map<const Eigen::Vector3d>(d->mocap_pos + 3 * t.cup_mocap);
        return !Touches(d, {t.cup_geom});
      },
      skipped);
  out.steps += out.phases.approach;
  out.phases.approach_ms = MsSince(approach_start);
  // seal: rays from the cup's lip ring along the approach must all meet the goal object
  // within the tolerance of a plane (the simulated surface, not the depth image)
  double centre = 0;
  if (!TestSeal(sim, tip, dir, goal, cfg, centre, out.reason)) return false;
  // the seal holds: the cup holds the object at the seal point while it lifts, within the
  // cup's limits (compliant bellows, or the former rigid weld)
  const Eigen::Vector3d seal_point = tip - 0.005 * dir + centre * dir;
  internal::SuctionSeal seal(sim, goal, seal_point, cfg);
  const double top = sim.bin().height + cfg.lift_clearance + 0.15;
  const double out_of_bin = sim.bin().height + cfg.lift_clearance;
  const Eigen::Vector3d lift_to(tip.x(), tip.y(), std::max(top, tip.z() + 0.05));
  const ToolPath lift_path(tip, lift_to, cfg.speed, m->opt.timestep);
  LiftAccounting lift(sim, goal, {t.cup_geom, t.cup_geom + 1}, lift_path, out_of_bin, cfg,
                      out.phases);
  out.steps += MoveTool(sim, t.cup_mocap, lift_path, q, [&] {
    lift.Stepped();
    if (!seal.Update()) return false;  // dropped: nothing more to lift
    // out of the bin with the clearance: the grasp has succeeded, stop lifting
    return sim.ObjectPosition(goal).z() < out_of_bin;
  });
  lift.Finish();
  const bool sealed = seal.sealed();
  out.seal = seal.load();
  seal.Release();
  const bool lifted = sealed && sim.ObjectPosition(goal).z() > sim.bin().height + 0.02;
  if (!sealed)
    out.reason = std::string("suction: the seal broke during the lift (") +
                 SealLimitName(out.seal.limit) + ")";
  else if (!lifted)
    out.reason = "suction: the object did not come up";
  out.success = lifted;
  return lifted;
}

// parallel jaw: top-down approach with open fingers, squeeze, lift
bool ExecuteJaw(HeapSim& sim, const Action& a, int goal, const ExecutionConfig& cfg,
                ActionOutcome& out) {
  const ToolIndex& t = sim.tools();
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  const double yaw = std::atan2(a.direction.y(), a.direction.x());
  const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d start = a.position + Eigen::Vector3d(0, 0, cfg.approach_distance);
  sim.PlaceGripper(start, q);
  mj_forward(m, d);
  if (Touches(d, {t.palm_geom, t.finger_geom[0], t.finger_geom[1]})) {
    out.reason = "jaw: start pose in collision";
    return false;
  }
  out.executed = true;
  for (int s = 0; s < 2; ++s) d->ctrl[t.finger_actuator[s]] = 5.0;
  const auto approach_start = Clock::now();
  out.phases.approach =
      MoveTool(sim, t.palm_mocap, start, a.position, q, cfg.approach_speed, [] { return true; });
  out.steps += out.phases.approach;
  out.phases.approach_ms = MsSince(approach_start);
  // a finger that landed on something stops the palm short of the grasp height
  const int palm_body = m->geom_bodyid[t.palm_geom];
  const double short_by = d->xpos[3 * palm_body + 2] - a.position.z();
  // squeeze
  for (int s = 0; s < 2; ++s) d->ctrl[t.finger_actuator[s]] = -cfg.grip_force;
  const auto grip_start = Clock::now();
  const int close_steps = static_cast<int>(std::ceil(cfg.close_time / m->opt.timestep));
  for (int i = 0; i < close_steps; ++i) sim.Step();
  out.steps += close_steps;
  out.phases.grip = close_steps;
  out.phases.grip_ms = MsSince(grip_start);
  // which fingers hold the goal once closed
  int holding = 0;
  for (int s = 0; s < 2; ++s) {
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int other = con.geom1 == t.finger_geom[s]   ? con.geom2
                        : con.geom2 == t.finger_geom[s] ? con.geom1
                                                        : -1;
      if (BodyIsGoal(sim, other, goal)) {
        ++holding;
        break;
      }
    }
  }
  const Eigen::Vector3d top(a.position.x(), a.position.y(),
                            sim.bin().height + cfg.lift_clearance + 0.12);
  // lift until the object is out of the bin with the clearance, or the palm is at the top
  const ToolPath lift_path(a.position, top, cfg.speed, m->opt.timestep);
  LiftAccounting lift(sim, goal, {t.palm_geom, t.finger_geom[0], t.finger_geom[1]}, lift_path,
                      sim.bin().height + cfg.lift_clearance, cfg, out.phases);
  out.steps += MoveTool(sim, t.palm_mocap, lift_path, q, [&] {
    lift.Stepped();
    return sim.ObjectPosition(goal).z() < sim.bin().height + cfg.lift_clearance;
  });
  lift.Finish();
  const Eigen::Vector3d p = sim.ObjectPosition(goal);
  const bool lifted =
      p.z() > sim.bin().height + 0.02 && (p.head<2>() - top.head<2>()).norm() < 0.12;
  // why it failed, from what the physics did
  if (!lifted) {
    if (short_by > 0.005)
      out.reason = "jaw: a finger landed on something on the way down";
    else if (holding == 0)
      out.reason = "jaw: the jaws closed on nothing";
    else if (holding == 1)
      out.reason = "jaw: only one finger reached the object";
    else
      out.reason = "jaw: the object slipped out during the lift";
  }
  out.success = lifted;
  return lifted;
}

// push: the closed gripper starts at p (collision-free) and moves to p', then withdraws
bool ExecutePush(HeapSim& sim, const Action& a, const ExecutionConfig& cfg, ActionOutcome& out) {
  const ToolIndex& t = sim.tools();
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  const Eigen::Vector3d dir = (a.end - a.position).normalized();
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Eigen::Vector3d::UnitZ()));
  SetMocap(d, t.pusher_mocap, a.position, q);
  mj_forward(m, d);
  if (Touches(d, {t.pusher_geom})) {
    out.reason = "push: start pose in collision";
    return false;
  }
  out.executed = true;
  auto phase_start = Clock::now();
  out.phases.approach =
      MoveTool(sim, t.pusher_mocap, a.position, a.end, q, cfg.push_speed, [] { return true; });
  out.phases.approach_ms = MsSince(phase_start);
  phase_start = Clock::now();
  const Eigen::Vector3d up = a.end + Eigen::Vector3d(0, 0, 0.15);
  out.phases.lift =
      MoveTool(sim, t.pusher_mocap, a.end, up, q, cfg.approach_speed, [] { return true; });
  out.phases.lift_ms = MsSince(phase_start);
  out.steps += out.phases.approach + out.phases.lift;
  return true;
}

}  // namespace

PoseError ExecutionPoseError(const ExecutionConfig& config, Primitive primitive) {
  switch (primitive) {
    case Primitive::kSuction:
      return config.suction_pose_error;
    case Primitive::kParallelJaw:
      return config.jaw_pose_error;
    case Primitive::kPush:
      break;
  }
  return {};
}

ActionOutcome Execute(HeapSim& sim, const Action& action, int goal, const ExecutionConfig& config) {
  const auto start = Clock::now();
  ActionOutcome out;
  if (!action.valid) {
    out.reason = "no action: " + action.reason;
    return out;
  }
  if (!sim.tools().present()) {
    out.reason = "the scene has no tools";
    return out;
  }
  if (goal < 0 || goal >= sim.num_objects() || sim.parked(goal)) {
    out.reason = "the goal object is not in the bin";
    return out;
  }
  std::vector<char> in_play(static_cast<size_t>(sim.num_objects()));
  for (int k = 0; k < sim.num_objects(); ++k) in_play[static_cast<size_t>(k)] = !sim.parked(k);
  bool grasped = false;
  // objects at rest sleep while the tool works and the heap settles
  const long asleep_before = sim.asleep_object_steps();
  if (config.sleep_at_rest)
    sim.set_sleeping({true, config.sleep_linear, config.sleep_angular, config.sleep_steps, goal});
  switch (action.primitive) {
    case Primitive::kSuction:
      grasped = ExecuteSuction(sim, action, goal, config, out);
      break;
    case Primitive::kParallelJaw:
      grasped = ExecuteJaw(sim, action, goal, config, out);
      break;
    case Primitive::kPush:
      ExecutePush(sim, action, config, out);
      break;
  }
  if (grasped) {
    // what rides on the lifted object above the rim leaves with it
    for (int k = 0; k < sim.num_objects(); ++k) {
      if (k == goal || sim.parked(k) || sim.ObjectPosition(k).z() < sim.bin().height) continue;
      out.removed.push_back(k);
      out.removal_kind.push_back(Removal::kDragged);
      in_play[static_cast<size_t>(k)] = 0;
      sim.Park(k);
    }
    out.removed.push_back(goal);
    out.removal_kind.push_back(Removal::kGrasped);
    in_play[static_cast<size_t>(goal)] = 0;
    sim.Park(goal);
  }
  if (out.executed)
    FinishAction(sim, goal, grasped, action.primitive, in_play, config, out);
  else
    sim.ParkTools();
  sim.set_sleeping({});
  out.phases.asleep = sim.asleep_object_steps() - asleep_before;
  internal::CloseOutcome(sim, out);
  out.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace mechsearch
