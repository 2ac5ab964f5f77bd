#include "mesh_cut.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

// CGAL's triangulation containers trip gcc's flow-based null check (a false positive
// inside CGAL, reported through inlining, so the system-header exemption misses it)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/convex_hull_3.h>
#pragma GCC diagnostic pop

namespace mechsearch::mesh_cut {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;

// the vertices of the 2d convex hull of points lying in a plane (monotone chain, collinear
// points dropped): the only cap points that can be vertices of a half's hull.
std::vector<Eigen::Vector3d> PlanarHull(const std::vector<Eigen::Vector3d>& points,
                                        const Eigen::Vector3d& normal) {
  if (points.size() <= 3) return points;
  Eigen::Vector3d helper =
      std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Vector3d u = normal.cross(helper).normalized();
  Eigen::Vector3d v = normal.cross(u);
  struct P2 {
    double x, y;
    int id;
  };
  std::vector<P2> p(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    p[i] = {points[i].dot(u), points[i].dot(v), static_cast<int>(i)};
  }
  std::sort(p.begin(), p.end(),
            [](const P2& a, const P2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto cross = [](const P2& o, const P2& a, const P2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<P2> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i + 1 < k; ++i) out.push_back(points[h[i].id]);
  return out;
}

// signed distances of the vertices to the plane; false when a vertex lies (almost) on it.
bool SignedDistances(const TriMesh& mesh, const Plane& plane, double eps, std::vector<double>& s) {
  s.resize(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    s[i] = plane.n.dot(mesh.vertices[i]) - plane.d;
    if (std::abs(s[i]) < eps) return false;
  }
  return true;
}

// constrained triangulation of the cut polygons, vertices tagged with their mesh index
struct CapFaceInfo {
  int nesting = -1;
};
using CapVb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using CapFbi = CGAL::Triangulation_face_base_with_info_2<CapFaceInfo, Kernel>;
using CapFb = CGAL::Constrained_triangulation_face_base_2<Kernel, CapFbi>;
using CapTds = CGAL::Triangulation_data_structure_2<CapVb, CapFb>;
using CapCdt =
    CGAL::Constrained_Delaunay_triangulation_2<Kernel, CapTds, CGAL::Exact_predicates_tag>;

// triangulates the region enclosed by the cut segments (odd nesting depth), appending
// triangles facing +n (seen from above). false when the loops do not triangulate cleanly.
bool TriangulateCap(const std::vector<Eigen::Vector3d>& vertices,
                    const std::vector<std::pair<int, int>>& segments, const Plane& plane,
                    std::vector<Eigen::Vector3i>& cap) {
  // orthonormal basis of the plane with u x v = n
  Eigen::Vector3d helper =
      std::abs(plane.n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Vector3d u = plane.n.cross(helper).normalized();
  Eigen::Vector3d v = plane.n.cross(u);
  CapCdt cdt;
  std::unordered_map<int, CapCdt::Vertex_handle> handles;
  auto handle = [&](int id) {
    auto it = handles.find(id);
    if (it != handles.end()) return it->second;
    const Eigen::Vector3d& p = vertices[id];
    const size_t before = cdt.number_of_vertices();
    CapCdt::Vertex_handle h = cdt.insert(Kernel::Point_2(p.dot(u), p.dot(v)));
    if (cdt.number_of_vertices() == before) return CapCdt::Vertex_handle();  // merged points
    h->info() = id;
    handles.emplace(id, h);
    return h;
  };
  for (const auto& [a, b] : segments) {
    CapCdt::Vertex_handle ha = handle(a), hb = handle(b);
    if (ha == CapCdt::Vertex_handle() || hb == CapCdt::Vertex_handle() || ha == hb) return false;
    cdt.insert_constraint(ha, hb);
  }
  // crossing constraints would have added untagged vertices
  if (cdt.number_of_vertices() != handles.size()) return false;
  // flood fill nesting depth from the infinite face, +1 across each constrained edge
  for (CapCdt::All_faces_iterator f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) {
    f->info().nesting = -1;
  }
  std::vector<CapCdt::Face_handle> frontier{cdt.infinite_face()};
  cdt.infinite_face()->info().nesting = 0;
  std::vector<CapCdt::Face_handle> next;
  while (!frontier.empty()) {
    next.clear();
    // fill the current depth, queueing faces across constraints for the next depth
    std::vector<CapCdt::Face_handle> stack = frontier;
    while (!stack.empty()) {
      CapCdt::Face_handle f = stack.back();
      stack.pop_back();
      const int depth = f->info().nesting;
      for (int i = 0; i < 3; ++i) {
        CapCdt::Face_handle g = f->neighbor(i);
        if (g->info().nesting >= 0) continue;
        if (cdt.is_constrained(CapCdt::Edge(f, i))) {
          next.push_back(g);
        } else {
          g->info().nesting = depth;
          stack.push_back(g);
        }
      }
    }
    const int depth = frontier.front()->info().nesting;
    frontier.clear();
    for (CapCdt::Face_handle g : next) {
      if (g->info().nesting < 0) {
        g->info().nesting = depth + 1;
        frontier.push_back(g);
      }
    }
  }
  size_t before = cap.size();
  for (CapCdt::Finite_faces_iterator f = cdt.finite_faces_begin(); f != cdt.finite_faces_end();
       ++f) {
    if (f->info().nesting % 2 != 1) continue;
    cap.emplace_back(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info());
  }
  return cap.size() > before;
}

}  // namespace

// true when every directed edge has exactly one reverse twin: closed, edge-manifold and
// consistently oriented (cheap, no CGAL).
bool EdgesPaired(const TriMesh& mesh) {
  std::unordered_map<uint64_t, int> count;
  count.reserve(mesh.faces.size() * 3);
  auto key = [](int a, int b) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
  };
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      if (++count[key(f[k], f[(k + 1) % 3])] > 1) return false;
    }
  }
  for (const auto& [k, c] : count) {
    int a = static_cast<int>(k >> 32);
    int b = static_cast<int>(k & 0xffffffffu);
    if (count.find(key(b, a)) == count.end()) return false;
  }
  return true;
}

// drops vertices no face uses.
TriMesh Compact(const TriMesh& mesh) {
  TriMesh out;
  std::vector<int> remap(mesh.vertices.size(), -1);
  out.faces.reserve(mesh.faces.size());
  for (const Eigen::Vector3i& f : mesh.faces) {
    Eigen::Vector3i g;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[f[k]];
      if (r < 0) {
        r = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[f[k]]);
      }
      g[k] = r;
    }
    out.faces.push_back(g);
  }
  return out;
}

double HullVolume(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) return 0.0;
  // a tiny deterministic jitter puts structured meshes (rings of coplanar, cocircular
  // vertices, flat caps) in general position, so the filtered predicates never fall back
  // to exact arithmetic; the volume moves by a relative 1e-8 at most
  Aabb box = BoundsOf(points);
  const double jitter = 1e-9 * box.Size().norm();
  uint32_t state = 12345u;
  auto next = [&state]() {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / static_cast<double>(1u << 24) - 0.5;
  };
  std::vector<Point3> pts;
  pts.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    pts.emplace_back(p.x() + jitter * next(), p.y() + jitter * next(), p.z() + jitter * next());
  }
  // (the indexed-triangle-set overload of convex_hull_3 crashed here on coplanar input)
  SurfaceMesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  if (hull.number_of_faces() < 4) return 0.0;
  // signed tetrahedra from the first point
  const Point3& o = pts[0];
  auto rel = [&](const Point3& p) {
    return Eigen::Vector3d(p.x() - o.x(), p.y() - o.y(), p.z() - o.z());
  };
  double vol6 = 0.0;
  for (SurfaceMesh::Face_index f : hull.faces()) {
    SurfaceMesh::Halfedge_index h = hull.halfedge(f);
    Eigen::Vector3d a = rel(hull.point(hull.source(h)));
    Eigen::Vector3d b = rel(hull.point(hull.target(h)));
    Eigen::Vector3d c = rel(hull.point(hull.target(hull.next(h))));
    vol6 += a.dot(b.cross(c));
  }
  return std::abs(vol6) / 6.0;
}

bool ScoreCut(const TriMesh& mesh, const Plane& plane, double eps, CutScore& score) {
  std::vector<double> s;
  if (!SignedDistances(mesh, plane, eps, s)) return false;
  const Eigen::Vector3d origin = plane.n * plane.d;
  std::vector<Eigen::Vector3d> pts[2], cap;
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    pts[s[i] < 0 ? 0 : 1].push_back(mesh.vertices[i]);
  if (pts[0].empty() || pts[1].empty()) return false;
  double vol6[2] = {0.0, 0.0};
  auto tet = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return (a - origin).dot((b - origin).cross(c - origin));
  };
  for (const Eigen::Vector3i& f : mesh.faces) {
    int side[3];
    for (int k = 0; k < 3; ++k) side[k] = s[f[k]] < 0 ? 0 : 1;
    if (side[0] == side[1] && side[1] == side[2]) {
      vol6[side[0]] += tet(mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]);
      continue;
    }
    // rotate so that vertex 0 is alone on its side
    int r = (side[1] == side[2]) ? 0 : (side[0] == side[2]) ? 1 : 2;
    int ia = f[r], ib = f[(r + 1) % 3], ic = f[(r + 2) % 3];
    const Eigen::Vector3d& a = mesh.vertices[ia];
    const Eigen::Vector3d& b = mesh.vertices[ib];
    const Eigen::Vector3d& c = mesh.vertices[ic];
    Eigen::Vector3d pab = a + (b - a) * (s[ia] / (s[ia] - s[ib]));
    Eigen::Vector3d pac = a + (c - a) * (s[ia] / (s[ia] - s[ic]));
    int lone = side[r];
    vol6[lone] += tet(a, pab, pac);
    vol6[1 - lone] += tet(pab, b, c) + tet(pab, c, pac);
    // each cut edge once (its two faces see it in opposite directions)
    if (ia < ib) cap.push_back(pab);
    if (ia < ic) cap.push_back(pac);
  }
  cap = PlanarHull(cap, plane.n);
  for (int k = 0; k < 2; ++k) {
    pts[k].insert(pts[k].end(), cap.begin(), cap.end());
    score.volume[k] = vol6[k] / 6.0;
    score.hull_volume[k] = HullVolume(pts[k]);
  }
  if (score.volume[0] <= 0.0 || score.volume[1] <= 0.0) return false;
  score.excess = std::max(0.0, score.hull_volume[0] - score.volume[0]) +
                 std::max(0.0, score.hull_volume[1] - score.volume[1]);
  return true;
}

// cuts a closed mesh into its closed parts below and above the plane (caps triangulated).
bool SplitMesh(const TriMesh& mesh, const Plane& plane, double eps, TriMesh halves[2]) {
  std::vector<double> s;
  if (!SignedDistances(mesh, plane, eps, s)) return false;
  // shared vertex pool: the mesh vertices, then one point per cut edge
  std::vector<Eigen::Vector3d> pool = mesh.vertices;
  std::unordered_map<uint64_t, int> edge_point;
  auto cut = [&](int a, int b) {
    int lo = std::min(a, b), hi = std::max(a, b);
    uint64_t key = (static_cast<uint64_t>(lo) << 32) | static_cast<uint32_t>(hi);
    auto it = edge_point.find(key);
    if (it != edge_point.end()) return it->second;
    double t = s[lo] / (s[lo] - s[hi]);
    pool.push_back(mesh.vertices[lo] + (mesh.vertices[hi] - mesh.vertices[lo]) * t);
    int id = static_cast<int>(pool.size()) - 1;
    edge_point.emplace(key, id);
    return id;
  };
  std::vector<Eigen::Vector3i> faces[2];
  std::vector<std::pair<int, int>> segments;  // cap boundary of the lower half, oriented
  for (const Eigen::Vector3i& f : mesh.faces) {
    int side[3];
    for (int k = 0; k < 3; ++k) side[k] = s[f[k]] < 0 ? 0 : 1;
    if (side[0] == side[1] && side[1] == side[2]) {
      faces[side[0]].push_back(f);
      continue;
    }
    int r = (side[1] == side[2]) ? 0 : (side[0] == side[2]) ? 1 : 2;
    int a = f[r], b = f[(r + 1) % 3], c = f[(r + 2) % 3];
    int pab = cut(a, b), pac = cut(a, c);
    int lone = side[r];
    faces[lone].emplace_back(a, pab, pac);
    faces[1 - lone].emplace_back(pab, b, c);
    faces[1 - lone].emplace_back(pab, c, pac);
    if (lone == 0) {
      segments.emplace_back(pab, pac);
    } else {
      segments.emplace_back(pac, pab);
    }
  }
  if (faces[0].empty() || faces[1].empty()) return false;
  // (a plane between the shells of a part cuts nothing: no cap then)
  std::vector<Eigen::Vector3i> cap;
  if (!segments.empty() && !TriangulateCap(pool, segments, plane, cap)) return false;
  for (const Eigen::Vector3i& t : cap) {
    faces[0].push_back(t);                    // lower half: cap faces +n
    faces[1].emplace_back(t[0], t[2], t[1]);  // upper half: cap faces -n
  }
  for (int k = 0; k < 2; ++k) {
    TriMesh half;
    half.vertices = pool;
    half.faces = std::move(faces[k]);
    halves[k] = Compact(half);
    if (!EdgesPaired(halves[k])) return false;
  }
  return true;
}

// splits a mesh into its face-connected components.
std::vector<TriMesh> Components(const TriMesh& mesh) {
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Eigen::Vector3i& f : mesh.faces) {
    int a = find(f[0]);
    parent[find(f[1])] = a;
    parent[find(f[2])] = a;
  }
  std::unordered_map<int, int> label;
  std::vector<TriMesh> parts;
  for (const Eigen::Vector3i& f : mesh.faces) {
    int root = find(f[0]);
    auto [it, inserted] = label.emplace(root, static_cast<int>(parts.size()));
    if (inserted) {
      parts.emplace_back();
      parts.back().vertices = mesh.vertices;
    }
    parts[it->second].faces.push_back(f);
  }
  if (parts.size() == 1) return {mesh};
  for (TriMesh& p : parts) p = Compact(p);
  return parts;
}

}  // namespace mechsearch::mesh_cut
