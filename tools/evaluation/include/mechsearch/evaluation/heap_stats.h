// Heap statistics over many heaps per size: how hidden the target starts, how many objects
// are mostly hidden or rest on another, how far objects travel from their drop point (per
// shape family), how many touch a wall, how high the pile is; and a montage of previews.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "mechsearch/base/statistics.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_statistics.h"

namespace mechsearch {

// first quartile, median, third quartile
struct Quartiles {
  double q1 = 0, median = 0, q3 = 0;
};
Quartiles QuartilesOf(const std::vector<double>& values);

// how far objects of one family came to rest from their drop point, m
struct DriftStats {
  int objects = 0;
  double median = 0, p90 = 0;
};

// the statistics of the heaps of one size. Copyable, movable.
struct HeapSizeStats {
  int num_objects = 0;
  int heaps = 0;                  // measured heaps
  int failed = 0;                 // heaps that blew up in every attempt (not measured)
  Quartiles target_visible;       // the target's visible fraction at the start
  double target_hidden = 0;       // share of heaps whose target is under kHiddenFraction
  double target_under_half = 0;   // share of heaps whose target is under half visible
  MeanEstimate target_occluders;  // objects over the target from the camera, per heap
  Quartiles under_half_visible;   // objects per heap under half visible
  Quartiles on_object;            // objects per heap resting on another object
  double wall_share = 0;          // share of in-bin objects touching a wall
  Quartiles height;               // m, the pile's highest point above the floor
  DriftStats drift;               // every in-bin object
  std::map<std::string, DriftStats> drift_by_family;
  Quartiles seconds_per_heap;  // generation wall time (load, compile, drop, settle, render)
};

// the statistics of measured heaps of one size (heaps that failed are counted apart)
HeapSizeStats SummarizeHeaps(int num_objects, const std::vector<HeapMeasure>& heaps,
                             const std::vector<double>& seconds, int failed);

// one preview of the montage: a heap's colour image with its target outlined
struct HeapPreview {
  cv::Mat rgb;  // CV_8UC3, RGB order
  std::string caption;
};

struct HeapStatsOptions {
  std::vector<int> sizes = {10, 15, 20};
  int heaps = 200;    // per size
  uint64_t seed = 0;  // heap i of size N is the study's heap: BenchHeapSeed(seed, N, i)
  int workers = 1;
  int previews = 0;                        // heaps to preview, taken in turn from each size
  std::function<void(int, int)> progress;  // (done, total), from the calling thread
};

struct HeapStatsResult {
  std::vector<HeapSizeStats> sizes;
  std::vector<HeapPreview> previews;
  std::vector<std::string> notes;  // failed heaps, with the reason
  double wall_s = 0;
};

// generates and measures heaps of every size on `workers` threads. The figures are a pure
// function of (objects, config, options) for any worker count; only timings vary.
HeapStatsResult RunHeapStats(const ObjectSet& objects, const HeapConfig& config,
                             const HeapStatsOptions& options);

// the figures as JSON, and as the table the command prints
nlohmann::json HeapStatsJson(const HeapStatsResult& result);
std::string HeapStatsTable(const HeapStatsResult& result);

// the pile targets at N = 15 (median target visible fraction <= 0.10, >= 40% of targets
// fully hidden, medians of >= 5 objects under half visible and >= 5 resting on another),
// one line each with its figure and whether it is met; empty without N = 15
std::vector<std::string> PileTargetLines(const HeapStatsResult& result);

// the previews in a grid of `columns`, each scaled to `cell_width` pixels wide, captioned
cv::Mat HeapMontage(const std::vector<HeapPreview>& previews, int columns = 4,
                    int cell_width = 320);

}  // namespace mechsearch
