#include "mechsearch/study/run_manifest.h"

#include <stdexcept>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// what every layout shares: the study's policies, sizes, heaps and shard, in range
void ReadStudyFields(const json& m, RunManifest& r) {
  r.policies = m.at("policies").get<std::vector<std::string>>();
  r.sizes = m.at("sizes").get<std::vector<int>>();
  r.heaps = m.at("heaps").get<int>();
  r.shard_index = m.at("shard").at("index").get<int>();
  r.shard_count = m.at("shard").at("count").get<int>();
  if (r.policies.empty()) throw std::invalid_argument("no policies");
  if (r.sizes.empty()) throw std::invalid_argument("no heap sizes");
  for (int n : r.sizes) {
    if (n < 1 || n > kMaxHeapObjects) {
      throw std::invalid_argument("heap size " + std::to_string(n) + " outside 1.." +
                                  std::to_string(kMaxHeapObjects));
    }
  }
  if (r.heaps < 1 || r.heaps > 10'000'000) throw std::invalid_argument("heaps outside 1..10^7");
  if (r.shard_count < 1)
    throw std::invalid_argument("shard count " + std::to_string(r.shard_count) + " below 1");
  if (r.shard_index < 0 || r.shard_index >= r.shard_count) {
    throw std::invalid_argument("shard index " + std::to_string(r.shard_index) + " outside 0.." +
                                std::to_string(r.shard_count - 1));
  }
}

RunManifest ParseFields(const json& m) {
  if (!m.is_object()) throw std::invalid_argument("not a JSON object");
  if (m.contains("format") && m.at("format") != kStudyFormat) {
    throw std::invalid_argument("format " + m.at("format").dump() + ", not " + kStudyFormat +
                                " (written by newer code?)");
  }
  RunManifest r;
  r.recorded = m;
  ReadStudyFields(m, r);
  if (m.contains("config")) {
    // mechsearch-study-2, and the layout before the seed mode (no simulator: physical)
    r.config = m.at("config");
    const json& trial = r.config.at("trial");
    if (trial.contains("simulator")) r.simulator = trial.at("simulator").get<std::string>();
    r.perception = trial.at("perception").at("mode").get<std::string>();
    r.search = trial.at("search");
  } else {
    // before mechsearch-study-2: the perception mode and the search thresholds at the top
    r.perception = m.value("perception", "oracle");
    r.search = m.at("search");
  }
  // the seed parameters reports print
  for (const char* key : {"t_thresh", "t_high", "max_consecutive_pushes", "actions_per_object"})
    r.search.at(key).get<double>();
  if (m.contains("code_version")) r.code_version = m.at("code_version").get<std::string>();
  return r;
}

}  // namespace

RunManifest ParseRunManifest(const json& m) {
  try {
    return ParseFields(m);
  } catch (const json::exception& e) {
    throw std::invalid_argument(e.what());  // a missing or mistyped field
  }
}

RunManifest ReadRunManifest(const fs::path& dir) {
  const fs::path file = dir / "run.json";
  try {
    return ParseRunManifest(ParseJson(ReadFile(file)));
  } catch (const std::exception& e) {
    throw std::invalid_argument(file.string() + ": not a study's run.json (" + e.what() + ")");
  }
}

void WriteRunManifest(const fs::path& dir, const json& manifest) {
  WriteFileAtomic(dir / "run.json", manifest.dump(2) + "\n");
}

}  // namespace mechsearch
