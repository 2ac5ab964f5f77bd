#include "suction_seal.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace mechsearch::internal {
namespace {

Eigen::Quaterniond BodyQuat(const mjData* d, int body) {
  const mjtNum* q = d->xquat + 4 * body;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector3d BodyPos(const mjData* d, int body) {
  return Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body);
}

// the object's angular velocity in world axes (a free joint's is in the body's own)
Eigen::Vector3d AngularVelocity(const mjModel* m, const mjData* d, int body) {
  const int dof = m->body_dofadr[body];
  return BodyQuat(d, body) * Eigen::Vector3d(d->qvel[dof + 3], d->qvel[dof + 4], d->qvel[dof + 5]);
}

}  // namespace

SuctionSeal::SuctionSeal(HeapSim& sim, int goal, const Eigen::Vector3d& seal_point,
                         const ExecutionConfig& config)
    : sim_(sim), cfg_(config), goal_(goal), body_(sim.ObjectBody(goal)) {
  mjModel* m = sim.world().model();
  mjData* d = sim.data();
  cup_body_ = m->geom_bodyid[sim.tools().cup_geom];
  radius_ = sim.scene().spec.tools.cup_radius;
  vacuum_ = SuctionVacuumForce(config, radius_);
  bending_limit_ = SuctionBendingLimit(config, radius_);
  stiffness_ = bending_limit_ / config.bellows_tilt;
  damping_ = config.bellows_damping;
  // the spring is explicit and one step behind (it reads the orientation the step started
  // from): it stays stable while the damping on the object (its free joint's, 0.002 by
  // default, and the bellows') exceeds stiffness x dt (9.5e-4 at the defaults). For a light
  // object it is also softened, to at most a quarter of I / dt^2, I estimated as its least
  // principal moment plus m r^2 about the seal point (an overestimate for the axis through
  // the centre of mass); a softened spring breaks the seal past a larger tilt
  const double dt = m->opt.timestep;
  const Eigen::Vector3d com = Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * body_);
  const mjtNum* principal = m->body_inertia + 3 * body_;
  const double least = std::min({principal[0], principal[1], principal[2]});
  const double inertia = least + m->body_mass[body_] * (com - seal_point).squaredNorm();
  stiffness_ = std::min(stiffness_, 0.25 * inertia / (dt * dt));
  damping_ = std::min(damping_, 0.5 * inertia / dt);
  // the delayed spring's stability bound: the damping on the object, its free joint's and
  // the bellows', at least stiffness x dt (at the defaults 0.0025 against 9.5e-4, so this
  // floor acts only on a configuration with little or no object damping)
  const double joint_damping = m->dof_damping[m->body_dofadr[body_] + 3];
  damping_ = std::max(damping_, stiffness_ * dt - joint_damping);
  start_height_ = d->xpos[3 * cup_body_ + 2];
  overload_steps_ =
      std::max(1, static_cast<int>(std::lround(config.seal_overload_time / m->opt.timestep)));
  spring_torque_.setZero();
  // the seal point in the object's frame, and the object's orientation in the cup's
  const Eigen::Quaterniond q_cup = BodyQuat(d, cup_body_), q_obj = BodyQuat(d, body_);
  const Eigen::Vector3d p_cup = BodyPos(d, cup_body_), p_obj = BodyPos(d, body_);
  anchor_ = q_obj.inverse() * (seal_point - p_obj);
  rel_q_ = q_cup.inverse() * q_obj;
  const Eigen::Vector3d in_cup = q_cup.inverse() * (seal_point - p_cup);
  // compliant: the point constraint at the seal; rigid: the weld of the relative pose
  const std::string name = (config.compliant_seal ? "seal_" : "suction_") + std::to_string(goal);
  equality_ = mj_name2id(m, mjOBJ_EQUALITY, name.c_str());
  if (equality_ < 0) throw std::runtime_error("suction: the scene has no seal constraint " + name);
  mjtNum* e = m->eq_data + mjNEQDATA * equality_;
  if (config.compliant_seal) {
    e[0] = in_cup.x(), e[1] = in_cup.y(), e[2] = in_cup.z();
    e[3] = anchor_.x(), e[4] = anchor_.y(), e[5] = anchor_.z();
  } else {
    e[0] = anchor_.x(), e[1] = anchor_.y(), e[2] = anchor_.z();
    e[3] = in_cup.x(), e[4] = in_cup.y(), e[5] = in_cup.z();
    e[6] = rel_q_.w(), e[7] = rel_q_.x(), e[8] = rel_q_.y(), e[9] = rel_q_.z();
    e[10] = 1.0;
  }
  sim.world().data()->eq_active[equality_] = 1;
  // while sealed, the object is held by the seal, not pushed by the cup's own shape
  const int cup = sim.tools().cup_geom;
  cup_contype_ = m->geom_contype[cup], cup_conaffinity_ = m->geom_conaffinity[cup];
  m->geom_contype[cup] = 0;
  m->geom_conaffinity[cup] = 0;
}

SuctionSeal::~SuctionSeal() { Release(); }

void SuctionSeal::Release() {
  if (released_) return;
  released_ = true;
  mjModel* m = sim_.world().model();
  sim_.world().data()->eq_active[equality_] = 0;
  const int cup = sim_.tools().cup_geom;
  m->geom_contype[cup] = cup_contype_;
  m->geom_conaffinity[cup] = cup_conaffinity_;
  mju_zero(sim_.data()->xfrc_applied + 6 * body_, 6);
}

SealLoad SuctionSeal::Measure() const {
  const mjModel* m = sim_.model();
  const mjData* d = sim_.data();
  SealLoad l;
  l.measured = true;
  // the constraint's translational rows: the force on the cup's side (the object feels -f)
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  int row = 0;
  for (int i = 0; i < d->nefc && row < 3; ++i) {
    if (d->efc_type[i] != mjCNSTR_EQUALITY || d->efc_id[i] != equality_) continue;
    f[row++] = d->efc_force[i];
  }
  const Eigen::Vector3d on_object = -f;
  const Eigen::Quaterniond q_cup = BodyQuat(d, cup_body_), q_obj = BodyQuat(d, body_);
  const Eigen::Vector3d axis = q_cup * Eigen::Vector3d::UnitZ();  // away from the surface
  const Eigen::Vector3d seal = BodyPos(d, body_) + q_obj * anchor_;
  const Eigen::Vector3d com = Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * body_);
  l.pull = on_object.dot(axis);
  l.shear = (on_object - l.pull * axis).norm();
  Eigen::Vector3d torque;
  if (cfg_.compliant_seal) {
    torque = spring_torque_;
  } else {
    // the weld's rule: the moment the pull makes about the centre of mass (Dex-Net 3.0's
    // gravity wrench)
    torque = (com - seal).cross(f);
  }
  l.torsion = std::abs(torque.dot(axis));
  l.bending = (torque - torque.dot(axis) * axis).norm();
  l.lever = (com - seal).cross(axis).norm();
  const Eigen::AngleAxisd turned(q_obj * (q_cup * rel_q_).inverse());
  l.tilt = turned.angle();  // in [0, pi], twist included
  l.weight = m->body_subtreemass[body_] * std::abs(m->opt.gravity[2]);
  l.lift_height = d->xpos[3 * cup_body_ + 2] - start_height_;
  // the limits' use: Dex-Net 3.0's ring contact under the measured load (rigid: its former
  // two limits, the vacuum force and force x radius)
  const double normal = std::max(0.0, vacuum_ - l.pull);
  struct Use {
    SealLimit limit;
    double u;
  };
  std::vector<Use> uses;
  if (cfg_.compliant_seal) {
    uses = {{SealLimit::kVacuum, l.pull / vacuum_},
            {SealLimit::kShear, l.shear / std::max(1e-9, cfg_.seal_friction * normal)},
            {SealLimit::kBending, l.bending / bending_limit_}};
  } else {
    uses = {{SealLimit::kVacuum, f.norm() / vacuum_},
            {SealLimit::kBending, torque.norm() / (vacuum_ * radius_)}};
  }
  // the vacuum first: past it the lip has no normal force left to hold by friction
  const Use& top = uses[0].u >= 1.0
                       ? uses[0]
                       : *std::max_element(uses.begin(), uses.end(),
                                           [](const Use& a, const Use& b) { return a.u < b.u; });
  l.binding = top.limit;
  l.utilisation = top.u;
  return l;
}

// the neighbours in contact with the object now, into a load being recorded (only then:
// the limits do not read them)
void SuctionSeal::AddNeighbours(SealLoad& l) const {
  const mjModel* m = sim_.model();
  const mjData* d = sim_.data();
  std::vector<int> seen;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int b1 = sim_.ObjectOfBody(m->geom_bodyid[con.geom1]);
    const int b2 = sim_.ObjectOfBody(m->geom_bodyid[con.geom2]);
    if ((b1 != goal_ && b2 != goal_) || b1 < 0 || b2 < 0 || b1 == b2) continue;
    const int other = b1 == goal_ ? b2 : b1;
    if (std::find(seen.begin(), seen.end(), other) == seen.end()) seen.push_back(other);
    mjtNum wrench[6];
    mj_contactForce(m, d, c, wrench);
    l.neighbour_force += std::abs(wrench[0]);
    l.penetration = std::max(l.penetration, -con.dist);
  }
  l.neighbours = static_cast<int>(seen.size());
}

bool SuctionSeal::Update() {
  if (!sealed_) return false;
  mjData* d = sim_.data();
  const mjModel* m = sim_.model();
  const SealLoad now = Measure();
  // the bellows' spring and damper for the next step: it turns the object back toward its
  // orientation at sealing
  if (cfg_.compliant_seal) {
    const Eigen::Quaterniond q_cup = BodyQuat(d, cup_body_), q_obj = BodyQuat(d, body_);
    const Eigen::AngleAxisd turned(q_obj * (q_cup * rel_q_).inverse());
    spring_torque_ =
        -stiffness_ * turned.angle() * turned.axis() - damping_ * AngularVelocity(m, d, body_);
    // about the cup's axis the seal does not break: the twist torque saturates at Dex-Net
    // 3.0's torsion limit r mu f_N / sqrt(3), with f_N the vacuum less the pull (a capped
    // spring: the reference does not move, so the object turns back once the load goes)
    const Eigen::Vector3d axis = q_cup * Eigen::Vector3d::UnitZ();
    const double twist = spring_torque_.dot(axis);
    const double cap =
        radius_ * cfg_.seal_friction * std::max(0.0, vacuum_ - now.pull) / std::sqrt(3.0);
    spring_torque_ += (std::clamp(twist, -cap, cap) - twist) * axis;
    Eigen::Map<Eigen::Vector3d>(d->xfrc_applied + 6 * body_ + 3) = spring_torque_;
  }
  // a seal fails when overloaded for a sustained time, not on a one-step solver transient
  over_steps_ = now.utilisation > 1.0 ? over_steps_ + 1 : 0;
  if (!load_.measured || now.utilisation > load_.utilisation) {
    load_ = now;
    AddNeighbours(load_);
  }
  if (over_steps_ >= overload_steps_) {
    load_ = now;
    AddNeighbours(load_);
    load_.limit = now.binding;
    sealed_ = false;
    Release();
    return false;
  }
  return true;
}

}  // namespace mechsearch::internal

namespace mechsearch {

double SuctionVacuumForce(const ExecutionConfig& c, double radius) {
  return c.suction_force > 0 ? c.suction_force
                             : c.vacuum_pressure * std::numbers::pi * radius * radius;
}

double SuctionBendingLimit(const ExecutionConfig& c, double radius) {
  return std::numbers::pi * radius * c.seal_kappa / std::sqrt(2.0);
}

}  // namespace mechsearch
