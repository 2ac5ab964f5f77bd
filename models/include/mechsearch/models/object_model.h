// One rigid object: render mesh, convex collision parts and mass properties.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsearch/models/mesh.h"

namespace mechsearch {

// a rigid object in its own frame, with the centre of mass at the origin.
// value type: copyable and movable.
struct ObjectModel {
  std::string name;    // unique within a set, [A-Za-z0-9_-]
  std::string family;  // shape family ("box", "mug", ... or "imported")
  std::string source;  // generator parameters or the imported file

  TriMesh visual;                                   // render mesh
  std::vector<std::vector<Eigen::Vector3d>> hulls;  // convex collision parts (vertices)

  double density = 0.0;                               // kg/m^3
  double mass = 0.0;                                  // kg
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the origin (= centre of mass)
  Eigen::Vector4f rgba = Eigen::Vector4f(0.5f, 0.5f, 0.5f, 1.0f);

  double mesh_volume = 0.0;  // volume of the (repaired) solid, m^3
  double hull_volume = 0.0;  // summed volume of the convex parts, m^3

  // longest side of the axis-aligned box around the render mesh, m
  double LongestSide() const;
  // radius of the smallest origin-centred sphere holding every collision vertex, m
  double BoundingRadius() const;
  // the object's narrowest width: the smallest extent of its collision vertices across the
  // face normals of their convex hull and 400 directions spread over the sphere (exact
  // where a hull face lies on the narrowest side, as for boxes and slabs), m. A parallel
  // jaw can close on the object only across a width under its opening.
  double NarrowestWidth() const;
};

// moves every vertex by -offset (used to put the centre of mass at the origin).
void TranslateObject(ObjectModel& object, const Eigen::Vector3d& offset);

// fills mass, inertia, volumes from the convex parts at the given density and
// recentres the object at its centre of mass. Parts are taken as disjoint.
void SetMassFromHulls(ObjectModel& object, double density);

// lightens an object heavier than max_mass to max_mass, scaling its density and inertia
// alike: a uniformly lighter solid of the same shape, with the same centre of mass and radii
// of gyration (a hollow object of that mass would have larger ones). Returns whether it
// changed the object. max_mass <= 0 leaves it alone; a non-finite max_mass is
// std::invalid_argument.
bool CapMass(ObjectModel& object, double max_mass);

}  // namespace mechsearch
