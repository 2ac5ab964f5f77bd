// mechsearch bench / merge: the search-policy study over many heaps, resumable and sharded
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "commands.h"
#include "mechsearch/base/version.h"
#include "mechsearch/study/study.h"

namespace mechsearch::cli {

namespace {

// "i/n" into its two numbers
void ParseShard(const std::string& text, int& index, int& count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t used = 0;
    index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("");
    count = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw CLI::ValidationError("--shard", "'" + text + "' is not i/n (for example 0/4)");
  }
  if (count < 1 || index < 0 || index >= count) {
    throw CLI::ValidationError("--shard", "'" + text + "' needs 0 <= i < n");
  }
}

}  // namespace

void AddStudyOptions(CLI::App* cmd, StudyArgs& a) {
  cmd->add_option("--policies", a.policies, "Policies by name, or all: " + PolicyNameList())
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--num-objects", a.sizes, "Heap sizes N")->delimiter(',')->check(CLI::Range(1, 60))->capture_default_str();
  cmd->add_option("--heaps", a.heaps, "Heaps per size (every policy runs on the same heaps)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "Base seed of the heaps and trials")->capture_default_str();
  cmd->add_option("--jobs", a.jobs, "Worker threads (0 = all cores); results do not depend on it")->capture_default_str();
  cmd->add_option("--objects", a.objects, "Object set folder (default: the built-in set)");
  cmd->add_option("--t-thresh", a.t_thresh, "Grasp threshold on the target")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--t-high", a.t_high, "Grasp threshold on other objects, policies that push")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--perception", a.perception,
                  "oracle: ground-truth masks and target identity (the seed's simulation); rgbd: depth-only segmentation "
                  "and RGB recognition of the target from 8 images of it")
      ->check(CLI::IsMember({"oracle", "rgbd"}))
      ->capture_default_str();
}

std::string PolicyNameList() {
  std::string names;
  for (const SearchPolicyEntry& e : SearchPolicies()) names += (names.empty() ? "" : ", ") + std::string(e.name);
  return names;
}

BenchConfig StudyConfig(const StudyArgs& a) {
  BenchConfig c;
  c.policies = ExpandPolicyNames(a.policies);
  c.sizes = a.sizes;
  c.heaps = a.heaps;
  c.seed = a.seed;
  c.workers = ResolveJobs(a.jobs);
  c.trial.search.t_thresh = a.t_thresh;
  c.trial.search.t_high = a.t_high;
  c.code_version = CodeVersion();
  c.trial.perception = ParsePerceptionMode(a.perception);
  return c;
}

BenchResult RunStudy(const ObjectSet& set, const BenchConfig& c, const std::string& out, bool resume) {
  std::printf("bench: %zu policies x N in {", c.policies.size());
  for (size_t i = 0; i < c.sizes.size(); ++i) std::printf("%s%d", i ? ", " : "", c.sizes[i]);
  std::printf("} x %d heaps, shard %d/%d, %d workers -> %s\n", c.heaps, c.shard_index, c.shard_count, c.workers, out.c_str());
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  // rate and ETA over this invocation's trials (a resumed run starts with some done)
  int already = -1;
  BenchResult r = RunBench(set, c, out, resume, [&](int done, int total) {
    if (already < 0) already = done;
    PrintProgress(already > 0 ? "trials (" + std::to_string(already) + " done before)" : std::string("trials"), done - already,
                  total - already, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
  std::printf("bench: %d trials run, %d already done, %d of %d in this shard; %d heaps failed; %.1f s wall, %.2f trials/s\n",
              r.trials_run, r.trials_skipped, r.trials_run + r.trials_skipped, r.trials_total, r.heaps_failed, r.wall_s,
              r.wall_s > 0 ? r.trials_run / r.wall_s : 0.0);
  return r;
}

void RegisterBenchCommands(CLI::App& app) {
  {
    struct Args {
      StudyArgs study;
      std::string out, shard = "0/1";
      bool resume = false;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "bench",
        "Run search policies on the same heaps (oracle or --perception rgbd), one JSON line per finished trial in DIR/trials.jsonl");
    AddStudyOptions(cmd, a->study);
    cmd->add_option("--out", a->out, "Run folder (run.json, trials.jsonl, sessions.jsonl)")->required();
    cmd->add_flag("--resume", a->resume, "Continue a killed or partial run in --out: only missing trials run");
    cmd->add_option("--shard", a->shard, "Run the deterministic slice i of n (every n-th heap of the study from the i-th); join with merge")
        ->capture_default_str();
    cmd->callback([a] {
      BenchConfig c = StudyConfig(a->study);
      ParseShard(a->shard, c.shard_index, c.shard_count);
      const ObjectSet set = OpenObjectSet(a->study.objects);
      RunStudy(set, c, a->out, a->resume);
    });
  }
  {
    struct Args {
      std::vector<std::string> inputs;
      std::string out;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("merge", "Join the run folders of bench shards into one run folder");
    cmd->add_option("inputs", a->inputs, "Run folders of the shards")->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--out", a->out, "Merged run folder")->required();
    cmd->callback([a] {
      std::vector<std::filesystem::path> inputs(a->inputs.begin(), a->inputs.end());
      const MergeResult r = MergeRuns(inputs, a->out);
      std::printf("merge: %d folders, %d trials (%d duplicates dropped), %d missing -> %s\n", r.runs, r.trials, r.duplicates,
                  r.missing, a->out.c_str());
      if (r.missing > 0) std::fprintf(stderr, "merge: warning: %d trials of the study are in no folder\n", r.missing);
    });
  }
}

}  // namespace mechsearch::cli
