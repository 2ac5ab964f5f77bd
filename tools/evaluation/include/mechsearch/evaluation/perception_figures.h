// The figures of `eval perception` from its heaps: mask AP/AR and target recognition per heap
// size and over all, recognition by the target's visible fraction, AP against depth noise
// and per-frame times; as JSON and as the text the command prints.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/evaluation/perception_eval.h"

namespace mechsearch {

// the figures of the heaps of one size ("all": every size)
struct PerceptionSizeFigures {
  std::string num_objects;  // "10", ..., or "all"
  int heaps = 0;            // that did not fail
  ApSummary ours, ours_depth_only, clustering;
  RecognitionSummary recognition_gt_masks, recognition_our_masks;
};

// mask AP at one depth-noise level, over every size
struct NoiseLevelFigures {
  double sigma_m = 0;
  ApSummary ours, clustering;
};

// one step's time per frame, each measured on one worker thread
struct FrameTime {
  double median_ms = 0, p95_ms = 0;
  int frames = 0;
};

// Copyable, movable.
struct PerceptionEvalResult {
  PerceptionEvalConfig config;        // as it ran (jobs, sizes and the recogniser resolved)
  std::vector<HeapPerception> heaps;  // in heap order, failed ones with their error
  int failed = 0;                     // heaps that failed to generate, left out of the figures
  std::vector<PerceptionSizeFigures> sizes;  // each of config.sizes, then "all"
  std::vector<VisibilityBin> by_visibility;  // first view and search views
  VisibilityBin at_least_quarter_visible, all_views;
  std::vector<NoiseLevelFigures> noise_sweep;  // config.noise_sigma, then the sweep; empty
                                               // without a sweep
  FrameTime segmentation, segmentation_depth_only, recognition, segmentation_plus_recognition,
      clustering;
  double wall_s = 0;
};

// the figures of evaluated heaps (EvaluatePerception's, with `config`): a pure function of them
PerceptionEvalResult SummarizePerception(const PerceptionEvalConfig& config,
                                         std::vector<HeapPerception> heaps, double wall_s);

// generates, renders and evaluates the heaps (EvaluatePerception) and summarises them.
// `progress` (done, total) is called from the calling thread.
PerceptionEvalResult RunPerceptionEval(const ObjectSet& objects, const PerceptionEvalConfig& config,
                                       const std::function<void(int, int)>& progress = {});

// the figures as JSON (per_heap included), and as the tables the command prints
nlohmann::json PerceptionEvalJson(const PerceptionEvalResult& result);
std::string PerceptionEvalText(const PerceptionEvalResult& result);

}  // namespace mechsearch
