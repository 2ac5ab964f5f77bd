// The batch study: every policy on the very same heaps (each heap generated once and
// restored for each policy), over worker threads, one JSON line per finished trial.
// A run folder holds run.json (what the trials depend on), trials.jsonl (appended as
// trials finish) and sessions.jsonl (one line per invocation: wall time, workers).
// --resume and merge refuse a folder whose run.json differs, naming the first difference.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/base/version.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/study/run_manifest.h"

namespace mechsearch {

struct BenchConfig {
  std::vector<std::string> policies;  // names in the run's policy registry, in report order
  std::vector<int> sizes = {10, 15, 20};
  int heaps = 1000;  // per size
  uint64_t seed = 0;
  int workers = 1;  // results do not depend on it
  int shard_index = 0, shard_count = 1;
  HeapConfig heap;  // num_objects is set per size
  TrialConfig trial;
  std::string code_version =
      CodeVersion();  // recorded in run.json: a run never mixes code versions
  // settled heaps are loaded from and saved to this folder (sim/heap_store.h); empty: off.
  // Not in run.json: a loaded heap is the generated one bit for bit, so no trial depends on
  // it. Needs a code version that names its code (not "-dirty")
  std::filesystem::path heap_store;
};

// the seed of heap `index` of size n: the same heaps for every policy, shard and run
uint64_t BenchHeapSeed(uint64_t seed, int n, int index);

// what the trials of a run depend on (run.json): the study's policies, sizes, heaps and
// seed, the shard, the whole simulation configuration (SimulationConfig), the object set's
// content hash and the code version. Two runs with equal manifests (shards aside) produce
// the same trials. Throws std::invalid_argument for a bad config.
// Throws for a policy that `registry` does not know.
nlohmann::json BenchManifest(const BenchConfig& config, const ObjectSet& objects,
                             const PolicyRegistry& registry = PolicyRegistry::Builtin());

struct BenchResult {
  int trials_total = 0;    // trials of this shard
  int trials_skipped = 0;  // already in trials.jsonl (resume)
  int trials_run = 0;
  int heaps_failed = 0;
  int heaps_loaded = 0;     // from the heap store
  int heaps_generated = 0;  // dropped and settled by this run
  double wall_s = 0;
};

// runs the study into out_dir. A folder that already has trials needs resume = true and an
// equal manifest; resume then runs only what is missing (a torn last line from a killed run
// is dropped and rerun). progress(done, total) is called from the calling thread. The
// policies are made from `registry` (a program's own policies: a copy of Builtin() with
// them added). Throws std::runtime_error for an unusable folder, std::invalid_argument
// for bad input.
BenchResult RunBench(const ObjectSet& objects, const BenchConfig& config,
                     const std::filesystem::path& out_dir, bool resume,
                     const std::function<void(int, int)>& progress = {},
                     const PolicyRegistry& registry = PolicyRegistry::Builtin());

// the complete trial lines of a trials.jsonl. A torn last line (no newline: a killed writer)
// is skipped and counted in *torn; any other malformed line throws std::invalid_argument
// naming file and line.
std::vector<TrialRecord> ReadTrials(const std::filesystem::path& file, int* torn = nullptr);

// the order reports and merges use: size, heap, policy (as the manifest lists them)
void SortTrials(std::vector<TrialRecord>& trials, const std::vector<std::string>& policy_order);

// the trials of shard `index` of `count` in a study of `heaps` heaps per size, `sizes` sizes
// and `policies` policies (every count-th heap unit, a unit being one heap of one size)
int ShardTrialCount(int heaps, int sizes, int policies, int index, int count);

// how far one run folder (a whole run or one shard) has come
struct RunProgress {
  int shard_index = 0, shard_count = 1;  // from its run.json
  int trials_done = 0;                   // complete trial lines
  int trials_expected = 0;               // the trials of its shard
  int torn_lines = 0;                    // a killed writer's unfinished last line
  bool complete() const { return trials_done >= trials_expected; }
};

// reads run.json and trials.jsonl of a run folder. Throws std::invalid_argument naming the
// folder when run.json is missing or not a study manifest.
RunProgress ReadRunProgress(const std::filesystem::path& run_dir);

struct MergeResult {
  int runs = 0, trials = 0, duplicates = 0, missing = 0;
};

struct MergeOptions {
  // refuse (write nothing) when a trial of the study is in no folder, naming the shards
  // that are incomplete or absent
  bool require_complete = false;
};

// joins the run folders of shards (equal manifests but for the shard) into out_dir: trials
// sorted, identical duplicates dropped, conflicting duplicates an error, sessions kept.
// Throws std::invalid_argument naming the folder when manifests disagree, and with
// options.require_complete when trials are missing (nothing is written then).
MergeResult MergeRuns(const std::vector<std::filesystem::path>& inputs,
                      const std::filesystem::path& out_dir, const MergeOptions& options = {});

}  // namespace mechsearch
