// Mesh repair (CGAL alpha wrapping) and approximate convex decomposition.
#pragma once

#include <vector>

#include "mechsearch/models/mesh.h"

namespace mechsearch {

// true when the mesh is a valid solid: closed, manifold, consistently and outward oriented
// (positive volume) and, up to 200k faces, free of self-intersections.
bool IsClosedSolid(const TriMesh& mesh);

// closes the holes of an open but otherwise clean mesh by triangulating each boundary loop
// (CGAL hole filling), keeping the surface as it is. Returns an empty mesh when the result
// is not a closed solid (then wrap it) or a hole is too long to fill.
TriMesh FillHoles(const TriMesh& mesh);

// wraps any triangle soup into a closed 2-manifold with CGAL 3D alpha wrapping.
// alpha and offset are fractions of the bounding-box diagonal (1/50 and 1/600 repair a
// 5k-triangle mesh in well under a second). A hole wider than alpha is not bridged: the
// wrap then follows both sides of the surface. Returns an empty mesh on failure.
TriMesh AlphaWrap(const TriMesh& soup, double relative_alpha, double relative_offset);

// reduces a closed mesh to about target_faces triangles (edge collapse); keeps it closed.
// Returns the input unchanged when it is small enough or the collapse fails.
TriMesh Simplify(const TriMesh& mesh, int target_faces);

struct DecomposeOptions {
  int max_hulls = 16;
  int max_hull_vertices = 32;
  // stop splitting a part when (hull volume - part volume) / part volume is below this
  double concavity_tolerance = 0.05;
};

// recursive plane splitting of a closed mesh into convex parts, each given as the vertex
// set of its hull. The part with the largest hull excess (hull volume - part volume) is cut
// next, by the axis-aligned or principal-axis plane that leaves the least summed excess,
// until every part is within concavity_tolerance or max_hulls is reached. A hull with more
// than max_hull_vertices vertices is reduced greedily, then scaled about its centroid back
// to the full hull's volume (by 20% at most). Parts are disjoint up to that scaling.
// Without a closed solid (or with max_hulls 1) returns the single hull of the vertices;
// never throws.
std::vector<std::vector<Eigen::Vector3d>> DecomposeConvex(const TriMesh& solid,
                                                          const DecomposeOptions& options);

}  // namespace mechsearch
