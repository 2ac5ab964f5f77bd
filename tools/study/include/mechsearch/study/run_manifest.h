// run.json: the record of what a run folder's trials depend on. This module alone writes it,
// reads it back, and reads the layouts older code wrote, or refuses them naming the file.
//
// The layouts it reads:
//   mechsearch-study-2  "config": the SimulationConfig (trial.simulator, trial.perception,
//                       trial.search), "code_version", "objects"
//   no "format", with "config" and no trial.simulator (before the seed mode): physical
//   no "format", no "config" (before mechsearch-study-2): "perception" and "search" at the
//                       top, oracle perception when absent, physical
// Any other "format" is refused: it was written by newer code.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mechsearch {

// the format of run.json this code writes
inline constexpr const char* kStudyFormat = "mechsearch-study-2";

// run.json as read back: the fields its readers use, in today's terms whatever layout wrote
// them, beside the file as it stands. Copyable, movable.
struct RunManifest {
  nlohmann::json recorded;            // the file as it stands: reports keep and compare it
  std::vector<std::string> policies;  // the study's order
  std::vector<int> sizes;             // heap sizes N, each 1..kMaxHeapObjects
  int heaps = 0;                      // per size, 1..10^7
  int shard_index = 0, shard_count = 1;
  std::string simulator = "physical";  // trial.simulator
  std::string perception = "oracle";   // trial.perception.mode
  nlohmann::json search;               // trial.search (t_thresh, t_high, ... as numbers)
  nlohmann::json config;               // the simulation configuration; null before it existed
  std::string code_version;            // empty when the file records none
};

// reads a manifest from its JSON; throws std::invalid_argument with the reason (a missing or
// mistyped field, a value out of range, a format this code does not read)
RunManifest ParseRunManifest(const nlohmann::json& manifest);
// reads DIR/run.json; throws std::invalid_argument naming the file and the reason
RunManifest ReadRunManifest(const std::filesystem::path& dir);
// writes DIR/run.json atomically, as ParseRunManifest reads it back
void WriteRunManifest(const std::filesystem::path& dir, const nlohmann::json& manifest);

}  // namespace mechsearch
