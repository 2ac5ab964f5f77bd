// scaling: the cost of heap generation by heap size and by convex hulls per object (compile,
// drop and settle, render), and the depth + mask frame rate, on one core (docs/scaling.md).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

struct ScalingConfig {
  std::vector<int> sizes = {10, 15, 20};  // each measured
  int heaps = 20;                         // per size, seeds seed, seed + 1, ...
  int frames = 200;                       // depth + mask renders of the last heap of a size
  uint64_t seed = 1000;
};

// the medians of one heap size, ms
struct ScalingSize {
  int num_objects = 0;
  double median_total_ms = 0, p95_total_ms = 0, median_build_ms = 0, median_compile_ms = 0,
         median_settle_ms = 0, median_render_ms = 0, median_steps = 0;
  int heaps_retried = 0;  // heaps whose first attempt blew up
  double depth_mask_fps = 0;
};

// the step cost of the heaps of one size with hulls_from..hulls_to hulls per object
struct ScalingHullBin {
  int num_objects = 0, hulls_from = 0, hulls_to = 0, heaps = 0;
  double median_step_ms = 0;
};

struct ScalingResult {
  ScalingConfig config;
  std::string renderer, platform;         // GL_RENDERER and the EGL platform
  int width = 0, height = 0;              // of the camera
  std::vector<ScalingSize> sizes;         // in config.sizes' order
  std::vector<ScalingHullBin> hull_bins;  // by size (ascending), then hulls
};

// generates and times the heaps of each size over `base` on the calling thread (one renderer);
// `progress` (heaps done, heaps in all) after each heap. Throws std::runtime_error for a heap
// that blew up in every attempt.
ScalingResult RunScaling(const ObjectSet& objects, const HeapConfig& base,
                         const ScalingConfig& config,
                         const std::function<void(int, int)>& progress = {});

// the figures as JSON and as the tables the command prints
nlohmann::json ScalingJson(const ScalingResult& result);
std::string ScalingText(const ScalingResult& result);
// the two plots: cost by heap size, and step cost by hulls per object (bins of >= 3 heaps)
cv::Mat ScalingHeapSizePlot(const ScalingResult& result);
cv::Mat ScalingHullsPlot(const ScalingResult& result);

}  // namespace mechsearch
