// Contracts of the built-in object set: deterministic, varied, household-sized, physical.
#include <set>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "../support/mujoco_test.h"
#include "mechsearch/base/io.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch {
namespace {

TEST(Procedural, SameSeedSameObjectBitForBit) {
  for (int i = 0; i < 26; ++i) {
    ObjectModel a = GenerateObject(7, i), b = GenerateObject(7, i);
    ASSERT_EQ(a.visual.vertices.size(), b.visual.vertices.size());
    for (size_t v = 0; v < a.visual.vertices.size(); ++v)
      EXPECT_EQ(a.visual.vertices[v], b.visual.vertices[v]);
    EXPECT_EQ(a.mass, b.mass);
    EXPECT_EQ(a.inertia, b.inertia);
  }
}

TEST(Procedural, DifferentSeedsDifferentObjects) {
  EXPECT_NE(GenerateObject(1, 0).mass, GenerateObject(2, 0).mass);
}

TEST(Procedural, SetFilesIdenticalForOneAndTwoWorkers) {
  auto one = testing::TempDir("gen1"), two = testing::TempDir("gen2");
  GenerateObjectSet(one, 40, 3, 1);
  GenerateObjectSet(two, 40, 3, 2);
  for (const auto& entry : std::filesystem::directory_iterator(one / "objects")) {
    EXPECT_EQ(ReadFile(entry.path()), ReadFile(two / "objects" / entry.path().filename()))
        << entry.path();
  }
  EXPECT_EQ(ReadFile(one / "objects.json"), ReadFile(two / "objects.json"));
}

TEST(Procedural, AtLeastEightFamiliesWithNonConvexOnes) {
  const auto& families = ProceduralFamilies();
  EXPECT_GE(families.size(), 8u);
  // non-convex families are built from several convex parts
  std::set<std::string> multi_part;
  for (int i = 0; i < static_cast<int>(families.size()); ++i) {
    ObjectModel o = GenerateObject(0, i);
    EXPECT_EQ(o.family, families[static_cast<size_t>(i)]);
    if (o.hulls.size() > 1) multi_part.insert(o.family);
  }
  for (const char* f : {"l_shape", "t_shape", "cross", "ring", "cup", "bowl", "mug"}) {
    EXPECT_TRUE(multi_part.count(f)) << f << " should have several convex parts";
  }
}

TEST(Procedural, HouseholdSizesPositiveMassValidInertia) {
  for (int i = 0; i < 260; ++i) {
    ObjectModel o = GenerateObject(0, i);
    SCOPED_TRACE(o.name);
    EXPECT_GE(o.LongestSide(), 0.03);
    EXPECT_LE(o.LongestSide(), 0.20);
    EXPECT_GT(o.mass, 0.0);
    EXPECT_NEAR(o.mass, o.density * o.hull_volume, 1e-12);
    // symmetric positive definite, obeying the triangle inequality of principal moments
    EXPECT_TRUE(o.inertia.isApprox(o.inertia.transpose(), 1e-12));
    Eigen::Vector3d p = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(o.inertia).eigenvalues();
    EXPECT_GT(p.minCoeff(), 0.0);
    EXPECT_LE(p.maxCoeff(), p.sum() - p.maxCoeff() + 1e-15);
    // recentred: the centre of mass is the origin
    std::vector<MassProperties> parts;
    for (const auto& h : o.hulls) parts.push_back(ComputeMassProperties(ConvexHullMesh(h)));
    EXPECT_LT(CombineMassProperties(parts).centroid.norm(), 1e-9);
  }
}

TEST(Procedural, ColoursTellObjectsApart) {
  std::set<std::tuple<int, int, int>> colours;
  for (int i = 0; i < 100; ++i) {
    Eigen::Vector4f c = GenerateObject(0, i).rgba;
    colours.insert(
        {static_cast<int>(c[0] * 255), static_cast<int>(c[1] * 255), static_cast<int>(c[2] * 255)});
  }
  EXPECT_GE(colours.size(), 95u);
}

}  // namespace
}  // namespace mechsearch
