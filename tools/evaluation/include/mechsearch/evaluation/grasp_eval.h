// Grasp evaluation: plan actions on objects of random heaps, execute each from the same
// saved state, and measure how well the planners' qualities predict physical success.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/observation.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/policies/quality_calibration.h"
#include "mechsearch/policies/seed_simulator.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

struct GraspEvalConfig {
  HeapConfig heap;  // heap.num_objects objects per heap
  int heaps = 200;
  uint64_t seed = 0;
  std::vector<Primitive> primitives = {Primitive::kSuction, Primitive::kParallelJaw,
                                       Primitive::kPush};
  int objects_per_heap =
      8;  // random visible objects planned on per heap (8: ~250 jaw trials per 200 heaps)
  int min_visible_pixels = 150;
  int workers = 1;
  PlannerConfig planner;
  ExecutionConfig execution;
  // seed: full-state grasp planners and wrench-space rollouts (pushes are the same)
  SimulatorMode simulator = SimulatorMode::kPhysical;
  SeedSimulatorConfig seed_simulator;
  std::filesystem::path show_dir;  // non-empty: one picture per trial here
  int show_limit = 60;
};

// the evaluation of a simulation configuration: its heap, planners, execution and simulator
// (the command's --config); the rest at its defaults
GraspEvalConfig GraspEvalConfigFrom(const SimulationConfig& config);

// one planned-and-executed action. Value type.
struct GraspTrial {
  uint64_t heap_seed = 0;
  int heap_index = 0;
  int object = -1;
  std::string object_name;  // the object model's name in the set
  std::string object_family;
  Primitive primitive = Primitive::kSuction;
  bool planned = false;
  double quality = 0;
  bool success = false;  // grasps: lifted out; pushes: moved toward free space
  std::string reason;    // no action, or the failure cause
  double plan_ms = 0;
  int steps = 0;
  double execute_s = 0;
  double push_gain = 0;  // pushes: gain in distance to the nearest other object, m
  SealLoad seal;         // suction in the physical mode: the seal's load and what ended it
};

struct PrimitiveSummary {
  Primitive primitive = Primitive::kSuction;
  int planned = 0, executed = 0, succeeded = 0, no_action = 0;
  double auc = -1;  // ROC AUC of quality predicting success (-1: one class empty)
  std::vector<int> decile_trials = std::vector<int>(10, 0);
  std::vector<int> decile_successes = std::vector<int>(10, 0);
  double plan_ms_median = 0, plan_ms_p95 = 0;
  double steps_median = 0, execute_s_median = 0;
};

struct GraspEvalResult {
  std::vector<GraspTrial> trials;
  std::vector<PrimitiveSummary> summaries;
  double wall_seconds = 0;
  int heaps_failed = 0;
};

// runs the evaluation; progress(done, total) from the calling thread. Deterministic for
// any number of workers.
GraspEvalResult RunGraspEval(const ObjectSet& objects, const GraspEvalConfig& config,
                             const std::function<void(int, int)>& progress = {});

// the planned grasps of one primitive as outcomes to fit a quality calibration to: a grasp
// that was planned and could not be executed counts as one that did not hold
std::vector<GraspOutcome> GraspOutcomes(const GraspEvalResult& result, Primitive primitive);

// a seal's load as JSON (null when no seal formed)
nlohmann::json SealLoadJson(const SealLoad& load);

nlohmann::json GraspEvalToJson(const GraspEvalResult& result, const GraspEvalConfig& config);
// the tables the command prints: per primitive, then success by quality decile
std::string GraspEvalText(const GraspEvalResult& result, const GraspEvalConfig& config);

// a picture of a planned action: depth in false colour, the goal mask outlined, the
// action drawn (suction cup circle and approach, jaw axis and fingers, push arrow)
cv::Mat DrawAction(const Observation& obs, const cv::Mat& goal_mask, const Action& action,
                   const std::string& caption);

}  // namespace mechsearch
