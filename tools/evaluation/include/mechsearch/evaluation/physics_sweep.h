// physics-sweep: the same heaps generated under each variant of the physics and the drop
// protocol, one core, with their speed, resting penetration, blow-ups, settle-cap hits and
// pile figures side by side.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

// one variant of a heap configuration
struct PhysicsSetting {
  std::string name;
  std::function<void(HeapConfig&)> apply;
};

// the variants the sweep runs: the defaults first, then one change each (and 0.1's protocol)
std::vector<PhysicsSetting> PhysicsSweepSettings();

// the size heap `seed` takes from `sizes` (the only one, or one drawn from the seed)
int DrawHeapSize(const std::vector<int>& sizes, uint64_t seed);

struct PhysicsSweepConfig {
  std::vector<int> sizes = {15};  // with several, each heap's seed draws its size from them
  int heaps = 100;                // per setting
  uint64_t seed = 5000;           // heap h has seed DeriveSeed(seed, h): the same for every setting
  std::string only;               // run only the settings whose name contains this; empty: all
};

// the figures of one setting
struct PhysicsSettingFigures {
  std::string setting;
  double heaps_per_s = 0, median_ms = 0, median_steps = 0;
  double median_penetration_mm = 0, max_penetration_mm = 0;  // deepest resting contact
  double blowups_per_1000_heaps = 0;  // attempts that blew up; a failed heap counts them all
  int failed_heaps = 0, settle_cap_hits = 0, objects_removed = 0;
  // of the first size's summary (SummarizeHeaps)
  double target_visible_median = 0, target_hidden_share = 0, under_half_visible_median = 0,
         on_object_median = 0, drift_median_m = 0, drift_p90_m = 0, wall_share = 0;
};

struct PhysicsSweepResult {
  PhysicsSweepConfig config;
  std::vector<PhysicsSettingFigures> settings;  // in PhysicsSweepSettings' order
};

// generates config.heaps heaps under each setting applied over `base`, on the calling thread
// (one renderer); `on_setting` is called as each setting finishes. A heap that fails is
// counted, not thrown.
PhysicsSweepResult RunPhysicsSweep(
    const ObjectSet& objects, const HeapConfig& base, const PhysicsSweepConfig& config,
    const std::function<void(const PhysicsSettingFigures&)>& on_setting = {});

// the figures as JSON, and the table the command prints: its header, then a row per setting
nlohmann::json PhysicsSweepJson(const PhysicsSweepResult& result);
std::string PhysicsSweepHeader();
std::string PhysicsSweepRow(const PhysicsSettingFigures& figures);

}  // namespace mechsearch
