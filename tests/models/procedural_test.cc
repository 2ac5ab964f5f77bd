// Contracts of the built-in object set: deterministic, varied, household-sized, physical.
#include <cmath>
#include <map>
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

TEST(Procedural, HouseholdFamiliesWithNonConvexOnes) {
  const auto& families = ProceduralFamilies();
  EXPECT_GE(families.size(), 20u);
  // non-convex families are built from several convex parts
  std::set<std::string> multi_part;
  for (int i = 0; i < 100; ++i) {
    ObjectModel o = GenerateObject(0, i);
    EXPECT_EQ(o.family, ProceduralFamilyOf(i));
    if (o.hulls.size() > 1) multi_part.insert(o.family);
  }
  for (const char* f : {"l_shape", "t_shape", "cross", "ring", "cup", "bowl", "mug", "plate",
                        "bottle", "blister", "tool", "rock"}) {
    EXPECT_TRUE(multi_part.count(f)) << f << " should have several convex parts";
  }
}

TEST(Procedural, EveryHundredObjectsHoldEachFamilyInItsShare) {
  double total = 0;
  for (const FamilyShare& s : ProceduralFamilyShares()) total += s.share;
  EXPECT_NEAR(total, 1.0, 1e-12);
  for (int block : {0, 7}) {
    std::map<std::string, int> count;
    for (int i = 0; i < 100; ++i) ++count[ProceduralFamilyOf(block * 100 + i)];
    for (const FamilyShare& s : ProceduralFamilyShares()) {
      EXPECT_EQ(count[s.family], static_cast<int>(std::lround(100 * s.share))) << s.family;
    }
  }
  // spread out: no family fills more than three slots in a row
  int run = 1;
  for (int i = 1; i < 100; ++i) {
    run = ProceduralFamilyOf(i) == ProceduralFamilyOf(i - 1) ? run + 1 : 1;
    EXPECT_LE(run, 3) << "at " << i;
  }
}

TEST(Procedural, NarrowestWidthOfATurnedSlabIsItsThickness) {
  ObjectModel slab;
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.2).normalized();
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.push_back(
        q * Eigen::Vector3d(i & 1 ? 0.09 : -0.09, i & 2 ? 0.06 : -0.06, i & 4 ? 0.006 : -0.006));
  }
  slab.hulls = {corners};
  EXPECT_NEAR(slab.NarrowestWidth(), 0.012, 1e-9);
  // two parts: the width is over both
  slab.hulls.push_back({Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.01, 0, 0.05),
                        Eigen::Vector3d(0, 0.01, 0.05), Eigen::Vector3d(0, 0, 0.06)});
  EXPECT_GT(slab.NarrowestWidth(), 0.012 + 1e-6);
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

TEST(CapMass, LightensOnlyWhatIsHeavierAndKeepsTheMassDistribution) {
  // the heaviest of the first 260 objects, lightened to a fifth of its mass
  ObjectModel heavy = GenerateObject(0, 0);
  for (int i = 1; i < 260; ++i) {
    ObjectModel o = GenerateObject(0, i);
    if (o.mass > heavy.mass) heavy = o;
  }
  const ObjectModel before = heavy;
  const double cap = before.mass / 5;
  ASSERT_TRUE(CapMass(heavy, cap));
  EXPECT_EQ(heavy.mass, cap);
  EXPECT_NEAR(heavy.density, before.density / 5, 1e-9 * before.density);
  EXPECT_NEAR(heavy.mass, heavy.density * heavy.hull_volume, 1e-12);
  // the same inertia per kilogram: the same radii of gyration, the same centre
  EXPECT_TRUE((heavy.inertia * 5).isApprox(before.inertia, 1e-12));
  EXPECT_EQ(heavy.hulls, before.hulls);
  // at or under the cap, or with no cap, nothing changes
  ObjectModel same = before;
  EXPECT_FALSE(CapMass(same, before.mass));
  EXPECT_FALSE(CapMass(same, 0.0));
  EXPECT_EQ(same.mass, before.mass);
  EXPECT_EQ(same.inertia, before.inertia);
  EXPECT_THROW(CapMass(same, std::nan("")), std::invalid_argument);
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
