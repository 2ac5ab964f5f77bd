// Perception evaluation against the renderer's ground truth: COCO-style mask AP/AR for the
// segmenters, precision/recall/ROC AUC for target recognition, and per-frame timings.
#pragma once

#include "mechsearch/base/statistics.h"  // RocAuc, Quantile

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/perception/segmentation.h"
#include "mechsearch/perception/sensor_noise.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

// IoU thresholds 0.50:0.05:0.95, as COCO
constexpr int kIouThresholds = 10;
inline double IouThreshold(int t) { return 0.5 + 0.05 * t; }

// the outcome of matching one image's detections to its ground truth, per IoU threshold
struct ImageMatches {
  int num_gt = 0;                                // ground-truth instances not ignored
  std::vector<double> scores;                    // per detection
  std::vector<std::vector<signed char>> status;  // [threshold][detection]: 1 TP, 0 FP, -1 ignored
};

// IoU of every prediction with every ground-truth instance: iou[p][g] (p, g 0-based)
std::vector<std::vector<double>> MaskIous(const cv::Mat& pred_labels, int pred_count,
                                          const cv::Mat& gt_labels, int gt_count,
                                          std::vector<int>* gt_areas = nullptr);

// COCO's per-image greedy matching (detections by descending score, each to the unmatched
// ground truth of highest IoU). Ground-truth instances smaller than min_gt_area pixels are
// "ignored" (COCO's area-range rule): a detection matched to one counts neither way.
// gt_labels: CV_16UC1 or CV_32SC1 ids 1..gt_count (the renderer's modal image).
ImageMatches MatchInstances(const Segmentation& pred, const cv::Mat& gt_labels, int gt_count,
                            int min_gt_area);

struct ApSummary {
  double ap = 0, ap50 = 0, ap75 = 0;  // percent; -1 when there is no ground truth
  double ar = 0;                      // percent, at most max_dets detections per image
  int images = 0, gt = 0, detections = 0;
};
// COCO AP (101-point interpolated precision) and AR averaged over the IoU thresholds
ApSummary CocoMaskAp(const std::vector<const ImageMatches*>& images, int max_dets = 100);

// area under the ROC curve of scores for positives vs negatives (ties count half); -1 if

// segmenter parameters adapted to depth noise of standard deviation sigma (m)
SegmentationParams SegmentationParamsForNoise(double sigma, SegmentationParams base = {});
ClusteringParams ClusteringParamsForNoise(double sigma);

struct PerceptionEvalConfig {
  HeapConfig heap;                        // drop protocol, bin, camera (num_objects from sizes)
  std::vector<int> sizes = {10, 15, 20};  // heap sizes, assigned round-robin
  int heaps = 500;                        // in all
  uint64_t first_seed = 0;
  int jobs = 1;
  int k_views = 8;                  // target images per heap, at rest
  int k_tilted = 24;                // and turned at random (TargetViewParams::tilted)
  double noise_sigma = 0.0;         // m; > 0 also turns on dropout at steep angles and edges
  std::vector<double> noise_sweep;  // m; extra noise levels for AP vs noise
  DepthNoiseParams noise;           // shape of the noise (sigma is taken from the levels)
  RecognitionParams recognition;
  SegmentationParams segmentation;  // ours ("ours_depth": the same without the colour cues)
  int min_gt_area = 100;            // px: smaller ground-truth masks are ignored
  double target_share = 0.5;  // a predicted mask "is" the target when this share of it lies on it
  // views along a search after the first: each time the largest visible object that is not
  // the target leaves the bin (Largest-First with perfect grasps) and the heap settles, so
  // the target is recognised at every stage of uncovering, not only at the start
  int search_views = 3;
  // the first `pictures` heaps' first views as PNGs in pictures_dir (RGB | truth | ours)
  int pictures = 0;
  std::string pictures_dir;
};

// recognition on one view of a heap, on our predicted masks
struct RecognitionView {
  int removed = 0;             // objects taken out before this view
  double target_visible = 0;   // the target's modal / amodal pixels in this view
  bool target_masked = false;  // one of our masks is the target (target_share of it on it)
  bool chosen = false;         // the best mask is above the threshold
  bool correct = false;        // ... and it is a target mask
  double target_conf = -1;     // the best confidence of a target mask (-1: none)
  double best_other_conf = 0;  // the best confidence of the other masks
  double recognize_ms = 0;
};

// everything measured on one heap
struct HeapPerception {
  uint64_t seed = 0;
  int num_objects = 0;
  std::string error;  // non-empty: the heap failed and is left out
  // per noise level (0: the main level, then the sweep): our segmenter as the RGB-D loop
  // runs it (with the colour cues), the same from depth alone, and the clustering baseline
  std::vector<ImageMatches> ours, ours_depth, baseline;
  // recognition on ground-truth masks (objects of at least min_gt_area pixels)
  std::vector<double> gt_conf;
  std::vector<char> gt_is_target;
  // recognition on our predicted masks (main noise level); a mask is the target when most
  // of its pixels lie on the target's modal mask
  std::vector<double> pred_conf;
  std::vector<char> pred_is_target;
  double target_visible = 0;  // modal / amodal of the target
  // the first view and the search views after it (PerceptionEvalConfig::search_views)
  std::vector<RecognitionView> views;
  // timings on this frame, ms (one worker thread)
  double segment_ms = 0, depth_segment_ms = 0, cluster_ms = 0, recognize_ms = 0;
};

// generates, renders and evaluates config.heaps heaps on config.jobs threads (one renderer
// each); the result is in heap order and identical for any number of jobs (timings aside).
std::vector<HeapPerception> EvaluatePerception(const ObjectSet& objects,
                                               const PerceptionEvalConfig& config,
                                               const std::function<void(int, int)>& progress = {});

// the recogniser's decision figures at threshold t: the best mask is chosen when above t
struct RecognitionSummary {
  int heaps = 0;
  int target_visible = 0;  // heaps whose target has a (ground-truth or matched) mask
  int chosen = 0, correct = 0;
  double precision = 0, recall = 0;  // correct / chosen, correct / target_visible
  double auc = 0;                    // masks: target vs the rest
  double recall_half_visible = 0;    // recall on heaps whose target is at least half visible
  int half_visible = 0;
};
// (the best mask is chosen as RecognizeTarget chooses, TakesBestAsTarget)
RecognitionSummary SummarizeRecognition(const std::vector<const HeapPerception*>& heaps,
                                        bool ground_truth_masks, const RecognitionParams& params);

// recognition over the views of the heaps by the target's visible fraction: fully hidden
// (no pixel), then 0-25%, 25-50%, 50-75% and 75-100%
struct VisibilityBin {
  double from = 0, to = 0;  // visible fraction; from = to = 0: fully hidden
  int views = 0, target_masked = 0, chosen = 0, correct = 0;
  int wrong = 0;  // a mask was chosen that is not the target
  // correct / views, correct / target_masked, correct / chosen, wrong / views
  double recall = 0, recall_masked = 0, precision = 0, wrong_rate = 0;
};
std::vector<VisibilityBin> RecognitionByVisibility(const std::vector<const HeapPerception*>& heaps);
// the same figures over every view with at least `min_visible` of the target visible
VisibilityBin RecognitionAtLeast(const std::vector<const HeapPerception*>& heaps,
                                 double min_visible);

}  // namespace mechsearch
