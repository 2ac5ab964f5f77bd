// The mechsearch CLI: each subcommand registers itself on the top-level app.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/study/study.h"

namespace mechsearch::cli {

void RegisterObjectsCommand(CLI::App& app);
void RegisterHeapCommand(CLI::App& app);
void RegisterBenchmarkCommand(CLI::App& app);
void RegisterGraspEvalCommand(CLI::App& app);
void RegisterDatasetCommand(CLI::App& app);
void RegisterPerceptionCommands(CLI::App& app);
void RegisterBenchCommands(CLI::App& app);
void RegisterRolloutCommand(CLI::App& app);
void RegisterProfileCommand(CLI::App& app);
void RegisterReportCommands(CLI::App& app);
// mechsearch peer: only built with Bullet (MECHSEARCH_HAVE_BULLET)
void RegisterPeerCommand(CLI::App& app);
void RegisterPhysicsSweepCommand(CLI::App& app);

// the flags of the policy study shared by bench and reproduce
struct StudyArgs {
  std::vector<std::string> policies = {"all"};
  std::vector<int> sizes = {10, 15, 20};
  int heaps = 1000;
  uint64_t seed = 0;
  int jobs = 0;
  std::string objects;
  double t_thresh = 0.15, t_high = 0.3;
  std::string perception = "oracle";
};
void AddStudyOptions(CLI::App* cmd, StudyArgs& args);
std::string PolicyNameList();
// throws std::invalid_argument for unknown policies
BenchConfig StudyConfig(const StudyArgs& args);
// runs a study with a progress bar and prints its summary line
BenchResult RunStudy(const ObjectSet& set, const BenchConfig& config, const std::string& out, bool resume);

// the --objects folder, or the built-in set (generated once into the cache)
ObjectSet OpenObjectSet(const std::string& dir);
// the --jobs value, 0 meaning every core
int ResolveJobs(int jobs);
// a one-line progress bar on stderr: "label [#####.....] done/total rate/s ETA"
void PrintProgress(const std::string& label, int done, int total, double elapsed_s);

}  // namespace mechsearch::cli
