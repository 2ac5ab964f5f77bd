// run.json: what the study writes reads back field for field; the layouts older code wrote
// read as today's terms; a newer format, a bad value or a missing file is refused, naming it.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/base/io.h"
#include "mechsearch/study/run_manifest.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

// the message of what f throws as std::invalid_argument; empty when it throws nothing
template <class F>
std::string Refusal(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// the study fields every layout has
nlohmann::json StudyFields() {
  return {{"policies", {"random", "largest-first"}},
          {"sizes", {10, 15}},
          {"heaps", 40},
          {"shard", {{"index", 1}, {"count", 4}}}};
}

TEST(RunManifest, WhatTheStudyWritesReadsBackFieldForField) {
  BenchConfig c;
  c.policies = {"largest-first", "random"};
  c.sizes = {4, 5};
  c.heaps = 3;
  c.shard_index = 1;
  c.shard_count = 2;
  c.trial.simulator = SimulatorMode::kSeed;
  c.trial.search.t_thresh = 0.25;
  c.code_version = "0.0.0+test";
  const nlohmann::json written = BenchManifest(c, testing::SmallObjectSet());
  const auto dir = testing::TempDir("run_manifest_roundtrip");
  WriteRunManifest(dir, written);
  const RunManifest m = ReadRunManifest(dir);
  EXPECT_EQ(m.recorded, written);
  EXPECT_EQ(m.recorded.at("format"), kStudyFormat);
  EXPECT_EQ(m.policies, c.policies);
  EXPECT_EQ(m.sizes, c.sizes);
  EXPECT_EQ(m.heaps, 3);
  EXPECT_EQ(m.shard_index, 1);
  EXPECT_EQ(m.shard_count, 2);
  EXPECT_EQ(m.simulator, "seed");
  EXPECT_EQ(m.perception, "oracle");
  EXPECT_DOUBLE_EQ(m.search.at("t_thresh").get<double>(), 0.25);
  EXPECT_EQ(m.code_version, "0.0.0+test");
  EXPECT_EQ(m.config, written.at("config"));
}

TEST(RunManifest, OlderLayoutsReadInTodaysTerms) {
  const nlohmann::json search = {
      {"t_thresh", 0.1}, {"t_high", 0.3}, {"max_consecutive_pushes", 3}, {"actions_per_object", 2}};
  // before mechsearch-study-2: the perception mode and the search at the top; physical
  nlohmann::json top = StudyFields();
  top["search"] = search;
  top["perception"] = "rgbd";
  const RunManifest a = ParseRunManifest(top);
  EXPECT_EQ(a.simulator, "physical");
  EXPECT_EQ(a.perception, "rgbd");
  EXPECT_DOUBLE_EQ(a.search.at("t_thresh").get<double>(), 0.1);
  EXPECT_TRUE(a.config.is_null());
  EXPECT_TRUE(a.code_version.empty());
  top.erase("perception");
  EXPECT_EQ(ParseRunManifest(top).perception, "oracle");
  // a configuration before the seed mode: no trial.simulator, a physical run
  nlohmann::json configured = StudyFields();
  configured["config"]["trial"] = {{"perception", {{"mode", "oracle"}}}, {"search", search}};
  const RunManifest b = ParseRunManifest(configured);
  EXPECT_EQ(b.simulator, "physical");
  EXPECT_EQ(b.shard_index, 1);
  EXPECT_EQ(b.shard_count, 4);
}

TEST(RunManifest, ANewerFormatABadValueOrAMissingFileIsRefusedNamingIt) {
  nlohmann::json m = StudyFields();
  m["search"] = {
      {"t_thresh", 0.1}, {"t_high", 0.3}, {"max_consecutive_pushes", 3}, {"actions_per_object", 2}};
  ASSERT_EQ(Refusal([&] { ParseRunManifest(m); }), "");
  // each change alone is refused, with its reason
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"format": "mechsearch-study-3"})", "mechsearch-study-3"},
      {R"({"sizes": [0]})", "heap size 0"},
      {R"({"sizes": []})", "no heap sizes"},
      {R"({"policies": []})", "no policies"},
      {R"({"heaps": 0})", "heaps outside"},
      {R"({"shard": {"index": 4, "count": 4}})", "shard index 4 outside 0..3"},
      {R"({"shard": {"index": 0, "count": 0}})", "shard count 0 below 1"},
      {R"({"search": {"t_thresh": "high"}})", "type"},
  };
  for (const auto& [patch, reason] : bad) {
    nlohmann::json changed = m;
    changed.merge_patch(nlohmann::json::parse(patch));
    const std::string why = Refusal([&] { ParseRunManifest(changed); });
    EXPECT_NE(why.find(reason), std::string::npos) << patch << ": " << why;
  }
  // a folder: the file is named
  const auto dir = testing::TempDir("run_manifest_refused");
  EXPECT_NE(Refusal([&] { ReadRunManifest(dir); }).find((dir / "run.json").string()),
            std::string::npos);
  WriteFileAtomic(dir / "run.json", "[1, 2]");
  const std::string why = Refusal([&] { ReadRunManifest(dir); });
  EXPECT_NE(why.find((dir / "run.json").string()), std::string::npos) << why;
  EXPECT_NE(why.find("not a JSON object"), std::string::npos) << why;
}

}  // namespace
}  // namespace mechsearch
