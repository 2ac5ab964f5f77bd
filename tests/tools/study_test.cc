// The batch study: determinism for any worker count, resume, shards, merge, and the
// refusal of a folder made with another configuration.
#include <algorithm>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/version.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

// the batch study on small heaps
class BenchTest : public testing::MujocoTest {
 protected:
  static BenchConfig Small() {
    BenchConfig c;
    c.policies = {"largest-first", "random"};
    c.sizes = {4, 5};
    c.heaps = 2;
    c.seed = 3;
    return c;
  }
  // the trials of a folder without their wall-clock figures, keyed by (N, heap, policy)
  static std::map<std::string, nlohmann::json> Trials(const std::filesystem::path& dir) {
    std::map<std::string, nlohmann::json> out;
    for (const TrialRecord& t : ReadTrials(dir / "trials.jsonl")) {
      const nlohmann::json j = TrialOutcomeJson(t);
      const std::string key =
          std::to_string(t.num_objects) + "/" + std::to_string(t.heap_index) + "/" + t.policy;
      EXPECT_EQ(out.count(key), 0u) << "trial repeated: " << key;
      out[key] = j;
    }
    return out;
  }
};

TEST_F(BenchTest, ResultsAreIdenticalForOneAndTwoWorkersAndResumeLosesAndRepeatsNothing) {
  const ObjectSet& set = testing::SmallObjectSet();
  BenchConfig c = Small();
  const auto one = testing::TempDir("bench_one"), two = testing::TempDir("bench_two");
  c.workers = 1;
  const BenchResult r1 = RunBench(set, c, one, false);
  EXPECT_EQ(r1.trials_total, 8);
  EXPECT_EQ(r1.trials_run, 8);
  c.workers = 2;
  RunBench(set, c, two, false);
  const auto reference = Trials(one);
  ASSERT_EQ(reference.size(), 8u);
  EXPECT_EQ(Trials(two), reference);

  // a killed run: three whole lines and a torn fourth
  const auto killed = testing::TempDir("bench_killed");
  const std::string lines = ReadFile(one / "trials.jsonl");
  size_t cut = 0;
  for (int i = 0; i < 3; ++i) cut = lines.find('\n', cut) + 1;
  WriteFileAtomic(killed / "trials.jsonl", lines.substr(0, cut + 40));
  std::filesystem::copy_file(one / "run.json", killed / "run.json");
  // the killed invocation's last heartbeat
  WriteFileAtomic(killed / "session.json", R"({"wall_s": 5.0, "workers": 1, "interrupted": true})");
  // without --resume the folder is refused, with nothing lost
  EXPECT_THROW(RunBench(set, c, killed, false), std::runtime_error);
  const BenchResult resumed = RunBench(set, c, killed, true);
  // its wall time is filed with the resumed invocation's
  const std::string sessions = ReadFile(killed / "sessions.jsonl");
  EXPECT_EQ(std::count(sessions.begin(), sessions.end(), '\n'), 2) << sessions;
  EXPECT_NE(sessions.find("\"wall_s\":5.0"), std::string::npos) << sessions;
  EXPECT_FALSE(std::filesystem::exists(killed / "session.json"));
  EXPECT_EQ(resumed.trials_skipped, 3);
  EXPECT_EQ(resumed.trials_run, 5);
  EXPECT_EQ(Trials(killed), reference);
  // a second resume has nothing left to do
  EXPECT_EQ(RunBench(set, c, killed, true).trials_run, 0);
}

TEST_F(BenchTest, TheSeedsSimulatorIsIdenticalForOneAndTwoWorkersAndCachesItsTables) {
  const ObjectSet& set = testing::SmallObjectSet();
  BenchConfig c = Small();
  c.sizes = {5};
  c.trial.simulator = SimulatorMode::kSeed;
  const auto one = testing::TempDir("bench_seed_one"), two = testing::TempDir("bench_seed_two");
  c.workers = 1;
  RunBench(set, c, one, false);
  c.workers = 2;
  RunBench(set, c, two, false);
  const auto reference = Trials(one);
  ASSERT_EQ(reference.size(), 4u);
  EXPECT_EQ(Trials(two), reference);
  // the trials ran the seed's rollouts: grasps lift without an approach or a grip
  int grasps = 0;
  for (const TrialRecord& t : ReadTrials(one / "trials.jsonl")) {
    for (const ActionRecord& a : t.actions) {
      if (a.primitive == Primitive::kPush) continue;
      ++grasps;
      EXPECT_EQ(a.phases.approach + a.phases.grip, 0);
    }
  }
  EXPECT_GT(grasps, 0);
  // each object drawn has its table in the set's cache
  EXPECT_TRUE(std::filesystem::exists(set.dir() / "grasps"));
  EXPECT_FALSE(std::filesystem::is_empty(set.dir() / "grasps"));
}

TEST_F(BenchTest, AHeapStoreGivesTheSameTrialsAndTheSecondRunGeneratesNoHeap) {
  const ObjectSet& set = testing::SmallObjectSet();
  BenchConfig c = Small();
  c.code_version = "0.0.0+test";  // a version that names its code, as a committed build's
  c.workers = 2;
  const auto plain = testing::TempDir("bench_store_plain"), cold = testing::TempDir("bench_cold"),
             warm = testing::TempDir("bench_warm"), store = testing::TempDir("bench_store");
  RunBench(set, c, plain, false);
  c.heap_store = store;
  const BenchResult r1 = RunBench(set, c, cold, false);
  EXPECT_EQ(r1.heaps_generated, 4);
  EXPECT_EQ(r1.heaps_loaded, 0);
  const BenchResult r2 = RunBench(set, c, warm, false);
  EXPECT_EQ(r2.heaps_generated, 0);
  EXPECT_EQ(r2.heaps_loaded, 4);
  // the same trials with and without the store, cold or warm; the store is not in run.json
  const auto reference = Trials(plain);
  ASSERT_EQ(reference.size(), 8u);
  EXPECT_EQ(Trials(cold), reference);
  EXPECT_EQ(Trials(warm), reference);
  EXPECT_EQ(ReadFile(warm / "run.json"), ReadFile(plain / "run.json"));
  // the session line says where the heaps came from
  EXPECT_NE(ReadFile(warm / "sessions.jsonl").find("\"heaps_from_store\":4"), std::string::npos);
  // a store that cannot be a folder is refused before any trial runs
  c.heap_store = warm / "trials.jsonl";
  const auto unusable = testing::TempDir("bench_store_unusable");
  EXPECT_THROW(RunBench(set, c, unusable, false), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(unusable / "trials.jsonl"));
  c.heap_store = store;
  // a build from a modified tree is refused before any trial runs
  c.code_version = "0.0.0+test-dirty";
  const auto dirty = testing::TempDir("bench_store_dirty");
  EXPECT_THROW(RunBench(set, c, dirty, false), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dirty / "trials.jsonl"));
}

TEST_F(BenchTest, ShardsMergeIntoTheSameTrialsAsOneRun) {
  const ObjectSet& set = testing::SmallObjectSet();
  BenchConfig c = Small();
  c.policies = {"largest-first"};
  const auto whole = testing::TempDir("bench_whole");
  RunBench(set, c, whole, false);
  std::vector<std::filesystem::path> shards;
  int total = 0;
  for (int i = 0; i < 3; ++i) {
    c.shard_index = i;
    c.shard_count = 3;
    shards.push_back(testing::TempDir("bench_shard" + std::to_string(i)));
    total += RunBench(set, c, shards.back(), false).trials_total;
  }
  EXPECT_EQ(total, 4);
  const auto merged = testing::TempDir("bench_merged");
  const MergeResult m = MergeRuns(shards, merged);
  EXPECT_EQ(m.trials, 4);
  EXPECT_EQ(m.missing, 0);
  EXPECT_EQ(Trials(merged), Trials(whole));
  // a shard of another study is refused
  BenchConfig other = Small();
  other.policies = {"largest-first"};
  other.seed = 4;
  const auto stranger = testing::TempDir("bench_stranger");
  RunBench(set, other, stranger, false);
  EXPECT_THROW(MergeRuns({shards[0], stranger}, testing::TempDir("bench_bad_merge")),
               std::invalid_argument);

  // each shard knows its share: 4 heap units over 3 shards are 2, 1 and 1 trials
  for (int i = 0; i < 3; ++i) {
    const RunProgress p = ReadRunProgress(shards[static_cast<size_t>(i)]);
    EXPECT_EQ(p.shard_index, i);
    EXPECT_EQ(p.shard_count, 3);
    EXPECT_EQ(p.trials_expected, i == 0 ? 2 : 1);
    EXPECT_EQ(p.trials_done, p.trials_expected);
    EXPECT_TRUE(p.complete());
  }
  // a merge that must be complete refuses a missing shard and a partial one, naming them,
  // and writes nothing
  const auto refused = testing::TempDir("bench_refused") / "out";
  try {
    MergeRuns({shards[0], shards[1]}, refused, {.require_complete = true});
    ADD_FAILURE() << "an incomplete merge was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shard 2/3 is in no folder"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(refused));
  std::filesystem::resize_file(shards[0] / "trials.jsonl", 0);
  EXPECT_FALSE(ReadRunProgress(shards[0]).complete());
  try {
    MergeRuns(shards, refused, {.require_complete = true});
    ADD_FAILURE() << "a partial shard was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shard 0/3 (" + shards[0].string() + ") has 0 of 2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(refused));
  // without the requirement the same merge goes through and counts what is missing
  EXPECT_EQ(MergeRuns(shards, refused).missing, 2);
}

TEST(ShardTrialCount, TheShardsOfAStudyAddUpToItAndDifferByAtMostOneUnit) {
  for (int heaps : {1, 2, 7, 1000}) {
    for (int sizes : {1, 3}) {
      for (int count : {1, 2, 3, 4, 64}) {
        int total = 0, least = 1 << 30, most = 0;
        for (int i = 0; i < count; ++i) {
          const int n = ShardTrialCount(heaps, sizes, 5, i, count);
          EXPECT_EQ(n % 5, 0);
          total += n;
          least = std::min(least, n);
          most = std::max(most, n);
        }
        EXPECT_EQ(total, heaps * sizes * 5) << heaps << " heaps, " << sizes << " sizes, " << count;
        EXPECT_LE(most - least, 5);
      }
    }
  }
  EXPECT_EQ(ShardTrialCount(2, 1, 1, 3, 3), 0);  // not a shard
}

TEST_F(BenchTest, BadConfigurationsGiveAClearError) {
  const ObjectSet& set = testing::SmallObjectSet();
  BenchConfig c = Small();
  c.shard_index = 3;
  c.shard_count = 3;
  EXPECT_THROW(BenchManifest(c, set), std::invalid_argument);
  c = Small();
  c.policies = {"nope"};
  EXPECT_THROW(BenchManifest(c, set), std::invalid_argument);
  c = Small();
  c.sizes = {0};
  EXPECT_THROW(BenchManifest(c, set), std::invalid_argument);
  // resuming with other flags is refused, naming what differs
  c = Small();
  c.policies = {"largest-first"};
  c.sizes = {4};
  c.heaps = 1;
  const auto dir = testing::TempDir("bench_flags");
  RunBench(set, c, dir, false);
  c.heaps = 2;
  try {
    RunBench(set, c, dir, true);
    FAIL() << "resumed another study";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("heaps"), std::string::npos) << e.what();
  }
  // a malformed line names the file and line
  std::ofstream(dir / "trials.jsonl", std::ios::app) << "{not json}\n";
  try {
    ReadTrials(dir / "trials.jsonl");
    FAIL() << "no error for a malformed line";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trials.jsonl:2"), std::string::npos) << e.what();
  }
}

// the first difference a refused resume names
std::string RefusalOf(const ObjectSet& set, const BenchConfig& c,
                      const std::filesystem::path& dir) {
  try {
    RunBench(set, c, dir, true);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(resumed)";
}

TEST_F(BenchTest, ResumeAndMergeRefuseAnotherConfigurationOrCodeVersionNamingTheKey) {
  const ObjectSet& set = testing::SmallObjectSet();
  BenchConfig c = Small();
  c.policies = {"largest-first"};
  c.sizes = {4};
  c.heaps = 1;
  const auto dir = testing::TempDir("bench_tools");
  RunBench(set, c, dir, false);
  // the manifest holds the whole configuration, the object set's content, the code version
  // and the engine's
  const nlohmann::json manifest = nlohmann::json::parse(ReadFile(dir / "run.json"));
  EXPECT_EQ(manifest.at("config"), nlohmann::json(SimulationConfig{c.heap, c.trial}));
  EXPECT_EQ(manifest.at("objects").at("content_hash"), set.ContentHash());
  EXPECT_EQ(manifest.at("code_version"), CodeVersion());
  EXPECT_EQ(manifest.at("mujoco_version"), std::string(mj_versionString()));
  // another engine's folder: refused, naming the key with both values
  {
    nlohmann::json other = manifest;
    other["mujoco_version"] = "2.2.2";
    WriteFileAtomic(dir / "run.json", other.dump(2));
    EXPECT_NE(RefusalOf(set, c, dir).find("mujoco_version"), std::string::npos);
    WriteFileAtomic(dir / "run.json", manifest.dump(2));
  }
  // one tool parameter changed: refused, naming it with both values
  BenchConfig tools = c;
  tools.heap.tools.finger_damping = 100;
  const std::string refusal = RefusalOf(set, tools, dir);
  EXPECT_NE(refusal.find("'config.heap.tools.finger_damping' (150.0 in the folder, 100.0 now)"),
            std::string::npos)
      << refusal;
  // a planner parameter and the code version likewise
  BenchConfig planner = c;
  planner.trial.planner.samples = 32;
  EXPECT_NE(RefusalOf(set, planner, dir).find("'config.trial.planner.samples'"), std::string::npos);
  // the simulator mode: a folder of the physical simulator does not take seed trials
  BenchConfig mode = c;
  mode.trial.simulator = SimulatorMode::kSeed;
  EXPECT_NE(RefusalOf(set, mode, dir).find("'config.trial.simulator'"), std::string::npos)
      << RefusalOf(set, mode, dir);
  BenchConfig code = c;
  code.code_version = "0.0.0+other";
  EXPECT_NE(RefusalOf(set, code, dir).find("'code_version'"), std::string::npos);
  // nothing was appended by the refused runs, and the same configuration resumes
  EXPECT_EQ(ReadTrials(dir / "trials.jsonl").size(), 1u);
  const BenchResult again = RunBench(set, c, dir, true);
  EXPECT_EQ(again.trials_run, 0);
  EXPECT_EQ(again.trials_skipped, 1);
  // merge refuses folders of two configurations, naming the key
  const auto other = testing::TempDir("bench_tools_other");
  RunBench(set, tools, other, false);
  try {
    MergeRuns({dir, other}, testing::TempDir("bench_tools_merge"));
    FAIL() << "merged two configurations";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("config.heap.tools.finger_damping"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mechsearch
