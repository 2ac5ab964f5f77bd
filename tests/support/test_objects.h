// Hand-made object models shared by the policy suites.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "mechsearch/models/mesh.h"
#include "mechsearch/models/object_model.h"

namespace mechsearch::testing {

// a box object (one hull) with sides `size`, mass from `density` (kg/m^3)
inline ObjectModel BoxObject(const std::string& name, const Eigen::Vector3d& size,
                             double density = 400) {
  ObjectModel o;
  o.name = name;
  o.family = "box";
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i) {
    c.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                   (i & 4 ? 0.5 : -0.5) * size.z());
  }
  o.hulls = {c};
  o.visual = ConvexHullMesh(c);
  o.rgba = {0.8f, 0.3f, 0.2f, 1.0f};
  SetMassFromHulls(o, density);
  return o;
}

// a cylinder lying along x (one 20-sided hull)
inline ObjectModel LyingCylinder(double radius, double length) {
  ObjectModel o;
  o.name = "cylinder";
  o.family = "cylinder";
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) {
    const double a = 2 * M_PI * i / 20;
    for (double x : {-length / 2, length / 2})
      pts.emplace_back(x, radius * std::cos(a), radius * std::sin(a));
  }
  o.hulls = {pts};
  o.visual = ConvexHullMesh(pts);
  SetMassFromHulls(o, 500);
  return o;
}

}  // namespace mechsearch::testing
