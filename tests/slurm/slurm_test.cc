// A real single-node Slurm (Debian's slurm-wlm and munge, every file in a scratch folder,
// started here and stopped after, whatever happens): the study as a 4-task array job plus
// its merge job gives the trials of one local run; a task requeued mid-run (Slurm kills it
// and runs it again) resumes its shard without losing or repeating a trial.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/scratch_dir.h"
#include "mechsearch/base/child_process.h"
#include "mechsearch/base/io.h"
#include "mechsearch/cluster/slurm.h"
#include "mechsearch/models/procedural.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct CommandRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// runs argv (argv[0] a path) with a time limit
CommandRun Execute(const std::vector<std::string>& argv, const fs::path& output,
                   double timeout_s = 240) {
  fs::remove(output);
  const ChildStatus st = RunChild(argv, {.timeout_s = timeout_s}, output);
  CommandRun r;
  r.exit_code = st.end == ChildStatus::End::kExited ? st.exit_code : -1;
  std::error_code ec;
  if (fs::exists(output, ec)) r.output = ReadFile(output);
  fs::remove(output, ec);
  if (st.end == ChildStatus::End::kFailedToStart) r.output += st.error;
  return r;
}

// the local cluster, up for the whole suite
class SlurmTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cluster_ = new fs::path(fs::temp_directory_path() /
                            ("mechsearch_slurm_" + std::to_string(::getpid())));
    fs::remove_all(*cluster_);
    // the watchdog stops the daemons if this process dies without tearing down
    const CommandRun up = Execute(
        {"/bin/bash", MECHSEARCH_LOCAL_SLURM, "start", cluster_->string(),
         std::to_string(::getpid())},
        fs::temp_directory_path() / ("mechsearch_slurm_up_" + std::to_string(::getpid()) + ".txt"),
        120);
    up_ok_ = up.exit_code == 0;
    up_output_ = new std::string(up.output);
    ::setenv("SLURM_CONF", (*cluster_ / "slurm.conf").c_str(), 1);
  }
  static void TearDownTestSuite() {
    Execute({"/bin/bash", MECHSEARCH_LOCAL_SLURM, "stop", cluster_->string()},
            fs::temp_directory_path() /
                ("mechsearch_slurm_down_" + std::to_string(::getpid()) + ".txt"),
            60);
    fs::remove_all(*cluster_);
    delete cluster_;
    delete up_output_;
  }
  void SetUp() override {
    ASSERT_TRUE(up_ok_) << "the local Slurm did not come up:\n" << *up_output_;
    scratch_ = testing::FreshScratchDir("slurm");
  }

  CommandRun Cli(std::vector<std::string> args, double timeout_s = 240) {
    args.insert(args.begin(), MECHSEARCH_CLI);
    return Execute(args, scratch_ / "cli.txt", timeout_s);
  }
  // a Slurm client command (squeue, scontrol, ...)
  CommandRun Slurm(const std::string& tool, std::vector<std::string> args) {
    const std::string path = FindOnPath(tool);
    EXPECT_FALSE(path.empty()) << tool << " is not on PATH";
    args.insert(args.begin(), path);
    return Execute(args, scratch_ / "slurm.txt", 60);
  }
  // JobState of a job ("" when Slurm does not know it)
  std::string JobState(const std::string& id) {
    const CommandRun r = Slurm("scontrol", {"-o", "show", "job", id});
    const size_t at = r.output.find("JobState=");
    if (r.exit_code != 0 || at == std::string::npos) return "";
    return r.output.substr(at + 9, r.output.find(' ', at) - at - 9);
  }
  // waits for a job to end; its final state
  std::string WaitForJob(const std::string& id, double timeout_s) {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    std::string state;
    while (Clock::now() < until) {
      state = JobState(id);
      if (state == "COMPLETED" || state == "FAILED" || state == "CANCELLED" || state == "TIMEOUT" ||
          state == "NODE_FAIL" || state == "OUT_OF_MEMORY")
        return state;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return "still " + state + " after " + std::to_string(timeout_s) + " s";
  }
  // every log of a job folder, for a failure message
  static std::string Logs(const fs::path& job) {
    std::string text;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(job / "logs", ec))
      text += "== " + e.path().string() + "\n" + ReadFile(e.path());
    return text;
  }
  // trials without their wall-clock figures, by (N, heap, policy)
  static std::map<std::string, nlohmann::json> Trials(const fs::path& run) {
    std::map<std::string, nlohmann::json> out;
    for (const TrialRecord& t : ReadTrials(run / "trials.jsonl")) {
      const std::string key =
          std::to_string(t.num_objects) + "/" + std::to_string(t.heap_index) + "/" + t.policy;
      EXPECT_EQ(out.count(key), 0u) << "trial repeated: " << key;
      out[key] = TrialOutcomeJson(t);
    }
    return out;
  }
  // submits the study as an array of `shards`; its array and merge job ids
  std::pair<std::string, std::string> Submit(const fs::path& job, int shards) {
    std::vector<std::string> args = Study();
    args.insert(args.begin(), {"slurm", "study"});
    for (const std::string& a :
         {std::string("--array"), std::to_string(shards), std::string("--cpus-per-task"),
          std::string("1"), std::string("--dir"), job.string(), std::string("--submit")})
      args.push_back(a);
    const CommandRun r = Cli(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json ids = nlohmann::json::parse(ReadFile(job / "slurm" / "submitted.json"));
    return {ids.at("array_job").get<std::string>(), ids.at("merge_job").get<std::string>()};
  }
  // the study every case runs: small heaps of a small procedural set
  std::vector<std::string> Study() {
    return {
        "--policies", "random,largest-first", "--num-objects", "4", "--heaps", "8", "--seed", "5",
        "--objects",  objects_.string()};
  }
  void MakeObjectsAndLocalRun() {
    objects_ = scratch_ / "objects";
    GenerateObjectSet(objects_, 40, 0, 1);
    std::vector<std::string> args = Study();
    args.insert(args.begin(), {"study", "run"});
    for (const std::string& a : {std::string("--jobs"), std::string("2"), std::string("--out"),
                                 (scratch_ / "local").string()})
      args.push_back(a);
    const CommandRun local = Cli(args);
    ASSERT_EQ(local.exit_code, 0) << local.output;
  }

  static fs::path* cluster_;
  static bool up_ok_;
  static std::string* up_output_;
  fs::path scratch_, objects_;
};
fs::path* SlurmTest::cluster_ = nullptr;
bool SlurmTest::up_ok_ = false;
std::string* SlurmTest::up_output_ = nullptr;

TEST_F(SlurmTest, AnArrayOfFourShardsAndItsMergeGiveTheTrialsOfOneLocalRun) {
  ASSERT_NO_FATAL_FAILURE(MakeObjectsAndLocalRun());
  const fs::path job = scratch_ / "job";
  const auto [array, merge] = Submit(job, 4);
  ASSERT_FALSE(array.empty());
  EXPECT_EQ(WaitForJob(merge, 240), "COMPLETED") << Logs(job);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(JobState(array + "_" + std::to_string(i)), "COMPLETED");
  const auto merged = Trials(job / "merged");
  EXPECT_EQ(merged.size(), 16u);
  EXPECT_EQ(merged, Trials(scratch_ / "local"));
  EXPECT_TRUE(fs::exists(job / "report" / "report.md")) << Logs(job);
  // the status reads the same from the folders
  const CommandRun status = Cli({"slurm", "status", job.string()});
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("4 of 4 shards done"), std::string::npos) << status.output;
  EXPECT_NE(status.output.find("16 of 16 trials"), std::string::npos) << status.output;
  EXPECT_NE(status.output.find("merged: " + (job / "merged").string()), std::string::npos);
}

TEST_F(SlurmTest, ATaskRequeuedMidRunResumesItsShardAndTheMergeStillMatches) {
  ASSERT_NO_FATAL_FAILURE(MakeObjectsAndLocalRun());
  const fs::path job = scratch_ / "job";
  // two shards of 8 trials each: long enough to be caught mid-run
  const auto [array, merge] = Submit(job, 2);
  const std::string task = array + "_1";
  const fs::path shard = job / "shards" / "shard-001";
  // wait for its first finished trial, then requeue it: Slurm kills the running task
  const auto until = Clock::now() + std::chrono::seconds(180);
  int done = 0;
  while (Clock::now() < until) {
    std::error_code ec;
    if (fs::exists(shard / "run.json", ec)) done = ReadRunProgress(shard).trials_done;
    if (done >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(done, 1) << Logs(job);
  ASSERT_LT(done, 8) << "the shard finished before it could be requeued";
  const CommandRun requeue = Slurm("scontrol", {"requeue", task});
  ASSERT_EQ(requeue.exit_code, 0) << requeue.output;
  // a requeued job waits before it is eligible again, and the status shows it waiting
  const CommandRun waiting = Cli({"slurm", "status", job.string()});
  EXPECT_EQ(waiting.exit_code, 0) << waiting.output;
  EXPECT_NE(waiting.output.find(task + " PENDING BeginTime"), std::string::npos) << waiting.output;
  // let it start now (retry while the
  // killed run is still being cleaned up)
  for (int attempt = 0; attempt < 50; ++attempt) {
    if (Slurm("scontrol", {"update", "jobid=" + task, "StartTime=now"}).exit_code == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_EQ(WaitForJob(merge, 240), "COMPLETED") << Logs(job);
  // the task ran twice, the second time from where the first was killed
  const std::string log = ReadFile(job / "logs" / "shard-1.log");
  EXPECT_NE(log.find("restart 1"), std::string::npos) << log;
  std::vector<nlohmann::json> sessions;
  {
    std::ifstream in(shard / "sessions.jsonl");
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) sessions.push_back(nlohmann::json::parse(line));
  }
  ASSERT_EQ(sessions.size(), 2u) << Logs(job);
  EXPECT_TRUE(sessions[0].at("interrupted").get<bool>());
  EXPECT_FALSE(sessions[1].at("interrupted").get<bool>());
  EXPECT_GE(sessions[1].at("trials_skipped").get<int>(), 1);
  EXPECT_EQ(sessions[1].at("trials_skipped").get<int>() + sessions[1].at("trials_run").get<int>(),
            8);
  // nothing lost, nothing repeated: the trials of the local run, each once
  const auto shard_trials = Trials(shard);
  EXPECT_EQ(shard_trials.size(), 8u);
  EXPECT_EQ(Trials(job / "merged"), Trials(scratch_ / "local"));
}

}  // namespace
}  // namespace mechsearch
