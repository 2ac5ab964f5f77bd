#include "mechsearch/models/object_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

namespace mechsearch {

double ObjectModel::LongestSide() const {
  Aabb box = BoundsOf(visual.vertices);
  for (const auto& hull : hulls) {
    for (const Eigen::Vector3d& p : hull) box.Extend(p);
  }
  return box.Valid() ? box.Size().maxCoeff() : 0.0;
}

double ObjectModel::BoundingRadius() const {
  double r = 0.0;
  for (const auto& hull : hulls) {
    for (const Eigen::Vector3d& p : hull) r = std::max(r, p.norm());
  }
  return r;
}

double ObjectModel::NarrowestWidth() const {
  // a Fibonacci lattice of directions over the half sphere, plus the three axes
  std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ()};
  const int n = 400;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  // the face normals of the hull of every collision vertex
  std::vector<Eigen::Vector3d> points;
  for (const auto& hull : hulls) points.insert(points.end(), hull.begin(), hull.end());
  if (points.size() >= 4) {
    const TriMesh hull = ConvexHullMesh(points);
    for (const Eigen::Vector3i& f : hull.faces) {
      const Eigen::Vector3d normal =
          (hull.vertices[static_cast<size_t>(f[1])] - hull.vertices[static_cast<size_t>(f[0])])
              .cross(hull.vertices[static_cast<size_t>(f[2])] -
                     hull.vertices[static_cast<size_t>(f[0])]);
      if (normal.norm() > 1e-12) directions.push_back(normal.normalized());
    }
  }
  double narrowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& d : directions) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& hull : hulls) {
      for (const Eigen::Vector3d& p : hull) {
        lo = std::min(lo, p.dot(d));
        hi = std::max(hi, p.dot(d));
      }
    }
    if (hi >= lo) narrowest = std::min(narrowest, hi - lo);
  }
  return std::isfinite(narrowest) ? narrowest : 0.0;
}

void TranslateObject(ObjectModel& object, const Eigen::Vector3d& offset) {
  for (Eigen::Vector3d& v : object.visual.vertices) v -= offset;
  for (auto& hull : object.hulls) {
    for (Eigen::Vector3d& v : hull) v -= offset;
  }
}

void SetMassFromHulls(ObjectModel& object, double density) {
  // each part's hull as a closed mesh, then the combined properties
  std::vector<MassProperties> parts;
  parts.reserve(object.hulls.size());
  for (const auto& hull : object.hulls) {
    parts.push_back(ComputeMassProperties(ConvexHullMesh(hull)));
  }
  MassProperties total = CombineMassProperties(parts);
  object.density = density;
  object.hull_volume = total.volume;
  if (object.mesh_volume <= 0.0) object.mesh_volume = total.volume;
  object.mass = density * total.volume;
  object.inertia = density * total.inertia;
  TranslateObject(object, total.centroid);
}

bool CapMass(ObjectModel& object, double max_mass) {
  if (!std::isfinite(max_mass)) throw std::invalid_argument("CapMass: max_mass is not finite");
  if (max_mass <= 0.0 || !(object.mass > max_mass)) return false;
  // one factor for mass, density and inertia: the centre of mass and the shape of the
  // inertia ellipsoid stay where they were
  const double scale = max_mass / object.mass;
  object.mass = max_mass;
  object.density *= scale;
  object.inertia *= scale;
  return true;
}

}  // namespace mechsearch
