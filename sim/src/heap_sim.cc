#include "mechsearch/sim/heap_sim.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mechsearch {
namespace {

Eigen::Vector3d ObjectParkingSpot(int k) { return {20.0 + 2.0 * k, 20.0, 1.0}; }

// the contact type of a sleeping object's hulls, taken only by awake objects and the tools
constexpr int kSleepingBit = 2;

int Id(const mjModel* m, mjtObj type, const char* name) {
  int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("model has no ") + name);
  return id;
}

}  // namespace

HeapSim::HeapSim(HeapScene&& scene) : scene_(std::move(scene)), world_(std::move(*scene_.world)) {
  scene_.world.reset();
  const mjModel* m = world_.model();
  const int n = static_cast<int>(scene_.heap.objects.size());
  parked_.assign(static_cast<size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    object_body_.push_back(Id(m, mjOBJ_BODY, ObjectBodyName(k).c_str()));
    object_qpos_.push_back(ObjectQposAddress(m, k));
    object_dof_.push_back(ObjectDofAddress(m, k));
    park_rotation_.push_back(scene_.heap.objects[static_cast<size_t>(k)].orientation);
  }
  // tool indices, when the scene has tools
  if (mj_name2id(m, mjOBJ_BODY, kCupBody) >= 0) {
    tools_.cup_mocap = m->body_mocapid[Id(m, mjOBJ_BODY, kCupBody)];
    tools_.palm_mocap = m->body_mocapid[Id(m, mjOBJ_BODY, kPalmTargetBody)];
    const int palm_joint = Id(m, mjOBJ_JOINT, "tool_palm_joint");
    tools_.palm_qpos = m->jnt_qposadr[palm_joint];
    tools_.palm_dof = m->jnt_dofadr[palm_joint];
    tools_.pusher_mocap = m->body_mocapid[Id(m, mjOBJ_BODY, kPusherBody)];
    tools_.cup_geom = Id(m, mjOBJ_GEOM, "cup");
    tools_.pusher_geom = Id(m, mjOBJ_GEOM, "pusher");
    tools_.palm_geom = Id(m, mjOBJ_GEOM, "palm");
    for (int s = 0; s < 2; ++s) {
      const int j = Id(m, mjOBJ_JOINT, kFingerJoints[s]);
      tools_.finger_qpos[s] = m->jnt_qposadr[j];
      tools_.finger_dof[s] = m->jnt_dofadr[j];
      tools_.finger_actuator[s] = Id(m, mjOBJ_ACTUATOR, kFingerActuators[s]);
      tools_.finger_geom[s] =
          Id(m, mjOBJ_GEOM, (std::string("finger_") + std::to_string(s)).c_str());
    }
  }
  body_object_.assign(static_cast<size_t>(m->nbody), -1);
  for (int k = 0; k < n; ++k) body_object_[static_cast<size_t>(object_body_[k])] = k;
  // the sleeping bit: the objects' hulls and the tools also take contacts from a geom of
  // that type (a sleeping object's); the bin does not. No pair collides differently for it.
  mjModel* mm = world_.model();
  tool_body_.assign(static_cast<size_t>(m->nbody), 0);
  if (tools_.present()) {
    for (int g : {tools_.cup_geom, tools_.cup_geom + 1, tools_.palm_geom, tools_.finger_geom[0],
                  tools_.finger_geom[1], tools_.pusher_geom}) {
      tool_body_[static_cast<size_t>(m->geom_bodyid[g])] = 1;
      if (mm->geom_conaffinity[g] != 0) mm->geom_conaffinity[g] |= kSleepingBit;
    }
  }
  for (int g = 0; g < mm->ngeom; ++g) {
    if (body_object_[static_cast<size_t>(mm->geom_bodyid[g])] >= 0 &&
        mm->geom_group[g] == kHullGeomGroup && mm->geom_conaffinity[g] != 0)
      mm->geom_conaffinity[g] |= kSleepingBit;
  }
  awake_contype_.assign(mm->geom_contype, mm->geom_contype + mm->ngeom);
  awake_conaffinity_.assign(mm->geom_conaffinity, mm->geom_conaffinity + mm->ngeom);
  for (int k = 0; k < n; ++k) {
    if (!scene_.heap.objects[static_cast<size_t>(k)].in_bin) Park(k);
  }
  ParkTools();
  mj_forward(m, world_.data());
}

bool HeapSim::Moves(int body) const {
  const int k = ObjectOfBody(body);
  if (k < 0) return tool_body_[static_cast<size_t>(body)] != 0;  // the bin is static
  if (asleep(k) || parked(k)) return false;
  const mjtNum* v = world_.data()->qvel + object_dof_[static_cast<size_t>(k)];
  return mju_norm3(v) > 2 * sleep_.linear || mju_norm3(v + 3) > 2 * sleep_.angular;
}

void HeapSim::Sleep(int k) {
  mjModel* m = world_.model();
  mjData* d = world_.data();
  const int body = object_body_[static_cast<size_t>(k)];
  for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g) {
    if (m->geom_group[g] != kHullGeomGroup) continue;
    m->geom_contype[g] = kSleepingBit;
    m->geom_conaffinity[g] = 0;
  }
  const mjtNum* q = d->qpos + object_qpos_[static_cast<size_t>(k)];
  sleep_pose_[static_cast<size_t>(k)].assign(q, q + 7);
  mju_zero(d->qvel + object_dof_[static_cast<size_t>(k)], 6);
  asleep_[static_cast<size_t>(k)] = 1;
}

void HeapSim::Wake(int k) {
  mjModel* m = world_.model();
  const int body = object_body_[static_cast<size_t>(k)];
  for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g) {
    if (m->geom_group[g] != kHullGeomGroup) continue;
    m->geom_contype[g] = awake_contype_[static_cast<size_t>(g)];
    m->geom_conaffinity[g] = awake_conaffinity_[static_cast<size_t>(g)];
  }
  asleep_[static_cast<size_t>(k)] = 0;
  rest_steps_[static_cast<size_t>(k)] = 0;
}

void HeapSim::set_sleeping(const SleepConfig& config) {
  if (!asleep_.empty()) {
    for (int k = 0; k < num_objects(); ++k) {
      if (asleep(k)) Wake(k);
    }
  }
  sleep_ = config;
  asleep_.clear();
  rest_steps_.clear();
  sleep_pose_.clear();
  if (!config.enabled) return;
  asleep_.assign(parked_.size(), 0);
  rest_steps_.assign(parked_.size(), 0);
  sleep_pose_.assign(parked_.size(), {});
}

void HeapSim::UpdateSleeping() {
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  // a sleeping object touched by a tool or by a moving object wakes; an object touching
  // either does not fall asleep
  std::vector<char> touched(parked_.size(), 0);
  for (int c = 0; c < d->ncon; ++c) {
    const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
    const int k1 = ObjectOfBody(b1), k2 = ObjectOfBody(b2);
    if (k1 >= 0 && Moves(b2)) touched[static_cast<size_t>(k1)] = 1;
    if (k2 >= 0 && Moves(b1)) touched[static_cast<size_t>(k2)] = 1;
  }
  for (int k = 0; k < num_objects(); ++k) {
    const size_t i = static_cast<size_t>(k);
    if (parked_[i] || k == sleep_.awake_object) continue;
    if (asleep_[i]) {
      if (touched[i]) Wake(k);
      continue;
    }
    const mjtNum* v = d->qvel + object_dof_[i];
    const bool rest = mju_norm3(v) < sleep_.linear && mju_norm3(v + 3) < sleep_.angular;
    rest_steps_[i] = rest && !touched[i] ? rest_steps_[i] + 1 : 0;
    if (rest_steps_[i] >= sleep_.steps) Sleep(k);
  }
}

void HeapSim::HoldParked() {
  mjData* d = world_.data();
  for (size_t k = 0; k < parked_.size(); ++k) {
    if (!parked_[k]) continue;
    mjtNum* q = d->qpos + object_qpos_[k];
    const Eigen::Vector3d p = ObjectParkingSpot(static_cast<int>(k));
    const Eigen::Quaterniond& r = park_rotation_[k];
    q[0] = p.x(), q[1] = p.y(), q[2] = p.z(), q[3] = r.w(), q[4] = r.x(), q[5] = r.y(),
    q[6] = r.z();
    mju_zero(d->qvel + object_dof_[k], 6);
  }
}

void HeapSim::Step() {
  mj_step(world_.model(), world_.data());
  HoldParked();
  // held objects wait where they were, with the velocities they had
  for (const Held& h : held_) {
    mju_copy(world_.data()->qpos + object_qpos_[static_cast<size_t>(h.object)], h.qpos.data(), 7);
    mju_copy(world_.data()->qvel + object_dof_[static_cast<size_t>(h.object)], h.qvel.data(), 6);
  }
  // sleeping objects stay where they fell asleep
  if (!asleep_.empty()) {
    if (held_.empty()) UpdateSleeping();
    for (size_t k = 0; k < asleep_.size(); ++k) {
      if (!asleep_[k]) continue;
      mju_copy(world_.data()->qpos + object_qpos_[k], sleep_pose_[k].data(), 7);
      mju_zero(world_.data()->qvel + object_dof_[k], 6);
      ++asleep_object_steps_;
    }
  }
  // explicit integration of a fast spin gains energy every step (a thin capsule rolled
  // between fingers spun up to 200 rad/s and then diverged): cap the angular speed
  mjData* d = world_.data();
  for (size_t k = 0; k < parked_.size(); ++k) {
    if (parked_[k]) continue;
    mjtNum* w = d->qvel + object_dof_[k] + 3;
    const mjtNum speed = mju_norm3(w);
    if (speed > max_angular_speed_) {
      mju_scl3(w, w, max_angular_speed_ / speed);
      ++spin_limited_steps_;
    }
  }
  if (step_observer_) step_observer_();
}

int HeapSim::Settle(double max_time, double rest_linear, double rest_angular) {
  const int max_steps = static_cast<int>(std::ceil(max_time / world_.model()->opt.timestep));
  const mjData* d = world_.data();
  for (int s = 0; s < max_steps; ++s) {
    bool rest = true;
    for (size_t k = 0; k < parked_.size() && rest; ++k) {
      if (parked_[k]) continue;
      const mjtNum* v = d->qvel + object_dof_[k];
      rest = mju_norm3(v) < rest_linear && mju_norm3(v + 3) < rest_angular;
    }
    if (rest && s > 0) return s;
    Step();
  }
  return max_steps;
}

void HeapSim::HoldHeap(int except) {
  if (!held_.empty()) throw std::logic_error("HoldHeap: the heap is already held");
  mjModel* m = world_.model();
  const mjData* d = world_.data();
  for (int k = 0; k < num_objects(); ++k) {
    if (k == except || parked(k)) continue;
    Held h;
    h.object = k;
    const mjtNum* q = d->qpos + object_qpos_[static_cast<size_t>(k)];
    const mjtNum* v = d->qvel + object_dof_[static_cast<size_t>(k)];
    h.qpos.assign(q, q + 7);
    h.qvel.assign(v, v + 6);
    // no contacts: nothing to collide or solve for while the object waits
    const int body = object_body_[static_cast<size_t>(k)];
    for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g) {
      h.contype.push_back(m->geom_contype[g]);
      h.conaffinity.push_back(m->geom_conaffinity[g]);
      m->geom_contype[g] = 0;
      m->geom_conaffinity[g] = 0;
    }
    held_.push_back(std::move(h));
  }
}

void HeapSim::ReleaseHeld() {
  mjModel* m = world_.model();
  for (const Held& h : held_) {
    const int body = object_body_[static_cast<size_t>(h.object)];
    for (int i = 0; i < m->body_geomnum[body]; ++i) {
      m->geom_contype[m->body_geomadr[body] + i] = h.contype[static_cast<size_t>(i)];
      m->geom_conaffinity[m->body_geomadr[body] + i] = h.conaffinity[static_cast<size_t>(i)];
    }
  }
  held_.clear();
}

Eigen::AlignedBox3d HeapSim::ObjectBox(int k) const {
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  const int body = object_body_[static_cast<size_t>(k)];
  Eigen::AlignedBox3d box;
  for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g) {
    // the collision hulls only (visual meshes collide with nothing)
    const int mesh = m->geom_dataid[g];
    if (m->geom_type[g] != mjGEOM_MESH || mesh < 0 || m->geom_group[g] != kHullGeomGroup) continue;
    const Eigen::Map<const Eigen::Vector3d> origin(d->geom_xpos + 3 * g);
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> rotation(d->geom_xmat +
                                                                                  9 * g);
    const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
    for (int i = 0; i < m->mesh_vertnum[mesh]; ++i, v += 3)
      box.extend(origin + rotation * Eigen::Vector3f(v[0], v[1], v[2]).cast<double>());
  }
  return box;
}

void HeapSim::Park(int k) {
  parked_[static_cast<size_t>(k)] = 1;
  HoldParked();
}

bool HeapSim::InBin(int k) const {
  if (parked(k)) return false;
  const Eigen::Vector3d p = ObjectPosition(k);
  const BinSpec& b = bin();
  return std::abs(p.x()) < b.InnerHalfX() && std::abs(p.y()) < b.InnerHalfY() && p.z() > -0.01 &&
         p.z() < b.height + 0.05;
}

Eigen::Vector3d HeapSim::ObjectPosition(int k) const {
  const mjtNum* q = world_.data()->qpos + object_qpos_[static_cast<size_t>(k)];
  return {q[0], q[1], q[2]};
}

Eigen::Quaterniond HeapSim::ObjectOrientation(int k) const {
  const mjtNum* q = world_.data()->qpos + object_qpos_[static_cast<size_t>(k)];
  return Eigen::Quaterniond(q[3], q[4], q[5], q[6]);
}

void HeapSim::ParkTools() {
  if (!tools_.present()) return;
  mjData* d = world_.data();
  const int mocaps[3] = {tools_.cup_mocap, tools_.palm_mocap, tools_.pusher_mocap};
  for (int t = 0; t < 3; ++t) {
    const Eigen::Vector3d p = ToolParkingSpot(t);
    mju_copy3(d->mocap_pos + 3 * mocaps[t], p.data());
    d->mocap_quat[4 * mocaps[t]] = 1;
    mju_zero(d->mocap_quat + 4 * mocaps[t] + 1, 3);
  }
  PlaceGripper(ToolParkingSpot(1), Eigen::Quaterniond::Identity());
}

void HeapSim::PlaceGripper(const Eigen::Vector3d& position, const Eigen::Quaterniond& q) {
  if (!tools_.present()) return;
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  mju_copy3(d->mocap_pos + 3 * tools_.palm_mocap, position.data());
  d->mocap_quat[4 * tools_.palm_mocap] = q.w(), d->mocap_quat[4 * tools_.palm_mocap + 1] = q.x();
  d->mocap_quat[4 * tools_.palm_mocap + 2] = q.y(),
                                        d->mocap_quat[4 * tools_.palm_mocap + 3] = q.z();
  mjtNum* palm = d->qpos + tools_.palm_qpos;
  palm[0] = position.x(), palm[1] = position.y(), palm[2] = position.z();
  palm[3] = q.w(), palm[4] = q.x(), palm[5] = q.y(), palm[6] = q.z();
  mju_zero(d->qvel + tools_.palm_dof, 6);
  // fingers open, at rest
  for (int s = 0; s < 2; ++s) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, kFingerJoints[s]);
    d->qpos[tools_.finger_qpos[s]] = m->jnt_range[2 * joint + 1];
    d->qvel[tools_.finger_dof[s]] = 0;
    d->ctrl[tools_.finger_actuator[s]] = 5.0;
  }
}

SimSnapshot HeapSim::Save() const {
  const mjModel* m = world_.model();
  SimSnapshot s;
  static_cast<WorldState&>(s) = CaptureState(m, world_.data());
  s.parked = parked_;
  s.eq_active.assign(world_.data()->eq_active, world_.data()->eq_active + m->neq);
  return s;
}

void HeapSim::Restore(const SimSnapshot& s) {
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  if (!StateFits(s, m))
    throw std::invalid_argument("HeapSim::Restore: a snapshot of another model");
  // reset clears warm starts and contacts so a restored state replays bit for bit
  mj_resetData(m, d);
  ApplyState(s, m, d);
  parked_ = s.parked;
  std::copy(s.eq_active.begin(), s.eq_active.end(), d->eq_active);
  mj_forward(m, d);
}

}  // namespace mechsearch
