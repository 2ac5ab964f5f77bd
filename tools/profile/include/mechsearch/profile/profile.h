// Per-phase cost of heap generation and of a policy rollout: wall-clock phases, MuJoCo's own
// step timers, each planner, mask extraction, and peak memory.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

struct ProfileConfig {
  int num_objects = 15;
  int heaps = 20;
  uint64_t seed = 0;
  std::string policy = "largest-first";
  HeapConfig heap;  // num_objects above wins
  TrialConfig trial;
};

// one phase: its samples (ms per call) and how many calls made them
struct PhaseCost {
  std::string name;
  std::string group;  // "heap", "rollout", "detail" (re-timed parts of the rollout) or "mujoco"
  std::vector<double> ms;  // one sample per heap (heap phases) or per call
  double total_ms = 0;
};

// one phase of one primitive's actions (approach, grip, lift, held lift, settle): where an
// action's simulated steps go and what a step of that phase costs
struct ActionPhaseCost {
  std::string primitive, phase;
  int actions = 0;   // actions of this primitive
  long steps = 0;    // simulated in this phase, over those actions
  long skipped = 0;  // approach steps not simulated (free space)
  double total_ms = 0;
};

struct ProfileResult {
  std::vector<PhaseCost> phases;               // in table order
  std::vector<ActionPhaseCost> action_phases;  // by primitive, then phase
  int heaps = 0, actions = 0;
  long steps_heap = 0, steps_rollout = 0;
  double wall_s = 0;
  long peak_rss_kb = 0;  // of this process (one worker)
};

// profiles on the calling thread (one worker). Installs MuJoCo's timer callback for the
// duration of the call. progress(done, total) after each heap.
ProfileResult RunProfile(const ObjectSet& objects, const ProfileConfig& config,
                         const std::function<void(int, int)>& progress = {});

nlohmann::json ProfileToJson(const ProfileResult& result, const ProfileConfig& config);
// the table: phase, calls, median ms, p95 ms, total s, share of its group
std::string ProfileTable(const ProfileResult& result);
// the action-phase table: steps per action and ms per step, per primitive and phase
std::string ActionPhaseTable(const ProfileResult& result);

}  // namespace mechsearch
