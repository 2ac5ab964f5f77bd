// Triangle meshes and their mass properties.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mechsearch {

// a triangle mesh; faces are counter-clockwise seen from outside (outward normals).
// value type: copyable and movable.
struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;

  bool empty() const { return vertices.empty() || faces.empty(); }
};

// volume, centroid and inertia of a closed mesh at unit density.
struct MassProperties {
  double volume = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // inertia tensor about the centroid, in the mesh frame, for density 1
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// exact polyhedral mass properties (divergence theorem); the mesh must be closed and
// consistently oriented, otherwise the volume is meaningless (it may come out negative).
MassProperties ComputeMassProperties(const TriMesh& mesh);

// sums the mass properties of disjoint parts (unit density), moving inertias to the
// common centroid with the parallel-axis theorem.
MassProperties CombineMassProperties(const std::vector<MassProperties>& parts);

// axis-aligned bounds of a point set.
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void Extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  Eigen::Vector3d Size() const { return max - min; }
  bool Valid() const { return (max.array() >= min.array()).all(); }
};
Aabb BoundsOf(const std::vector<Eigen::Vector3d>& points);

// convex hull of a point set as a closed, outward-oriented triangle mesh (CGAL).
// returns an empty mesh when the points are fewer than four or coplanar.
TriMesh ConvexHullMesh(const std::vector<Eigen::Vector3d>& points);

// concatenates meshes into one (no welding); used to build a render mesh from parts.
TriMesh ConcatenateMeshes(const std::vector<TriMesh>& meshes);

// true when every coordinate is finite.
bool AllFinite(const TriMesh& mesh);

}  // namespace mechsearch
