#include "mechsearch/models/mesh_import.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "../support/mesh_files.h"
#include "../support/scratch_dir.h"
#include "../support/test_meshes.h"

#include "mechsearch/models/mesh.h"
#include "mechsearch/models/object_model.h"

namespace mechsearch {
namespace {

using testing::Box;
using testing::LShape;
using testing::Torus;
using testing::WriteBinaryStl;
using testing::WriteGltf;
using testing::WriteObj;
using testing::WriteOff;
using testing::WritePly;
using testing::WriteText;

namespace fs = std::filesystem;

// ---------------------------------------------------------------- shapes

TriMesh Cube(double side) { return Box(Eigen::Vector3d::Constant(side)); }

// closed cylinder along z, radius r, height h, n segments
TriMesh Cylinder(double r, double h, int n) {
  TriMesh m;
  for (int z = 0; z < 2; ++z) {
    for (int i = 0; i < n; ++i) {
      double a = 2.0 * std::numbers::pi * i / n;
      m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z * h);
    }
  }
  const int bottom = 2 * n, top = 2 * n + 1;
  m.vertices.emplace_back(0, 0, 0);
  m.vertices.emplace_back(0, 0, h);
  for (int i = 0; i < n; ++i) {
    int j = (i + 1) % n;
    m.faces.emplace_back(i, j, j + n);
    m.faces.emplace_back(i, j + n, i + n);
    m.faces.emplace_back(bottom, j, i);
    m.faces.emplace_back(top, i + n, j + n);
  }
  return m;
}

// ---------------------------------------------------------------- writers

// ---------------------------------------------------------------- fixture

class MeshImportTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::FreshScratchDir("mechsearch_import"); }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Path(const std::string& name) const { return dir_ / name; }

  ObjectModel Import(const fs::path& file, const ImportOptions& options = {}) {
    ObjectModel o = ImportMesh(file, options, report_);
    if (!report_.ok) std::printf("  %s: %s\n", file.filename().c_str(), report_.error.c_str());
    return o;
  }

  // imports a bad file: must fail with one line naming the reason
  void ExpectRejected(const fs::path& file, const std::string& word) {
    ObjectModel o = ImportMesh(file, ImportOptions{}, report_);
    std::printf("  %s: %s\n", file.filename().c_str(), report_.error.c_str());
    EXPECT_FALSE(report_.ok) << file;
    EXPECT_NE(report_.error.find(word), std::string::npos) << report_.error;
    EXPECT_EQ(report_.error.find('\n'), std::string::npos) << report_.error;
    EXPECT_TRUE(o.hulls.empty());
    EXPECT_EQ(report_.file, file.string());
  }

  fs::path dir_;
  ImportReport report_;
};

// common checks of a good import
void ExpectSane(const ObjectModel& o, const ImportReport& r, double volume, double tolerance) {
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.error.empty());
  EXPECT_EQ(o.family, "imported");
  EXPECT_FALSE(o.visual.empty());
  EXPECT_EQ(r.hull_count, static_cast<int>(o.hulls.size()));
  EXPECT_GE(r.hull_count, 1);
  EXPECT_NEAR(o.mesh_volume / volume, 1.0, tolerance);
  EXPECT_NEAR(r.hull_volume_ratio, 1.0, 0.15);
  EXPECT_NEAR(o.mass, 500.0 * o.hull_volume, 1e-9);
  EXPECT_DOUBLE_EQ(r.mass, o.mass);
  EXPECT_GT(o.inertia.trace(), 0.0);
  for (int k = 0; k < 3; ++k) EXPECT_GT(o.rgba[k], 0.0f);
  EXPECT_EQ(o.rgba[3], 1.0f);
  // centred at the centre of mass: hull vertices average near zero for these shapes
  Aabb box;
  for (const auto& h : o.hulls) {
    EXPECT_LE(h.size(), 32u);
    for (const Eigen::Vector3d& p : h) box.Extend(p);
  }
  EXPECT_LT(((box.min + box.max) / 2).norm(), 0.2 * box.Size().norm());
}

// ---------------------------------------------------------------- good meshes

TEST_F(MeshImportTest, ObjCube) {
  WriteObj(Path("cube.obj"), Cube(0.05));
  ObjectModel o = Import(Path("cube.obj"));
  ExpectSane(o, report_, 1.25e-4, 1e-6);
  EXPECT_EQ(o.name, "cube");
  EXPECT_EQ(o.source, Path("cube.obj").string());
  EXPECT_EQ(report_.hull_count, 1);
  EXPECT_FALSE(report_.repaired);
  EXPECT_FALSE(report_.cached);
  EXPECT_NEAR(o.mass, 0.0625, 1e-6);
  EXPECT_NEAR(o.LongestSide(), 0.05, 1e-9);
}

TEST_F(MeshImportTest, StlRing) {
  WriteBinaryStl(Path("ring.stl"), Torus(0.04, 0.01, 40, 24));
  ObjectModel o = Import(Path("ring.stl"));
  ExpectSane(o, report_, 2 * std::numbers::pi * std::numbers::pi * 0.04 * 0.01 * 0.01, 0.03);
  EXPECT_FALSE(report_.repaired);
  EXPECT_GE(report_.hull_count, 4);
  std::printf("  ring: %d hulls, ratio %.3f, mass %.4f kg, %.3f s\n", report_.hull_count,
              report_.hull_volume_ratio, report_.mass, report_.seconds);
}

TEST_F(MeshImportTest, PlyCylinderOffLShapeGltfBox) {
  WritePly(Path("can.ply"), Cylinder(0.03, 0.1, 32));
  ObjectModel can = Import(Path("can.ply"));
  ExpectSane(can, report_, std::numbers::pi * 0.03 * 0.03 * 0.1, 0.02);
  EXPECT_EQ(report_.hull_count, 1);

  WriteOff(Path("ell.off"), LShape(0.03, 0.02));
  ObjectModel ell = Import(Path("ell.off"));
  ExpectSane(ell, report_, 3 * 0.03 * 0.03 * 0.02, 1e-6);
  EXPECT_GE(report_.hull_count, 2);

  WriteGltf(Path("brick.gltf"), Box({0.08, 0.04, 0.02}, {0.5, 0.2, 0.1}));
  ObjectModel brick = Import(Path("brick.gltf"));
  ExpectSane(brick, report_, 0.08 * 0.04 * 0.02, 1e-4);
  EXPECT_EQ(report_.hull_count, 1);
}

TEST_F(MeshImportTest, UnitsAndScale) {
  WriteObj(Path("mm cube.obj"), Cube(50.0));
  ImportOptions options;
  options.units = LengthUnit::kMillimetre;
  ObjectModel o = Import(Path("mm cube.obj"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_EQ(o.name, "mm_cube");
  EXPECT_NEAR(o.LongestSide(), 0.05, 1e-9);
  EXPECT_NEAR(o.mass, 0.0625, 1e-6);
  options.units = LengthUnit::kCentimetre;
  options.scale = 0.2;
  o = Import(Path("mm cube.obj"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_NEAR(o.LongestSide(), 0.1, 1e-9);
}

// a fitted size sets the longest side whatever the file's units, keeps the shape, and is a
// new object (name suffix, colour); a mesh 3 m long fits where as is it is absurd
TEST_F(MeshImportTest, FittedSizeAndNameSuffix) {
  WriteOff(Path("ell.off"), LShape(1.0, 0.6));  // 3 m long in metres
  ImportOptions options;
  ImportMesh(Path("ell.off"), options, report_);
  EXPECT_FALSE(report_.ok);
  EXPECT_NE(report_.error.find("absurd size"), std::string::npos);
  options.fit_longest = 0.12;
  options.name_suffix = "_v0";
  const ObjectModel small = Import(Path("ell.off"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_EQ(small.name, "ell_v0");
  EXPECT_NEAR(small.LongestSide(), 0.12, 1e-9);
  options.fit_longest = 0.2;
  options.name_suffix = "_v1";
  const ObjectModel big = Import(Path("ell.off"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_NEAR(big.LongestSide(), 0.2, 1e-9);
  // the same shape: volume with the cube of the scale, mass with it
  EXPECT_NEAR(big.mesh_volume / small.mesh_volume, std::pow(0.2 / 0.12, 3), 1e-6);
  EXPECT_NE(big.rgba, small.rgba);
  options.fit_longest = std::numeric_limits<double>::quiet_NaN();
  ImportMesh(Path("ell.off"), options, report_);
  EXPECT_FALSE(report_.ok);
  EXPECT_NE(report_.error.find("fitted size"), std::string::npos);
}

TEST_F(MeshImportTest, LargeMeshIsSimplified) {
  WriteBinaryStl(Path("fine_ring.stl"), Torus(0.04, 0.012, 120, 60));  // 14400 triangles
  ObjectModel o = Import(Path("fine_ring.stl"));
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_LE(o.visual.faces.size(), 2200u);
  EXPECT_GE(report_.hull_count, 4);
  EXPECT_NEAR(report_.hull_volume_ratio, 1.0, 0.15);
  std::printf("  fine ring: %zu visual faces, %d hulls, %.3f s\n", o.visual.faces.size(),
              report_.hull_count, report_.seconds);
}

// ---------------------------------------------------------------- repair

TEST_F(MeshImportTest, OpenMeshIsRepaired) {
  // a box with its lid missing: the hole is filled
  TriMesh box = Cube(0.05);
  box.faces.resize(box.faces.size() - 2);
  WriteObj(Path("open_box.obj"), box);
  ObjectModel o = Import(Path("open_box.obj"));
  ExpectSane(o, report_, 1.25e-4, 0.01);
  EXPECT_TRUE(report_.repaired);

  // a ring with a few triangles missing and a stray sliver of soup
  TriMesh ring = Torus(0.04, 0.01, 40, 24);
  ring.faces.erase(ring.faces.begin() + 100, ring.faces.begin() + 103);
  WriteBinaryStl(Path("broken_ring.stl"), ring);
  o = Import(Path("broken_ring.stl"));
  ExpectSane(o, report_, 2 * std::numbers::pi * std::numbers::pi * 0.04 * 0.01 * 0.01, 0.1);
  EXPECT_TRUE(report_.repaired);

  // two overlapping boxes (closed but self-intersecting): wrapped into one solid
  WriteObj(Path("overlap.obj"),
           ConcatenateMeshes({Cube(0.04), Box(Eigen::Vector3d::Constant(0.04),
                                              Eigen::Vector3d::Constant(0.02))}));
  o = Import(Path("overlap.obj"));
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_TRUE(report_.repaired);
  EXPECT_NEAR(o.mesh_volume / (2 * 6.4e-5 - 8e-6), 1.0, 0.1);
}

// ---------------------------------------------------------------- bad meshes

TEST_F(MeshImportTest, MissingFile) { ExpectRejected(Path("nope.obj"), "not found"); }

TEST_F(MeshImportTest, EmptyFile) {
  WriteText(Path("empty.stl"), "");
  ExpectRejected(Path("empty.stl"), "empty");
}

TEST_F(MeshImportTest, GarbageText) {
  WriteText(Path("garbage.obj"), "this is not a mesh\n%%%% 12 x y z\nf a b c\n");
  ExpectRejected(Path("garbage.obj"), "unreadable");
  WriteText(Path("garbage.ply"), "ply\nthis is not a header\n\x01\x02\x03");
  ExpectRejected(Path("garbage.ply"), "unreadable");
  WriteText(Path("noise.xyzzy"), std::string(300, '\x07'));
  ExpectRejected(Path("noise.xyzzy"), "unreadable");
}

TEST_F(MeshImportTest, NanVertex) {
  TriMesh cube = Cube(0.05);
  cube.vertices[3].x() = std::nan("");
  WriteBinaryStl(Path("nan.stl"), cube);
  ExpectRejected(Path("nan.stl"), "NaN");
  WriteObj(Path("nan.obj"), cube);
  ExpectRejected(Path("nan.obj"), "NaN");
  // (assimp's PLY reader turns a "nan" token into a number: nothing to see there)
}

TEST_F(MeshImportTest, DegenerateFaces) {
  // every triangle has collinear corners
  WriteText(Path("needles.obj"),
            "v 0 0 0\nv 0.01 0 0\nv 0.02 0 0\nv 0 0.01 0\nv 0 0.02 0\n"
            "f 1 2 3\nf 1 4 5\nf 3 2 1\n");
  ExpectRejected(Path("needles.obj"), "degenerate");
  // triangles with area, all in one plane
  WriteText(Path("sheet.obj"),
            "v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\nf 1 2 3\nf 1 3 4\n");
  ExpectRejected(Path("sheet.obj"), "flat");
}

TEST_F(MeshImportTest, AbsurdSize) {
  WriteObj(Path("house.obj"), Cube(50.0));
  ExpectRejected(Path("house.obj"), "absurd size");
  WriteObj(Path("dust.obj"), Cube(1e-4));
  ExpectRejected(Path("dust.obj"), "absurd size");
}

TEST_F(MeshImportTest, BatchGoesOnPastBadFiles) {
  WriteObj(Path("a_cube.obj"), Cube(0.04));
  WriteText(Path("b_empty.obj"), "");
  WriteOff(Path("c_ell.off"), LShape(0.02, 0.02));
  WriteObj(Path("d_huge.obj"), Cube(50.0));
  WritePly(Path("e_can.ply"), Cylinder(0.02, 0.05, 24));
  std::vector<fs::path> files = {Path("a_cube.obj"),  Path("b_empty.obj"), Path("c_ell.off"),
                                 Path("missing.stl"), Path("d_huge.obj"),  Path("e_can.ply")};
  int ok = 0, bad = 0;
  for (const fs::path& f : files) {
    ImportReport r;
    ObjectModel o = ImportMesh(f, ImportOptions{}, r);
    if (r.ok) {
      ++ok;
      EXPECT_FALSE(o.hulls.empty());
    } else {
      ++bad;
      EXPECT_FALSE(r.error.empty());
      std::printf("  %s: %s\n", f.filename().c_str(), r.error.c_str());
    }
  }
  EXPECT_EQ(ok, 3);
  EXPECT_EQ(bad, 3);
}

TEST_F(MeshImportTest, BadOptions) {
  WriteObj(Path("cube.obj"), Cube(0.05));
  ImportOptions options;
  options.scale = 0.0;
  ImportMesh(Path("cube.obj"), options, report_);
  EXPECT_FALSE(report_.ok);
  EXPECT_NE(report_.error.find("scale"), std::string::npos);
  options = {};
  options.density = -1;
  ImportMesh(Path("cube.obj"), options, report_);
  EXPECT_NE(report_.error.find("density"), std::string::npos);
}

// ---------------------------------------------------------------- cache

TEST_F(MeshImportTest, CacheHit) {
  WriteBinaryStl(Path("ring.stl"), Torus(0.04, 0.01, 40, 24));
  ImportOptions options;
  options.cache_dir = Path("cache");
  ObjectModel first = Import(Path("ring.stl"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_FALSE(report_.cached);
  const ImportReport miss = report_;

  ObjectModel second = Import(Path("ring.stl"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_TRUE(report_.cached);
  EXPECT_EQ(report_.hull_count, miss.hull_count);
  EXPECT_EQ(second.hulls.size(), first.hulls.size());
  EXPECT_NEAR(report_.mass, miss.mass, 1e-6 * miss.mass);
  EXPECT_NEAR(report_.hull_volume_ratio, miss.hull_volume_ratio, 1e-6);
  EXPECT_EQ(report_.repaired, miss.repaired);
  EXPECT_EQ(second.name, first.name);
  EXPECT_EQ(second.rgba, first.rgba);
  std::printf("  miss %.3f s, hit %.4f s\n", miss.seconds, report_.seconds);

  // another option is another key
  options.density = 800.0;
  Import(Path("ring.stl"), options);
  ASSERT_TRUE(report_.ok);
  EXPECT_FALSE(report_.cached);
  EXPECT_NEAR(report_.mass, miss.mass * 800.0 / 500.0, 1e-6 * miss.mass);

  // a corrupt entry is rebuilt
  for (const auto& entry : fs::recursive_directory_iterator(Path("cache"))) {
    if (entry.path().extension() == ".msgpack") WriteText(entry.path(), "garbage");
  }
  Import(Path("ring.stl"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_FALSE(report_.cached);
  Import(Path("ring.stl"), options);
  EXPECT_TRUE(report_.cached);
}

TEST_F(MeshImportTest, CacheKeepsRepairFlag) {
  TriMesh box = Cube(0.05);
  box.faces.pop_back();
  WriteObj(Path("open.obj"), box);
  ImportOptions options;
  options.cache_dir = Path("cache");
  Import(Path("open.obj"), options);
  ASSERT_TRUE(report_.ok) << report_.error;
  EXPECT_TRUE(report_.repaired);
  Import(Path("open.obj"), options);
  EXPECT_TRUE(report_.cached);
  EXPECT_TRUE(report_.repaired);
}

}  // namespace
}  // namespace mechsearch
