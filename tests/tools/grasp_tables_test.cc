// The grasp tables of an object set: coverage over the set and per family, the same for any
// worker count, and the JSON keys the command has always written.
#include "mechsearch/evaluation/grasp_tables.h"

#include <filesystem>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/mujoco_test.h"
#include "../support/scratch_dir.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

class GraspTablesTest : public testing::MujocoTest {};

TEST_F(GraspTablesTest, SharesOverTheSetAndItsFamiliesForAnyWorkerCount) {
  // a copy of the small set without its table cache, so that each run computes the tables
  const fs::path dir = testing::FreshScratchDir("grasp_tables");
  fs::copy(testing::SmallObjectSet().dir(), dir / "set", fs::copy_options::recursive);
  fs::remove_all(dir / "set" / "grasps");
  const ObjectSet set = ObjectSet::Open(dir / "set");
  GraspTablesConfig config;
  config.workers = 1;
  int calls = 0;
  config.progress = [&](int done, int total) {
    ++calls;
    EXPECT_LE(done, total);
  };
  const GraspTablesResult one = RunGraspTables(set, config);
  fs::remove_all(dir / "set" / "grasps");
  config.workers = 2;
  config.progress = nullptr;
  const GraspTablesResult two = RunGraspTables(set, config);
  EXPECT_GT(calls, 0);
  ASSERT_EQ(one.objects, static_cast<int>(set.size()));
  // the shares are the counts of the tables themselves
  int jaw = 0, suction = 0;
  for (size_t i = 0; i < set.size(); ++i) {
    const GraspTable t = LoadOrComputeGraspTable(set, i, config.options);
    jaw += !t.jaw.empty() && t.jaw.front().quality >= 0.15;
    suction += !t.suction.empty() && t.suction.front().quality >= 0.3;
  }
  EXPECT_NEAR(one.all.jaw_015, static_cast<double>(jaw) / set.size(), 1e-12);
  EXPECT_NEAR(one.all.suction_03, static_cast<double>(suction) / set.size(), 1e-12);
  EXPECT_GE(one.all.jaw_015, one.all.jaw_03);
  EXPECT_GE(one.all.suction_015, one.all.suction_03);
  // the families partition the set, and their shares weigh up to the set's
  int objects = 0;
  double jaw_weighted = 0;
  for (const auto& [family, s] : one.by_family) {
    objects += s.objects;
    jaw_weighted += s.jaw_015 * s.objects;
  }
  EXPECT_EQ(objects, one.objects);
  EXPECT_NEAR(jaw_weighted / objects, one.all.jaw_015, 1e-12);
  // the figures do not depend on the workers (only the timings do)
  auto figures = [](const GraspTablesResult& r) {
    nlohmann::json j = GraspTablesJson(r);
    j.erase("wall_s");
    j.erase("median_s_per_object");
    return j;
  };
  EXPECT_EQ(figures(one), figures(two));
  const nlohmann::json j = GraspTablesJson(one);
  for (const char* key : {"objects", "jaw_share_at_0.15", "jaw_share_at_0.3",
                          "suction_share_at_0.15", "suction_share_at_0.3", "by_family"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NE(GraspTablesText(one).find("grasp tables"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mechsearch
