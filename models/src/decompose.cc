#include "mechsearch/models/decompose.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

// CGAL's triangulation containers trip gcc's flow-based null check (a false positive
// inside CGAL, reported through inlining, so the system-header exemption misses it)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/alpha_wrap_3.h>
#pragma GCC diagnostic pop

#include "mesh_cut.h"

namespace mechsearch {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;
using Soup = std::vector<std::array<std::size_t, 3>>;

namespace pmp = CGAL::Polygon_mesh_processing;
using mesh_cut::Compact;
using mesh_cut::Components;
using mesh_cut::CutScore;
using mesh_cut::EdgesPaired;
using mesh_cut::HullVolume;
using mesh_cut::Plane;
using mesh_cut::ScoreCut;
using mesh_cut::SplitMesh;

// meshes above this many faces skip the (quadratic-ish) self-intersection test
constexpr size_t kMaxFacesForSelfIntersection = 200000;

// ---------------------------------------------------------------- conversions

std::vector<Point3> ToPoints(const TriMesh& mesh) {
  std::vector<Point3> pts;
  pts.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) pts.emplace_back(v.x(), v.y(), v.z());
  return pts;
}

Soup ToSoup(const TriMesh& mesh) {
  Soup soup;
  soup.reserve(mesh.faces.size());
  for (const Eigen::Vector3i& f : mesh.faces) {
    soup.push_back({static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]),
                    static_cast<std::size_t>(f[2])});
  }
  return soup;
}

// copies a surface mesh (garbage collected first) into a TriMesh.
TriMesh FromSurfaceMesh(SurfaceMesh& sm) {
  sm.collect_garbage();
  TriMesh out;
  out.vertices.reserve(sm.number_of_vertices());
  std::vector<int> remap(sm.number_of_vertices(), -1);
  for (SurfaceMesh::Vertex_index v : sm.vertices()) {
    remap[v.idx()] = static_cast<int>(out.vertices.size());
    const Point3& p = sm.point(v);
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  out.faces.reserve(sm.number_of_faces());
  for (SurfaceMesh::Face_index f : sm.faces()) {
    Eigen::Vector3i tri;
    int k = 0;
    for (SurfaceMesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) tri[k] = remap[v.idx()];
      ++k;
    }
    if (k == 3) out.faces.push_back(tri);
  }
  return out;
}

// true when every index is in range and no face repeats a vertex.
bool FacesWellFormed(const TriMesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3i& f : mesh.faces) {
    if (f.minCoeff() < 0 || f.maxCoeff() >= nv) return false;
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) return false;
  }
  return true;
}

// ---------------------------------------------------------------- decomposition

struct Part {
  TriMesh mesh;
  double volume = 0.0;
  double hull_volume = 0.0;
  bool done = false;  // no plane cuts it

  double Excess() const { return std::max(0.0, hull_volume - volume); }
  double Concavity() const { return volume > 0.0 ? Excess() / volume : 0.0; }
};

Part MakePart(TriMesh mesh) {
  Part p;
  p.volume = ComputeMassProperties(mesh).volume;
  p.hull_volume = HullVolume(mesh.vertices);
  p.mesh = std::move(mesh);
  return p;
}

// candidate cut directions: the part's principal axes, then the world axes.
std::vector<Eigen::Vector3d> CutAxes(const TriMesh& mesh) {
  std::vector<Eigen::Vector3d> axes;
  MassProperties mp = ComputeMassProperties(mesh);
  if (mp.volume > 0.0 && mp.inertia.allFinite()) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia);
    if (eig.info() == Eigen::Success) {
      for (int k = 0; k < 3; ++k) axes.push_back(eig.eigenvectors().col(k).normalized());
    }
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    bool dup = false;
    for (const Eigen::Vector3d& a : axes) dup = dup || std::abs(a.dot(e)) > 0.97;
    if (!dup) axes.push_back(e);
  }
  return axes;
}

// the cut of a part that leaves the least summed hull excess, plus a small penalty on
// unequal halves; false when no plane cuts it. A cut never adds excess, but one alone may
// not lower it (any cut of a ring keeps its total hull volume): then the balance term
// picks the halving cut, whose pieces improve on the next cuts.
bool BestCut(const Part& part, double eps, Plane& best_plane) {
  constexpr double kBalance = 0.05;
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  auto try_plane = [&](Plane plane) {
    CutScore score;
    // jitter a plane that passes through a vertex
    bool ok = false;
    for (int attempt = 0; attempt < 4 && !ok; ++attempt) {
      ok = ScoreCut(part.mesh, plane, eps, score);
      if (!ok) plane.d += 7.3 * eps * (attempt + 1);
    }
    if (!ok) return;
    double cost = score.excess + kBalance * std::abs(score.volume[0] - score.volume[1]);
    if (cost < best) {
      best = cost;
      best_plane = plane;
      found = true;
    }
  };
  for (const Eigen::Vector3d& axis : CutAxes(part.mesh)) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& v : part.mesh.vertices) {
      double t = axis.dot(v);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (!(hi - lo > 100.0 * eps)) continue;
    constexpr int kSteps = 8;
    for (int i = 1; i < kSteps; ++i) try_plane({axis, lo + (hi - lo) * i / kSteps});
  }
  // refine around the best plane along its own axis
  if (found) {
    Plane coarse = best_plane;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& v : part.mesh.vertices) {
      double t = coarse.n.dot(v);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    for (double f : {-1.0 / 16, 1.0 / 16}) try_plane({coarse.n, coarse.d + f * (hi - lo)});
  }
  return found;
}

// at most max_vertices hull vertices: greedily add the point farthest outside the current
// hull (a truncated quickhull), so the kept hull loses as little volume as possible.
std::vector<Eigen::Vector3d> ReduceHull(const std::vector<Eigen::Vector3d>& points,
                                        int max_vertices) {
  TriMesh hull = ConvexHullMesh(points);
  if (hull.empty()) return {};
  if (static_cast<int>(hull.vertices.size()) <= max_vertices || max_vertices < 4) {
    return hull.vertices;
  }
  const std::vector<Eigen::Vector3d>& cand = hull.vertices;
  // seed tetrahedron: extreme point, farthest from it, from their line, from their plane
  std::vector<int> chosen;
  std::vector<char> used(cand.size(), 0);
  auto pick = [&](auto&& dist) {
    int arg = -1;
    double best = -1.0;
    for (size_t i = 0; i < cand.size(); ++i) {
      if (used[i]) continue;
      double d = dist(cand[i]);
      if (d > best) {
        best = d;
        arg = static_cast<int>(i);
      }
    }
    if (arg >= 0) {
      used[arg] = 1;
      chosen.push_back(arg);
    }
  };
  pick([](const Eigen::Vector3d& p) { return -p.x(); });
  const Eigen::Vector3d p0 = cand[chosen[0]];
  pick([&](const Eigen::Vector3d& p) { return (p - p0).squaredNorm(); });
  const Eigen::Vector3d dir = (cand[chosen[1]] - p0).normalized();
  pick([&](const Eigen::Vector3d& p) { return (p - p0).cross(dir).squaredNorm(); });
  const Eigen::Vector3d nrm = dir.cross(cand[chosen[2]] - p0).normalized();
  pick([&](const Eigen::Vector3d& p) { return std::abs((p - p0).dot(nrm)); });
  std::vector<Eigen::Vector3d> kept;
  for (int i : chosen) kept.push_back(cand[i]);
  while (static_cast<int>(kept.size()) < max_vertices) {
    TriMesh h = ConvexHullMesh(kept);
    if (h.empty()) break;
    // outward face planes of the current hull
    std::vector<Eigen::Vector4d> planes;
    for (const Eigen::Vector3i& f : h.faces) {
      Eigen::Vector3d n =
          (h.vertices[f[1]] - h.vertices[f[0]]).cross(h.vertices[f[2]] - h.vertices[f[0]]);
      double len = n.norm();
      if (len <= 0.0) continue;
      n /= len;
      planes.emplace_back(n.x(), n.y(), n.z(), n.dot(h.vertices[f[0]]));
    }
    int arg = -1;
    double best = 0.0;
    for (size_t i = 0; i < cand.size(); ++i) {
      if (used[i]) continue;
      double out = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector4d& pl : planes)
        out = std::max(out, pl.head<3>().dot(cand[i]) - pl[3]);
      if (out > best) {
        best = out;
        arg = static_cast<int>(i);
      }
    }
    if (arg < 0) break;
    used[arg] = 1;
    kept.push_back(cand[arg]);
  }
  TriMesh final_hull = ConvexHullMesh(kept);
  if (final_hull.empty()) return kept;
  // the kept hull is inscribed in the full one: scale it about its centroid to the full
  // volume (by 20% at most), so masses and contact surfaces err on both sides, not inside
  MassProperties reduced = ComputeMassProperties(final_hull);
  const double full = ComputeMassProperties(hull).volume;
  std::vector<Eigen::Vector3d> out = final_hull.vertices;
  if (reduced.volume > 0.0 && full > reduced.volume) {
    const double grow = std::min(1.2, std::cbrt(full / reduced.volume));
    for (Eigen::Vector3d& p : out) p = reduced.centroid + grow * (p - reduced.centroid);
  }
  return out;
}

}  // namespace

bool IsClosedSolid(const TriMesh& mesh) {
  try {
    if (mesh.faces.size() < 4 || !AllFinite(mesh) || !FacesWellFormed(mesh)) return false;
    // closed and consistently oriented: every directed edge has its reverse twin
    if (!EdgesPaired(mesh)) return false;
    // no pinched (non-manifold) vertices
    if (!pmp::is_polygon_soup_a_polygon_mesh(ToSoup(mesh))) return false;
    // outward orientation: positive enclosed volume
    if (!(ComputeMassProperties(mesh).volume > 0.0)) return false;
    // intersection-free, when affordable
    if (mesh.faces.size() <= kMaxFacesForSelfIntersection) {
      SurfaceMesh sm;
      pmp::polygon_soup_to_polygon_mesh(ToPoints(mesh), ToSoup(mesh), sm);
      if (pmp::does_self_intersect(sm)) return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

TriMesh FillHoles(const TriMesh& mesh) {
  // holes with more boundary edges than this are left to alpha wrapping (the filling
  // search grows fast with the loop length)
  constexpr size_t kMaxHoleEdges = 400;
  try {
    if (mesh.empty() || !AllFinite(mesh)) return {};
    std::vector<Point3> points = ToPoints(mesh);
    std::vector<std::vector<std::size_t>> polygons;
    polygons.reserve(mesh.faces.size());
    const int nv = static_cast<int>(mesh.vertices.size());
    for (const Eigen::Vector3i& f : mesh.faces) {
      if (f.minCoeff() < 0 || f.maxCoeff() >= nv) return {};
      polygons.push_back({static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]),
                          static_cast<std::size_t>(f[2])});
    }
    // merge duplicates, drop degenerate faces, then orient (splitting pinched vertices)
    pmp::repair_polygon_soup(points, polygons);
    if (polygons.size() < 2) return {};
    pmp::orient_polygon_soup(points, polygons);
    SurfaceMesh sm;
    pmp::polygon_soup_to_polygon_mesh(points, polygons, sm);
    std::vector<SurfaceMesh::Halfedge_index> borders;
    pmp::extract_boundary_cycles(sm, std::back_inserter(borders));
    for (SurfaceMesh::Halfedge_index h : borders) {
      size_t length = 0;
      for (SurfaceMesh::Halfedge_index g : CGAL::halfedges_around_face(h, sm)) {
        (void)g;
        ++length;
      }
      if (length > kMaxHoleEdges) return {};
      std::vector<SurfaceMesh::Face_index> patch;
      pmp::triangulate_hole(sm, h, std::back_inserter(patch));
      if (patch.empty()) return {};
    }
    TriMesh out = FromSurfaceMesh(sm);
    // the soup may have been oriented inside out
    if (ComputeMassProperties(out).volume < 0.0) {
      for (Eigen::Vector3i& f : out.faces) std::swap(f[1], f[2]);
    }
    return IsClosedSolid(out) ? out : TriMesh{};
  } catch (const std::exception&) {
    return {};
  }
}

TriMesh AlphaWrap(const TriMesh& soup, double relative_alpha, double relative_offset) {
  try {
    if (soup.empty() || !AllFinite(soup) || !(relative_alpha > 0.0) || !(relative_offset > 0.0)) {
      return {};
    }
    Aabb box = BoundsOf(soup.vertices);
    double diag = box.Size().norm();
    if (!(diag > 0.0)) return {};
    // keep only triangles with area (the oracle dislikes degenerate ones)
    Soup faces;
    faces.reserve(soup.faces.size());
    const int nv = static_cast<int>(soup.vertices.size());
    for (const Eigen::Vector3i& f : soup.faces) {
      if (f.minCoeff() < 0 || f.maxCoeff() >= nv) continue;
      const Eigen::Vector3d& a = soup.vertices[f[0]];
      double area2 = (soup.vertices[f[1]] - a).cross(soup.vertices[f[2]] - a).norm();
      if (!(area2 > 1e-14 * diag * diag)) continue;
      faces.push_back({static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]),
                       static_cast<std::size_t>(f[2])});
    }
    if (faces.empty()) return {};
    SurfaceMesh wrap;
    CGAL::alpha_wrap_3(ToPoints(soup), faces, relative_alpha * diag, relative_offset * diag, wrap);
    if (wrap.number_of_faces() < 4) return {};
    return FromSurfaceMesh(wrap);
  } catch (const std::exception&) {
    return {};
  }
}

TriMesh Simplify(const TriMesh& mesh, int target_faces) {
  if (target_faces < 4 || static_cast<int>(mesh.faces.size()) <= target_faces) return mesh;
  try {
    if (!FacesWellFormed(mesh) || !pmp::is_polygon_soup_a_polygon_mesh(ToSoup(mesh))) return mesh;
    SurfaceMesh sm;
    pmp::polygon_soup_to_polygon_mesh(ToPoints(mesh), ToSoup(mesh), sm);
    if (!CGAL::is_triangle_mesh(sm)) return mesh;
    // a closed triangle mesh has 3/2 edges per face
    namespace sms = CGAL::Surface_mesh_simplification;
    sms::Count_stop_predicate<SurfaceMesh> stop(static_cast<std::size_t>(target_faces) * 3 / 2);
    sms::edge_collapse(sm, stop);
    TriMesh out = FromSurfaceMesh(sm);
    // keep the input when the collapse broke the solid
    if (out.faces.size() < 4 || !EdgesPaired(out) || !(ComputeMassProperties(out).volume > 0.0)) {
      return mesh;
    }
    return out;
  } catch (const std::exception&) {
    return mesh;
  }
}

namespace {

// cuts a part in two at its best plane, once more a hair off if that cut fails: false, no cut
bool CutInTwo(const Part& part, double eps, TriMesh (&halves)[2]) {
  Plane plane;
  if (!BestCut(part, eps, plane)) return false;
  try {
    if (SplitMesh(part.mesh, plane, eps, halves)) return true;
    plane.d += 13.1 * eps;  // once more, a hair off
    return SplitMesh(part.mesh, plane, eps, halves);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

std::vector<std::vector<Eigen::Vector3d>> DecomposeConvex(const TriMesh& solid,
                                                          const DecomposeOptions& options) {
  std::vector<std::vector<Eigen::Vector3d>> hulls;
  if (solid.empty() || !AllFinite(solid)) return hulls;
  const int max_vertices = std::max(4, options.max_hull_vertices);
  // without a usable solid, the single hull of the points
  auto single = [&]() {
    std::vector<Eigen::Vector3d> h = ReduceHull(solid.vertices, max_vertices);
    if (!h.empty()) hulls.push_back(std::move(h));
    return hulls;
  };
  try {
    if (options.max_hulls <= 1 || !FacesWellFormed(solid) || !EdgesPaired(solid)) return single();
    Part root = MakePart(Compact(solid));
    if (!(root.volume > 0.0)) return single();
    const double eps = 1e-9 * BoundsOf(root.mesh.vertices).Size().norm();

    // one part per shell; inside-out shells are cavities, which the hulls fill anyway.
    // More shells than hulls: start from the whole, the cuts group shells by place.
    std::vector<Part> parts;
    for (TriMesh& c : Components(root.mesh)) {
      Part p = MakePart(std::move(c));
      if (p.volume > 0.0) parts.push_back(std::move(p));
    }
    if (parts.empty()) return single();
    if (static_cast<int>(parts.size()) > options.max_hulls) {
      parts.clear();
      parts.push_back(std::move(root));
    }
    // split the part with the largest hull excess until every part is convex enough
    while (static_cast<int>(parts.size()) < options.max_hulls) {
      int worst = -1;
      for (size_t i = 0; i < parts.size(); ++i) {
        const Part& p = parts[i];
        if (p.done || p.Concavity() < options.concavity_tolerance) continue;
        if (worst < 0 || p.Excess() > parts[worst].Excess()) worst = static_cast<int>(i);
      }
      if (worst < 0) break;
      Part& part = parts[worst];
      TriMesh halves[2];
      if (!CutInTwo(part, eps, halves)) {
        part.done = true;
        continue;
      }
      // each side's connected pieces become parts, budget allowing
      std::vector<TriMesh> pieces;
      for (TriMesh& h : halves) {
        std::vector<TriMesh> comps = Components(h);
        for (TriMesh& c : comps) pieces.push_back(std::move(c));
      }
      if (parts.size() - 1 + pieces.size() > static_cast<size_t>(options.max_hulls)) {
        pieces.clear();
        pieces.push_back(std::move(halves[0]));
        pieces.push_back(std::move(halves[1]));
      }
      parts.erase(parts.begin() + worst);
      for (TriMesh& p : pieces) parts.push_back(MakePart(std::move(p)));
    }
    for (const Part& p : parts) {
      std::vector<Eigen::Vector3d> h = ReduceHull(p.mesh.vertices, max_vertices);
      if (!h.empty()) hulls.push_back(std::move(h));
    }
    if (hulls.empty()) return single();
    return hulls;
  } catch (const std::exception&) {
    hulls.clear();
    return single();
  }
}

}  // namespace mechsearch
