// MuJoCo and Bullet drop the same heaps: physics wall time and settle quality side by side,
// one core (`mechsearch peer`, docs/peer_bullet.md).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/peer/bullet_heap.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

struct PeerConfig {
  int heaps = 50;        // seeds seed, seed + 1, ...
  uint64_t seed = 1000;  // of the first heap
  BulletOptions bullet;
};

// one engine on one heap
struct PeerHeapSide {
  std::string error;  // non-empty: the heap failed every attempt
  double ms = 0;      // timed physics (PeerResult::kTimed)
  int attempt = 0;    // attempts that blew up before this one
  double penetration_mm = 0, time_to_rest_s = 0;
  int in_bin = 0;  // objects left inside the bin
};

struct PeerHeap {
  uint64_t seed = 0;
  PeerHeapSide mujoco, bullet;
};

// one engine's figures over the heaps that did not fail
struct EngineFigures {
  std::string engine;
  int heaps = 0, failed = 0;
  double heaps_per_s = 0, median_ms = 0, p95_ms = 0;
  double median_max_penetration_mm = 0, max_penetration_mm = 0;
  double mean_objects_in_bin = 0, median_time_to_rest_s = 0;
  int heaps_all_in_bin = 0, heaps_settle_capped = 0, heaps_retried = 0;
};

struct PeerResult {
  // what each engine's time covers
  static constexpr const char* kTimed =
      "mujoco: wall of Generate minus sampling/loading and target render; bullet: shapes, "
      "world, drops and settle";
  PeerConfig config;
  HeapConfig heap;  // num_objects and physics as run
  std::vector<PeerHeap> heaps;
  EngineFigures mujoco, bullet;
  double mujoco_over_bullet = 0;  // heaps/s; 0 when Bullet timed nothing
};

// drops config.heaps heaps of heap.num_objects objects with both engines on the calling
// thread; each engine's objects are loaded before its timed physics. `progress` (done, total).
PeerResult RunPeerComparison(const ObjectSet& objects, const HeapConfig& heap,
                             const PeerConfig& config,
                             const std::function<void(int, int)>& progress = {});

// the figures as JSON (per heap included), and as the table the command prints
nlohmann::json PeerJson(const PeerResult& result);
std::string PeerText(const PeerResult& result);

}  // namespace mechsearch
