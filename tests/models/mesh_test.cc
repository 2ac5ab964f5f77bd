// Mass properties, convex hulls and object files.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/base/io.h"
#include "mechsearch/models/mesh.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch {
namespace {

std::vector<Eigen::Vector3d> BoxCorners(double a, double b, double c,
                                        const Eigen::Vector3d& offset) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i)
    pts.push_back(offset + Eigen::Vector3d(i & 1 ? a : 0, i & 2 ? b : 0, i & 4 ? c : 0));
  return pts;
}

TEST(MassProperties, BoxMatchesClosedForm) {
  const double a = 0.1, b = 0.2, c = 0.05;
  MassProperties mp = ComputeMassProperties(ConvexHullMesh(BoxCorners(a, b, c, {1, 2, 3})));
  EXPECT_NEAR(mp.volume, a * b * c, 1e-12);
  EXPECT_TRUE(mp.centroid.isApprox(Eigen::Vector3d(1 + a / 2, 2 + b / 2, 3 + c / 2), 1e-9));
  const double m = a * b * c;
  EXPECT_NEAR(mp.inertia(0, 0), m * (b * b + c * c) / 12, 1e-12);
  EXPECT_NEAR(mp.inertia(1, 1), m * (a * a + c * c) / 12, 1e-12);
  EXPECT_NEAR(mp.inertia(2, 2), m * (a * a + b * b) / 12, 1e-12);
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-14);
}

TEST(MassProperties, TwoHalvesCombineToTheWhole) {
  MassProperties whole =
      ComputeMassProperties(ConvexHullMesh(BoxCorners(0.2, 0.1, 0.1, {0, 0, 0})));
  MassProperties left = ComputeMassProperties(ConvexHullMesh(BoxCorners(0.1, 0.1, 0.1, {0, 0, 0})));
  MassProperties right =
      ComputeMassProperties(ConvexHullMesh(BoxCorners(0.1, 0.1, 0.1, {0.1, 0, 0})));
  MassProperties sum = CombineMassProperties({left, right});
  EXPECT_NEAR(sum.volume, whole.volume, 1e-12);
  EXPECT_TRUE(sum.centroid.isApprox(whole.centroid, 1e-9));
  EXPECT_TRUE(sum.inertia.isApprox(whole.inertia, 1e-9));
}

TEST(ConvexHull, DegenerateInputGivesEmptyMesh) {
  EXPECT_TRUE(ConvexHullMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).empty());
  EXPECT_TRUE(ConvexHullMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}).empty());  // coplanar
}

TEST(ObjectFiles, SaveLoadRoundTrip) {
  auto dir = testing::TempDir("roundtrip");
  ObjectModel o = GenerateObject(0, 12);  // a mug: several parts
  SaveObject(dir, o);
  ObjectModel back = LoadObjectFile(dir / "objects" / (o.name + ".msgpack"));
  EXPECT_EQ(back.name, o.name);
  EXPECT_EQ(back.hulls.size(), o.hulls.size());
  EXPECT_EQ(back.visual.faces, o.visual.faces);
  EXPECT_EQ(back.mass, o.mass);
  // vertices are stored as float32
  for (size_t v = 0; v < o.visual.vertices.size(); ++v) {
    EXPECT_LT((back.visual.vertices[v] - o.visual.vertices[v]).norm(), 1e-7);
  }
}

TEST(ObjectFiles, CorruptFileNamesTheFile) {
  auto dir = testing::TempDir("corrupt");
  WriteFileAtomic(dir / "bad.msgpack", "not msgpack at all");
  try {
    LoadObjectFile(dir / "bad.msgpack");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.msgpack"), std::string::npos);
  }
}

TEST(ObjectSet, MissingFolderIsAClearError) {
  EXPECT_THROW(ObjectSet::Open("/nonexistent/set"), std::runtime_error);
}

TEST(AtomicWrite, UnwritableFolderThrowsAndLeavesNothing) {
  EXPECT_THROW(WriteFileAtomic("/nonexistent/dir/file.txt", "x"), std::runtime_error);
  auto dir = testing::TempDir("atomic");
  WriteFileAtomic(dir / "a.txt", "first");
  WriteFileAtomic(dir / "a.txt", "second");
  EXPECT_EQ(ReadFile(dir / "a.txt"), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);  // no temporaries left behind
}

}  // namespace
}  // namespace mechsearch
