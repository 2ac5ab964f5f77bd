// The whole configuration of a simulation: every parameter that can change a result, one
// struct per group with its defaults documented in place, and one JSON form of all of it.
// `mechsearch config` prints the defaults; `--config FILE` overrides any part of them.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

// grouped as the data flows: the heap (drop protocol, bin, camera, physics, tools), then
// the trial (perception, search thresholds, planners, execution). Value type.
struct SimulationConfig {
  HeapConfig heap;
  TrialConfig trial;
};
MECHSEARCH_DECLARE_JSON(SimulationConfig);

// the defaults overridden by the keys of a partial configuration (a JSON object). Throws
// ConfigError naming the key path of an unknown key or a value of the wrong type.
SimulationConfig ConfigFromJson(const nlohmann::json& overrides, SimulationConfig base = {});

// reads FILE as a partial configuration over `base`. Throws std::invalid_argument naming
// the file: missing, not JSON, or a ConfigError's key and reason.
SimulationConfig LoadConfig(const std::filesystem::path& file, SimulationConfig base = {});

}  // namespace mechsearch
