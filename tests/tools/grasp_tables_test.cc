// The grasp tables of an object set: coverage over the set and per family, the same for any
// worker count, and the JSON keys the command has always written.
#include "mechsearch/evaluation/grasp_tables.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/mujoco_test.h"

namespace mechsearch {
namespace {

class GraspTablesTest : public testing::MujocoTest {};

TEST_F(GraspTablesTest, SharesOverTheSetAndItsFamiliesForAnyWorkerCount) {
  const ObjectSet& set = testing::SmallObjectSet();
  GraspTablesConfig config;
  config.workers = 1;
  int calls = 0;
  config.progress = [&](int done, int total) {
    ++calls;
    EXPECT_LE(done, total);
  };
  const GraspTablesResult one = RunGraspTables(set, config);
  config.workers = 2;
  config.progress = nullptr;
  const GraspTablesResult two = RunGraspTables(set, config);
  EXPECT_GT(calls, 0);
  ASSERT_EQ(one.objects, static_cast<int>(set.size()));
  // every share is a fraction, the stricter threshold never above the looser
  const GraspShares& all = one.all;
  EXPECT_GE(all.jaw_015, all.jaw_03);
  EXPECT_GE(all.suction_015, all.suction_03);
  EXPECT_LE(all.suction_015, 1.0);
  EXPECT_GE(all.jaw_03, 0.0);
  // the families partition the set, and their shares weigh up to the set's
  int objects = 0;
  double jaw = 0;
  for (const auto& [family, s] : one.by_family) {
    objects += s.objects;
    jaw += s.jaw_015 * s.objects;
  }
  EXPECT_EQ(objects, one.objects);
  EXPECT_NEAR(jaw / objects, one.all.jaw_015, 1e-12);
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
}

}  // namespace
}  // namespace mechsearch
