// The mechsearch CLI: each subcommand registers itself on the top-level app.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "mechsearch/models/object_set.h"

namespace mechsearch::cli {

void RegisterObjectsCommand(CLI::App& app);
void RegisterHeapCommand(CLI::App& app);
void RegisterBenchmarkCommand(CLI::App& app);
void RegisterGraspEvalCommand(CLI::App& app);
void RegisterDatasetCommand(CLI::App& app);
void RegisterPerceptionCommands(CLI::App& app);

// the --objects folder, or the built-in set (generated once into the cache)
ObjectSet OpenObjectSet(const std::string& dir);
// the --jobs value, 0 meaning every core
int ResolveJobs(int jobs);
// a one-line progress bar on stderr: "label [#####.....] done/total rate/s ETA"
void PrintProgress(const std::string& label, int done, int total, double elapsed_s);

}  // namespace mechsearch::cli
