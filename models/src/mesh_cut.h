// Plane cuts of closed triangle meshes for the convex decomposition (decompose.cc): a cut's
// score without building its halves, the halves themselves with triangulated caps, and the
// helpers both need. Internal to models/.
#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "mechsearch/models/mesh.h"

namespace mechsearch::mesh_cut {

// a cut plane n.x = d, with the part below (n.x < d) and above.
struct Plane {
  Eigen::Vector3d n;
  double d = 0.0;
};

// volume and hull volume of both sides of a cut, and the hull volume they add
struct CutScore {
  double volume[2] = {0.0, 0.0};
  double hull_volume[2] = {0.0, 0.0};
  double excess = std::numeric_limits<double>::infinity();
};

// true when every directed edge has exactly one reverse twin: closed, edge-manifold and
// consistently oriented (cheap, no CGAL).
bool EdgesPaired(const TriMesh& mesh);
// drops vertices no face uses.
TriMesh Compact(const TriMesh& mesh);
// the volume of the convex hull of points (0 for fewer than 4 or a flat hull)
double HullVolume(const std::vector<Eigen::Vector3d>& points);
// scores the cut of `mesh` by `plane` without building the halves: with the origin on the
// plane the caps add no volume, so the clipped triangles give each side's volume exactly.
// false when a vertex lies within eps of the plane, or a side is empty or of no volume
bool ScoreCut(const TriMesh& mesh, const Plane& plane, double eps, CutScore& score);
// cuts a closed mesh into its closed parts below and above the plane (caps triangulated);
// false when the cut or its caps fail
bool SplitMesh(const TriMesh& mesh, const Plane& plane, double eps, TriMesh halves[2]);
// splits a mesh into its face-connected components.
std::vector<TriMesh> Components(const TriMesh& mesh);

}  // namespace mechsearch::mesh_cut
