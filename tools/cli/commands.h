// The mechsearch CLI: each subcommand registers itself on the top-level app.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mechsearch/dataset/dataset.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/study/study.h"

namespace mechsearch::cli {

void RegisterConfigCommand(CLI::App& app);
void RegisterObjectsCommand(CLI::App& app);
void RegisterHeapCommand(CLI::App& app);
void RegisterHeapStatsCommand(CLI::App& app);
// study run | merge | report | reproduce
void RegisterStudyCommands(CLI::App& app);
// study reproduce, also registered as the top-level `mechsearch reproduce`
void RegisterReproduceCommand(CLI::App& parent, const std::string& name);
// `study compare`: two runs on their shared heaps
void RegisterCompareCommand(CLI::App& study);
void RegisterRolloutCommand(CLI::App& app);
// eval grasps | perception, and target-images
void RegisterEvalCommands(CLI::App& app);
// dataset generate | verify | merge
void RegisterDatasetCommand(CLI::App& app);
// slurm study | dataset | status: the study or a dataset as a Slurm array job
void RegisterSlurmCommands(CLI::App& app);
void RegisterProfileCommand(CLI::App& app);
void RegisterScalingCommand(CLI::App& app);
void RegisterPhysicsSweepCommand(CLI::App& app);
// mechsearch peer: only built with Bullet (MECHSEARCH_HAVE_BULLET)
void RegisterPeerCommand(CLI::App& app);
// the names of 0.1 (bench, merge, report, reproduce, benchmark, grasp-eval, ...), hidden:
// each says its new name and fails
void RegisterRenamedCommands(CLI::App& app);

// the flags of the policy study shared by study run and study reproduce
struct StudyArgs {
  std::vector<std::string> policies = {"seed"};  // the seed's five
  std::string sizes = "10,15,20";
  int heaps = 1000;
  uint64_t seed = 0;
  int jobs = 0;
  std::string objects, config;
  double t_thresh = 0.15, t_high = 0.3;
  std::string perception = "oracle";
  // physical or seed; study reproduce defaults to seed and applies its default over the
  // configuration file, the other commands apply it only when given
  std::string simulator = "physical";
  bool simulator_default_applies = false;
  std::string heap_store;   // settled heaps reused across runs; empty: off
  CLI::App* cmd = nullptr;  // to tell flags given from defaults
};
void AddStudyOptions(CLI::App* cmd, StudyArgs& args);
std::string PolicyNameList();
// throws std::invalid_argument for unknown policies
BenchConfig StudyConfig(const StudyArgs& args);
// runs a study with a progress bar and prints its summary line
BenchResult RunStudy(const ObjectSet& set, const BenchConfig& config, const std::string& out,
                     bool resume);

// the --objects folder, or the built-in set (generated once into the cache)
ObjectSet OpenObjectSet(const std::string& dir);
void AddObjectsOption(CLI::App* cmd, std::string& dir);

// --jobs: worker threads, 0 (the default everywhere) meaning every core
void AddJobsOption(CLI::App* cmd, int& jobs);
int ResolveJobs(int jobs);

// --num-objects: heap sizes as N, a list (10,15,20) or a range (10-20), each in 1..kMaxHeapObjects.
// Commands that compare sizes run every size; commands that make one heap at a time draw
// each heap's size from the set. `what` says which, for --help.
CLI::Option* AddSizesOption(CLI::App* cmd, std::string& text, const std::string& what);
// throws CLI::ValidationError naming --num-objects and the text
std::vector<int> ParseSizes(const std::string& text);
// the one size of a command that takes exactly one
int SingleSize(const std::string& text, const std::string& command);
// one rule for a flag over a configuration file: a flag given overrides the file, a flag
// not given leaves the file's value. For --num-objects: not given on `cmd`, and its --config
// file sets heap.num_objects, `text` becomes that size (else it keeps the flag's default)
void ResolveSizesText(const CLI::App* cmd, std::string& text);
// heap.num_objects of a configuration file when the file sets it as an integer in
// 1..kMaxHeapObjects (anything else is left to LoadConfig, which names the file and the fault)
std::optional<int> ConfigFileHeapSize(const std::string& file);

// "i/n" (0 <= i < n) into its two numbers; throws CLI::ValidationError naming --shard
void ParseShard(const std::string& text, int& index, int& count);

// the flags that decide a dataset's content, shared by dataset generate and slurm dataset
struct DatasetArgs {
  int heaps = 10;
  int views = 5;
  std::string num_objects = "8-12";
  uint64_t seed = 0;
  std::string objects, config;
  int test_every = 10;
};
void AddDatasetOptions(CLI::App* cmd, DatasetArgs& args);
// throws CLI::ValidationError for sizes that are not a range
DatasetConfig MakeDatasetConfig(const DatasetArgs& args);

// --simulator physical|seed (trial.simulator), with `name` holding the default
void AddSimulatorOption(CLI::App* cmd, std::string& name);

// --config FILE: a partial configuration over the defaults (see `mechsearch config`)
void AddConfigOption(CLI::App* cmd, std::string& file);
// the defaults, overridden by FILE when one is given
SimulationConfig LoadCommandConfig(const std::string& file);
// a one-line progress bar on stderr: "label [#####.....] done/total rate/s ETA"
void PrintProgress(const std::string& label, int done, int total, double elapsed_s);

}  // namespace mechsearch::cli
