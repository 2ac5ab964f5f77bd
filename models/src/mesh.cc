#include "mechsearch/models/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include <Eigen/Geometry>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include "mechsearch/base/random.h"

namespace mechsearch {

MassProperties ComputeMassProperties(const TriMesh& mesh) {
  // integrate 1, x, y, z, x^2, ... over the solid with signed tetrahedra from the origin
  double vol = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of r r^T
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    double v6 = a.dot(b.cross(c));  // six times the signed tetra volume
    vol += v6 / 6.0;
    first += v6 / 24.0 * (a + b + c);
    // covariance of a tetra with one vertex at the origin
    Eigen::Matrix3d s = a * a.transpose() + b * b.transpose() + c * c.transpose();
    Eigen::Vector3d t = a + b + c;
    second += v6 / 120.0 * (s + t * t.transpose());
  }
  MassProperties mp;
  mp.volume = vol;
  if (std::abs(vol) < 1e-18) return mp;
  mp.centroid = first / vol;
  // covariance about the centroid, then inertia = trace(C) I - C
  Eigen::Matrix3d cov = second - vol * mp.centroid * mp.centroid.transpose();
  mp.inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  return mp;
}

MassProperties CombineMassProperties(const std::vector<MassProperties>& parts) {
  MassProperties total;
  for (const MassProperties& p : parts) {
    total.volume += p.volume;
    total.centroid += p.volume * p.centroid;
  }
  if (total.volume <= 0.0) return total;
  total.centroid /= total.volume;
  // parallel-axis theorem for each part
  for (const MassProperties& p : parts) {
    Eigen::Vector3d d = p.centroid - total.centroid;
    total.inertia +=
        p.inertia + p.volume * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

Aabb BoundsOf(const std::vector<Eigen::Vector3d>& points) {
  Aabb box;
  for (const Eigen::Vector3d& p : points) box.Extend(p);
  return box;
}

TriMesh ConvexHullMesh(const std::vector<Eigen::Vector3d>& points) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  using Mesh = CGAL::Surface_mesh<Point>;
  TriMesh out;
  if (points.size() < 4) return out;
  // a tiny deterministic jitter puts symmetric inputs (boxes, revolved profiles) in
  // general position, so the hull's triangles are unique and the same on every run
  const double scale = std::max(BoundsOf(points).Size().norm(), 1e-9) * 1e-9;
  std::vector<Point> pts;
  std::map<std::tuple<double, double, double>, int> index_of;
  pts.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    Rng rng(DeriveSeed(0x6a177e5, i));
    const Eigen::Vector3d q =
        points[i] +
        scale * Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    if (index_of.emplace(std::make_tuple(q.x(), q.y(), q.z()), static_cast<int>(i)).second)
      pts.emplace_back(q.x(), q.y(), q.z());
  }
  Mesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  if (hull.number_of_faces() < 4) return out;
  // faces in terms of the caller's point indices
  std::vector<std::array<int, 3>> faces;
  for (Mesh::Face_index f : hull.faces()) {
    std::array<int, 3> tri{};
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const Point& p = hull.point(v);
      if (k < 3) tri[static_cast<size_t>(k)] = index_of.at(std::make_tuple(p.x(), p.y(), p.z()));
      ++k;
    }
    if (k != 3) continue;
    // rotate so the smallest index leads (keeps the winding)
    std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
    faces.push_back(tri);
  }
  // canonical order: vertices by input index, faces sorted
  std::vector<int> used;
  for (const auto& f : faces) used.insert(used.end(), f.begin(), f.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::map<int, int> remap;
  for (int i : used) {
    remap[i] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(points[static_cast<size_t>(i)]);
  }
  for (auto& f : faces) {
    for (int& i : f) i = remap.at(i);
  }
  std::sort(faces.begin(), faces.end());
  for (const auto& f : faces) out.faces.emplace_back(f[0], f[1], f[2]);
  // flat or collinear input: the jitter made a sliver, not a solid
  const double diagonal = BoundsOf(points).Size().norm();
  if (ComputeMassProperties(out).volume <= 1e-9 * diagonal * diagonal * diagonal) return TriMesh();
  return out;
}

TriMesh ConcatenateMeshes(const std::vector<TriMesh>& meshes) {
  TriMesh out;
  for (const TriMesh& m : meshes) {
    int base = static_cast<int>(out.vertices.size());
    out.vertices.insert(out.vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const Eigen::Vector3i& f : m.faces)
      out.faces.push_back(f + Eigen::Vector3i::Constant(base));
  }
  return out;
}

bool AllFinite(const TriMesh& mesh) {
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) return false;
  }
  return true;
}

}  // namespace mechsearch
