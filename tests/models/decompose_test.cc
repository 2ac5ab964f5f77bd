#include "mechsearch/models/decompose.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "../support/test_meshes.h"

#include "mechsearch/models/mesh.h"
#include "mechsearch/models/object_model.h"

namespace mechsearch {
namespace {

using testing::LShape;
using testing::Torus;

// closed, outward box [0,sx] x [0,sy] x [0,sz]
TriMesh Box(double sx, double sy, double sz) {
  return testing::Box({sx, sy, sz}, {sx / 2, sy / 2, sz / 2});
}

double HullsVolume(const std::vector<std::vector<Eigen::Vector3d>>& hulls) {
  double v = 0.0;
  for (const auto& h : hulls) v += ComputeMassProperties(ConvexHullMesh(h)).volume;
  return v;
}

// times are printed, never asserted: a shared machine makes timed tests flaky, and the
// figures belong to benchmarks

struct Decomposed {
  std::vector<std::vector<Eigen::Vector3d>> hulls;
  double ratio = 0.0;
  double seconds = 0.0;
};

Decomposed Decompose(const TriMesh& mesh, const DecomposeOptions& options, const char* label) {
  auto t0 = std::chrono::steady_clock::now();
  Decomposed d;
  d.hulls = DecomposeConvex(mesh, options);
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  d.ratio = HullsVolume(d.hulls) / ComputeMassProperties(mesh).volume;
  std::printf("%s: %zu hulls, hull/mesh volume %.3f, %.3f s\n", label, d.hulls.size(), d.ratio,
              d.seconds);
  return d;
}

TEST(IsClosedSolidTest, AcceptsSolidsAndRejectsOthers) {
  EXPECT_TRUE(IsClosedSolid(Box(1, 2, 3)));
  EXPECT_TRUE(IsClosedSolid(Torus(0.04, 0.01, 24, 12)));
  EXPECT_TRUE(IsClosedSolid(LShape(0.05, 0.02)));
  // open: one face missing
  TriMesh open = Box(1, 1, 1);
  open.faces.pop_back();
  EXPECT_FALSE(IsClosedSolid(open));
  // inside out
  TriMesh flipped = Box(1, 1, 1);
  for (Eigen::Vector3i& f : flipped.faces) std::swap(f[1], f[2]);
  EXPECT_FALSE(IsClosedSolid(flipped));
  // inconsistently oriented
  TriMesh mixed = Box(1, 1, 1);
  std::swap(mixed.faces[0][1], mixed.faces[0][2]);
  EXPECT_FALSE(IsClosedSolid(mixed));
  // two boxes overlapping: closed but self-intersecting
  TriMesh a = Box(1, 1, 1), b = Box(1, 1, 1);
  for (Eigen::Vector3d& v : b.vertices) v += Eigen::Vector3d(0.5, 0.5, 0.5);
  EXPECT_FALSE(IsClosedSolid(ConcatenateMeshes({a, b})));
  EXPECT_FALSE(IsClosedSolid(TriMesh{}));
}

TEST(AlphaWrapTest, ClosesAnOpenMesh) {
  TriMesh ring = Torus(0.04, 0.01, 50, 50);  // 5000 triangles
  // punch a hole smaller than alpha: drop two quads
  TriMesh open = ring;
  open.faces.erase(open.faces.begin() + 200, open.faces.begin() + 204);
  ASSERT_FALSE(IsClosedSolid(open));
  auto t0 = std::chrono::steady_clock::now();
  TriMesh wrap = AlphaWrap(open, 1.0 / 50, 1.0 / 600);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("alpha wrap of %zu triangles: %zu faces, %.3f s\n", open.faces.size(),
              wrap.faces.size(), s);
  ASSERT_FALSE(wrap.empty());
  EXPECT_TRUE(IsClosedSolid(wrap));
  double v = ComputeMassProperties(wrap).volume;
  double v0 = ComputeMassProperties(ring).volume;
  EXPECT_NEAR(v / v0, 1.0, 0.15);
}

TEST(SimplifyTest, ReducesAndStaysClosed) {
  TriMesh ring = Torus(0.04, 0.01, 80, 40);  // 6400 triangles
  TriMesh simple = Simplify(ring, 1000);
  EXPECT_LE(simple.faces.size(), 1100u);
  EXPECT_GE(simple.faces.size(), 500u);
  EXPECT_TRUE(IsClosedSolid(simple));
  EXPECT_NEAR(ComputeMassProperties(simple).volume / ComputeMassProperties(ring).volume, 1.0, 0.05);
  // already small: unchanged
  EXPECT_EQ(Simplify(Box(1, 1, 1), 1000).faces.size(), 12u);
}

TEST(DecomposeConvexTest, BoxIsOneHull) {
  Decomposed d = Decompose(Box(0.1, 0.05, 0.02), DecomposeOptions{}, "box");
  ASSERT_EQ(d.hulls.size(), 1u);
  EXPECT_NEAR(d.ratio, 1.0, 1e-6);
  EXPECT_EQ(d.hulls[0].size(), 8u);
}

TEST(DecomposeConvexTest, LShapeIsSeveralHulls) {
  Decomposed d = Decompose(LShape(0.05, 0.02), DecomposeOptions{}, "L shape");
  EXPECT_GE(d.hulls.size(), 2u);
  EXPECT_NEAR(d.ratio, 1.0, 0.15);
}

TEST(DecomposeConvexTest, RingIsSeveralHulls) {
  TriMesh ring = Torus(0.04, 0.01, 40, 25);  // 2000 triangles
  DecomposeOptions options;
  Decomposed d = Decompose(ring, options, "ring");
  EXPECT_GE(d.hulls.size(), 4u);
  EXPECT_LE(d.hulls.size(), static_cast<size_t>(options.max_hulls));
  EXPECT_NEAR(d.ratio, 1.0, 0.15);
  for (const auto& h : d.hulls) {
    EXPECT_GE(h.size(), 4u);
    EXPECT_LE(h.size(), static_cast<size_t>(options.max_hull_vertices));
  }
}

TEST(DecomposeConvexTest, RespectsBudgets) {
  TriMesh ring = Torus(0.04, 0.01, 40, 25);
  DecomposeOptions options;
  options.max_hulls = 5;
  options.max_hull_vertices = 12;
  Decomposed d = Decompose(ring, options, "ring, 5 hulls of 12 vertices");
  EXPECT_GE(d.hulls.size(), 2u);
  EXPECT_LE(d.hulls.size(), 5u);
  for (const auto& h : d.hulls) EXPECT_LE(h.size(), 12u);
  // one hull allowed: the convex hull
  options.max_hulls = 1;
  EXPECT_EQ(DecomposeConvex(ring, options).size(), 1u);
}

TEST(DecomposeConvexTest, WrappedSoupDecomposes) {
  // an open ring, repaired then decomposed, as the importer does
  TriMesh open = Torus(0.04, 0.01, 40, 25);
  open.faces.resize(open.faces.size() - 2);
  TriMesh solid = AlphaWrap(open, 1.0 / 50, 1.0 / 600);
  ASSERT_TRUE(IsClosedSolid(solid));
  Decomposed d = Decompose(Simplify(solid, 2000), DecomposeOptions{}, "wrapped ring");
  EXPECT_GE(d.hulls.size(), 4u);
  EXPECT_NEAR(d.ratio, 1.0, 0.15);
}

TEST(DecomposeConvexTest, BadInputGivesNoCrash) {
  EXPECT_TRUE(DecomposeConvex(TriMesh{}, DecomposeOptions{}).empty());
  // an open mesh falls back to its single hull
  TriMesh open = Box(1, 1, 1);
  open.faces.pop_back();
  EXPECT_EQ(DecomposeConvex(open, DecomposeOptions{}).size(), 1u);
}

}  // namespace
}  // namespace mechsearch
