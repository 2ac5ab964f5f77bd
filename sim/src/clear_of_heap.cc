#include "clear_of_heap.h"

#include <algorithm>
#include <cmath>

namespace mechsearch::internal {

// the world-axis box around a tool geom (a box, cylinder or capsule; else its bounding sphere)
Eigen::AlignedBox3d GeomBox(const mjModel* m, const mjData* d, int g) {
  const Eigen::Map<const Eigen::Vector3d> c(d->geom_xpos + 3 * g);
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> r(d->geom_xmat + 9 * g);
  const mjtNum* size = m->geom_size + 3 * g;
  Eigen::Vector3d half = Eigen::Vector3d::Constant(m->geom_rbound[g]);
  if (m->geom_type[g] == mjGEOM_BOX) {
    half = r.cwiseAbs() * Eigen::Vector3d(size[0], size[1], size[2]);
  } else if (m->geom_type[g] == mjGEOM_CYLINDER || m->geom_type[g] == mjGEOM_CAPSULE) {
    // a disc of the radius swept along the axis (plus the caps of a capsule)
    const Eigen::Vector3d axis = r.col(2);
    const double cap = m->geom_type[g] == mjGEOM_CAPSULE ? size[0] : 0.0;
    for (int i = 0; i < 3; ++i)
      half[i] = size[0] * std::sqrt(std::max(0.0, 1.0 - axis[i] * axis[i])) +
                (size[1] + cap) * std::abs(axis[i]);
  }
  return Eigen::AlignedBox3d(c - half, c + half);
}

// the box around the lifted object and the tool
Eigen::AlignedBox3d LiftedBox(HeapSim& sim, int goal, const std::vector<int>& tool_geoms) {
  Eigen::AlignedBox3d box = sim.ObjectBox(goal);
  for (int g : tool_geoms) box.extend(GeomBox(sim.model(), sim.data(), g));
  return box;
}

// the boxes of every other object in play, each grown by how far it could reach in `horizon`
// seconds from its motion now (its velocity, a rise no higher than that, a fall under
// gravity, and a turn that sweeps at most its bounding sphere), plus `gap`
std::vector<Eigen::AlignedBox3d> HeapBoxes(HeapSim& sim, int goal, double horizon, double gap) {
  std::vector<Eigen::AlignedBox3d> boxes;
  const mjData* d = sim.data();
  const double g = mju_norm3(sim.model()->opt.gravity);
  for (int k = 0; k < sim.num_objects(); ++k) {
    if (k == goal || sim.parked(k)) continue;
    const int dof = sim.model()->jnt_dofadr[sim.model()->body_jntadr[sim.ObjectBody(k)]];
    const Eigen::AlignedBox3d box = sim.ObjectBox(k);
    const Eigen::Map<const Eigen::Vector3d> v(d->qvel + dof), w(d->qvel + dof + 3);
    const double radius = 0.5 * box.sizes().norm();
    const double turn = std::min(w.norm() * horizon, 1.0) * radius + gap;
    const double side = v.head<2>().norm() * horizon + turn;
    const Eigen::Vector3d low(side, side,
                              std::max(-v.z(), 0.0) * horizon + 0.5 * g * horizon * horizon + turn);
    const Eigen::Vector3d high(side, side, std::max(v.z(), 0.0) * horizon + turn);
    boxes.emplace_back(box.min() - low, box.max() + high);
  }
  return boxes;
}

bool Overlaps(const Eigen::AlignedBox3d& box, const std::vector<Eigen::AlignedBox3d>& boxes) {
  for (const Eigen::AlignedBox3d& b : boxes) {
    if (box.intersects(b)) return true;
  }
  return false;
}

// the lifted object and the tool touch nothing but each other
bool TouchesOnlyTheTool(HeapSim& sim, int goal, const std::vector<int>& tool_geoms) {
  const mjModel* m = sim.model();
  const mjData* d = sim.data();
  const int goal_body = sim.ObjectBody(goal);
  auto is_tool = [&](int g) {
    return std::find(tool_geoms.begin(), tool_geoms.end(), g) != tool_geoms.end();
  };
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
    const bool goal1 = m->geom_bodyid[g1] == goal_body, goal2 = m->geom_bodyid[g2] == goal_body;
    const bool tool1 = is_tool(g1), tool2 = is_tool(g2);
    if ((goal1 && tool2) || (goal2 && tool1)) continue;
    if (goal1 || goal2 || tool1 || tool2) return false;
  }
  return true;
}

}  // namespace mechsearch::internal
