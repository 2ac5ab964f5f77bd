#include "mechsearch/models/object_model.h"

#include <algorithm>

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

}  // namespace mechsearch
