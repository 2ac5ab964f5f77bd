// Is a lifted object clear of the rest of the heap? The bounds both ways of executing a
// grasp (executor.cc, wrench_rollout.cc) use to stop simulating the heap while an object is
// carried out of it. Internal to sim.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "mechsearch/sim/heap_sim.h"

namespace mechsearch::internal {

// the world-axis box around a tool geom (a box, cylinder or capsule; else its bounding sphere)
Eigen::AlignedBox3d GeomBox(const mjModel* m, const mjData* d, int g);

// the box around the lifted object and the tool
Eigen::AlignedBox3d LiftedBox(HeapSim& sim, int goal, const std::vector<int>& tool_geoms);

// the boxes of every other object in play, each grown by how far it could reach in `horizon`
// seconds from its motion now (its velocity, a rise no higher than that, a fall under
// gravity, and a turn that sweeps at most its bounding sphere), plus `gap`
std::vector<Eigen::AlignedBox3d> HeapBoxes(HeapSim& sim, int goal, double horizon, double gap);

bool Overlaps(const Eigen::AlignedBox3d& box, const std::vector<Eigen::AlignedBox3d>& boxes);

// the lifted object and the tool touch nothing but each other (no tool: the object touches
// nothing)
bool TouchesOnlyTheTool(HeapSim& sim, int goal, const std::vector<int>& tool_geoms);

}  // namespace mechsearch::internal
