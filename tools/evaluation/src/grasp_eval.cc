#include "mechsearch/evaluation/grasp_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "mechsearch/base/random.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/base/text.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/primitive_registry.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/policies/seed_simulator.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/sim/wrench_rollout.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

// distance from object k to the nearest other object in the bin (centres, xy)
double NearestNeighbour(const HeapSim& sim, int k) {
  double best = 1e9;
  for (int j = 0; j < sim.num_objects(); ++j) {
    if (j == k || sim.parked(j)) continue;
    best = std::min(best, (sim.ObjectPosition(j) - sim.ObjectPosition(k)).head<2>().norm());
  }
  return best;
}

// up to cfg.objects_per_heap of the visible objects (at least min_visible_pixels), drawn
// from the heap's seed
std::vector<int> RandomVisibleObjects(const Observation& obs, const GraspEvalConfig& cfg,
                                      uint64_t heap_seed) {
  std::vector<int> visible;
  for (int label : obs.Labels()) {
    if (cv::countNonZero(obs.labels == label) >= cfg.min_visible_pixels)
      visible.push_back(label - 1);
  }
  Rng rng(DeriveSeed(heap_seed, 77));
  for (size_t i = 0; i + 1 < visible.size(); ++i)
    std::swap(visible[i], visible[i + rng.Index(visible.size() - i)]);
  visible.resize(std::min(visible.size(), static_cast<size_t>(cfg.objects_per_heap)));
  return visible;
}

// the picture of one trial's plan and outcome, into cfg.show_dir
void WriteTrialPicture(const GraspEvalConfig& cfg, const Observation& obs, const cv::Mat& mask,
                       const Action& action, const GraspTrial& t) {
  char caption[256];
  std::snprintf(caption, sizeof(caption), "heap %d obj %d %s q=%.2f: %s", t.heap_index,
                t.object + 1, PrimitiveName(t.primitive), t.quality,
                t.success ? "SUCCESS" : (t.reason.empty() ? "failed" : t.reason.c_str()));
  char name[96];
  std::snprintf(name, sizeof(name), "heap%04d_obj%02d_%s.png", t.heap_index, t.object + 1,
                PrimitiveName(t.primitive));
  WritePng(cfg.show_dir / name, DrawAction(obs, mask, action, caption));
}

// every trial of one heap
std::vector<GraspTrial> EvaluateHeap(HeapGenerator& generator, Renderer& renderer,
                                     const GraspEvalConfig& cfg, const GraspTableStore* tables,
                                     int heap_index, int& picture_budget,
                                     std::mutex& picture_mutex) {
  const uint64_t heap_seed = DeriveSeed(cfg.seed, static_cast<uint64_t>(heap_index));
  HeapSim sim(generator.Generate(heap_seed, renderer));
  const SimSnapshot start = sim.Save();
  const PlanningInput input = PlanningInputOf(cfg.simulator);
  Observation obs = OracleObservation(sim, renderer, kRenderRgb);
  if (input == PlanningInput::kFullState) obs.state = &sim;
  const std::vector<int> visible = RandomVisibleObjects(obs, cfg, heap_seed);

  const std::unique_ptr<ActionExecutor> executor =
      MakeActionExecutor(cfg.simulator, cfg.execution, cfg.seed_simulator.rollout);
  std::vector<GraspTrial> trials;
  const PrimitiveRegistry primitives = PrimitiveRegistry::Builtin();
  for (Primitive p : cfg.primitives) {
    const std::unique_ptr<ActionPlanner> planner =
        primitives.MakePlanner(p, PlannerContext{input, cfg.heap.tools, cfg.planner,
                                                 cfg.seed_simulator.rollout.approach, tables});
    for (int object : visible) {
      GraspTrial t;
      t.heap_seed = heap_seed;
      t.heap_index = heap_index;
      t.object = object;
      t.object_name = sim.scene().spec.objects[static_cast<size_t>(object)].model->name;
      t.object_family = sim.scene().spec.objects[static_cast<size_t>(object)].model->family;
      t.primitive = p;
      const cv::Mat mask = obs.Mask(object + 1);
      // every action is planned and executed on the same saved heap (the full-state planners
      // read it)
      sim.Restore(start);
      const auto t0 = Clock::now();
      const Action action =
          planner->Plan(obs, mask,
                        DeriveSeed(heap_seed, 1000 + 10 * static_cast<uint64_t>(object) +
                                                  static_cast<uint64_t>(p)));
      t.plan_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      t.planned = action.valid;
      t.quality = action.valid ? action.quality : 0.0;
      if (!action.valid) {
        t.reason = action.reason;
        trials.push_back(t);
        continue;
      }
      const double before = NearestNeighbour(sim, object);
      // the physical mode executes with the robot's pose error (seeded per object and primitive)
      const ActionOutcome outcome =
          executor->Execute(sim, action, object,
                            DeriveSeed(heap_seed, 5000 + 10 * static_cast<uint64_t>(object) +
                                                      static_cast<uint64_t>(p)));
      t.seal = outcome.seal;
      t.steps = outcome.steps;
      t.execute_s = outcome.wall_seconds;
      t.reason = outcome.reason.empty() ? action.reason : outcome.reason + " | " + action.reason;
      if (p == Primitive::kPush) {
        const bool stayed = !sim.parked(object);
        t.push_gain = stayed ? NearestNeighbour(sim, object) - before : 0.0;
        t.success = outcome.executed && stayed && t.push_gain > 0.005;
      } else {
        t.success = outcome.success;
      }
      // a picture of the plan and its outcome
      if (!cfg.show_dir.empty()) {
        std::lock_guard<std::mutex> lock(picture_mutex);
        if (picture_budget > 0) {
          --picture_budget;
          WriteTrialPicture(cfg, obs, mask, action, t);
        }
      }
      trials.push_back(t);
    }
  }
  return trials;
}

}  // namespace

GraspEvalResult RunGraspEval(const ObjectSet& objects, const GraspEvalConfig& cfg,
                             const std::function<void(int, int)>& progress) {
  const auto start = Clock::now();
  CheckSimulationConfig(cfg.heap, cfg.simulator);
  if (!cfg.show_dir.empty()) std::filesystem::create_directories(cfg.show_dir);
  std::vector<std::vector<GraspTrial>> per_heap(static_cast<size_t>(cfg.heaps));
  std::vector<char> failed(static_cast<size_t>(cfg.heaps), 0);
  std::mutex picture_mutex;
  int picture_budget = cfg.show_limit;
  // the seed's simulator: the grasp tables, shared by the workers
  const std::unique_ptr<GraspTableStore> tables =
      MakeGraspTableStore(objects, cfg.simulator, cfg.seed_simulator, cfg.heap.tools);
  // each worker owns its generator and renderer (one GL context per thread); a heap that
  // fails is counted
  struct Worker {
    HeapGenerator generator;
    Renderer renderer;
    Worker(const ObjectSet& o, const HeapConfig& c) : generator(o, c) {}
  };
  WorkerPoolOptions pool;
  pool.workers = cfg.workers;
  pool.progress = progress;
  ParallelFor(
      cfg.heaps, pool, [&](int) { return std::make_unique<Worker>(objects, cfg.heap); },
      [&](std::unique_ptr<Worker>& w, int h) {
        try {
          per_heap[static_cast<size_t>(h)] = EvaluateHeap(
              w->generator, w->renderer, cfg, tables.get(), h, picture_budget, picture_mutex);
        } catch (const std::runtime_error&) {
          failed[static_cast<size_t>(h)] = 1;
        }
      });

  GraspEvalResult result;
  for (size_t h = 0; h < per_heap.size(); ++h) {
    result.heaps_failed += failed[h];
    result.trials.insert(result.trials.end(), per_heap[h].begin(), per_heap[h].end());
  }
  // per primitive: AUC over executed trials, success by quality decile, costs
  for (Primitive p : cfg.primitives) {
    PrimitiveSummary s;
    s.primitive = p;
    std::vector<double> scores, plan_ms, steps, exec_s;
    std::vector<char> labels;
    for (const GraspTrial& t : result.trials) {
      if (t.primitive != p) continue;
      plan_ms.push_back(t.plan_ms);
      if (!t.planned) {
        ++s.no_action;
        continue;
      }
      ++s.planned;
      ++s.executed;
      s.succeeded += t.success;
      scores.push_back(t.quality);
      labels.push_back(t.success);
      const int decile = std::clamp(static_cast<int>(t.quality * 10), 0, 9);
      ++s.decile_trials[static_cast<size_t>(decile)];
      s.decile_successes[static_cast<size_t>(decile)] += t.success;
      steps.push_back(t.steps);
      exec_s.push_back(t.execute_s);
    }
    s.auc = RocAuc(scores, labels);
    s.plan_ms_median = Median(plan_ms);
    s.plan_ms_p95 = Quantile(plan_ms, 0.95);
    s.steps_median = Median(steps);
    s.execute_s_median = Median(exec_s);
    result.summaries.push_back(s);
  }
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

std::vector<GraspOutcome> GraspOutcomes(const GraspEvalResult& result, Primitive primitive) {
  std::vector<GraspOutcome> out;
  for (const GraspTrial& t : result.trials) {
    if (t.primitive == primitive && t.planned) out.push_back({t.quality, t.success});
  }
  return out;
}

nlohmann::json SealLoadJson(const SealLoad& l) {
  if (!l.measured) return nullptr;
  return {{"limit", SealLimitName(l.limit)},
          {"binding", SealLimitName(l.binding)},
          {"utilisation", l.utilisation},
          {"pull_n", l.pull},
          {"shear_n", l.shear},
          {"bending_nm", l.bending},
          {"torsion_nm", l.torsion},
          {"lever_m", l.lever},
          {"tilt_rad", l.tilt},
          {"weight_n", l.weight},
          {"neighbours", l.neighbours},
          {"neighbour_force_n", l.neighbour_force},
          {"penetration_m", l.penetration},
          {"lift_height_m", l.lift_height}};
}

GraspEvalConfig GraspEvalConfigFrom(const SimulationConfig& config) {
  GraspEvalConfig cfg;
  cfg.heap = config.heap;
  cfg.planner = config.trial.planner;
  cfg.execution = config.trial.execution;
  cfg.simulator = config.trial.simulator;
  cfg.seed_simulator = config.trial.seed_simulator;
  return cfg;
}

nlohmann::json GraspEvalToJson(const GraspEvalResult& r, const GraspEvalConfig& cfg) {
  nlohmann::json prims = nlohmann::json::array();
  for (const PrimitiveSummary& s : r.summaries) {
    nlohmann::json deciles = nlohmann::json::array();
    for (int d = 0; d < 10; ++d) {
      const int n = s.decile_trials[static_cast<size_t>(d)];
      deciles.push_back(
          {{"quality_from", d / 10.0},
           {"quality_to", (d + 1) / 10.0},
           {"trials", n},
           {"success_rate",
            n ? nlohmann::json(static_cast<double>(s.decile_successes[static_cast<size_t>(d)]) / n)
              : nlohmann::json()}});
    }
    prims.push_back(
        {{"primitive", PrimitiveName(s.primitive)},
         {"planned", s.planned},
         {"no_action", s.no_action},
         {"succeeded", s.succeeded},
         {"success_rate", s.planned ? static_cast<double>(s.succeeded) / s.planned : 0.0},
         {"roc_auc", s.auc},
         {"deciles", deciles},
         {"plan_ms_median", s.plan_ms_median},
         {"plan_ms_p95", s.plan_ms_p95},
         {"execution_steps_median", s.steps_median},
         {"execution_seconds_median", s.execute_s_median}});
  }
  nlohmann::json trials = nlohmann::json::array();
  for (const GraspTrial& t : r.trials) {
    trials.push_back({{"heap", t.heap_index},
                      {"heap_seed", t.heap_seed},
                      {"object", t.object},
                      {"object_name", t.object_name},
                      {"object_family", t.object_family},
                      {"primitive", PrimitiveName(t.primitive)},
                      {"planned", t.planned},
                      {"quality", t.quality},
                      {"success", t.success},
                      {"reason", t.reason},
                      {"plan_ms", t.plan_ms},
                      {"steps", t.steps},
                      {"push_gain_m", t.push_gain},
                      {"seal", SealLoadJson(t.seal)}});
  }
  return {{"heaps", cfg.heaps},
          {"simulator", SimulatorModeName(cfg.simulator)},
          {"num_objects", cfg.heap.num_objects},
          {"seed", cfg.seed},
          {"objects_per_heap", cfg.objects_per_heap},
          {"heaps_failed", r.heaps_failed},
          {"wall_seconds", r.wall_seconds},
          {"execution", cfg.execution},
          {"planner", cfg.planner},  // quality is the calibrated one where it is calibrated
          {"heap", cfg.heap},
          {"primitives", prims},
          {"trials", trials}};
}

cv::Mat DrawAction(const Observation& obs, const cv::Mat& goal_mask, const Action& a,
                   const std::string& caption) {
  cv::Mat img = ColorizeDepth(obs.depth);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(goal_mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(img, contours, -1, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  auto px = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector2d uv = obs.camera.Project(obs.camera.world_from_camera.inverse() * w);
    return cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  };
  const cv::Scalar ink(255, 0, 255);
  if (a.valid) {
    switch (a.primitive) {
      case Primitive::kSuction: {
        const int r = std::max(
            2, static_cast<int>(
                   0.0075 * obs.camera.fx /
                   std::max(0.3, obs.camera.world_from_camera.translation().z() - a.position.z())));
        cv::circle(img, px(a.position), r, ink, 2, cv::LINE_AA);
        cv::arrowedLine(img, px(a.position - 0.05 * a.direction), px(a.position), ink, 1,
                        cv::LINE_AA);
        break;
      }
      case Primitive::kParallelJaw: {
        const Eigen::Vector3d half = 0.5 * (a.width + 0.01) * a.direction;
        const Eigen::Vector3d across(-a.direction.y(), a.direction.x(), 0);
        cv::line(img, px(a.position - half), px(a.position + half), ink, 2, cv::LINE_AA);
        for (int s : {-1, 1}) {
          const Eigen::Vector3d f = a.position + s * half;
          cv::line(img, px(f - 0.01 * across), px(f + 0.01 * across), ink, 3, cv::LINE_AA);
        }
        break;
      }
      case Primitive::kPush:
        cv::arrowedLine(img, px(a.position), px(a.end), ink, 2, cv::LINE_AA, 0, 0.15);
        break;
    }
  }
  cv::rectangle(img, {0, 0, img.cols, 22}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(img, caption, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return img;
}

std::string GraspEvalText(const GraspEvalResult& r, const GraspEvalConfig& cfg) {
  std::string out;
  AppendFormat(out,
               "eval grasps: %d heaps of %d objects, %d objects per heap, %.1f s wall (%d heaps "
               "failed)\n",
               cfg.heaps, cfg.heap.num_objects, cfg.objects_per_heap, r.wall_seconds,
               r.heaps_failed);
  AppendFormat(out, "%-8s %7s %9s %8s %8s %7s %10s %10s %9s\n", "prim", "planned", "no_action",
               "success", "rate", "AUC", "plan_ms", "plan_p95", "exec_s");
  for (const PrimitiveSummary& s : r.summaries) {
    AppendFormat(out, "%-8s %7d %9d %8d %8.3f %7.3f %10.2f %10.2f %9.3f\n",
                 PrimitiveName(s.primitive), s.planned, s.no_action, s.succeeded,
                 s.planned ? static_cast<double>(s.succeeded) / s.planned : 0.0, s.auc,
                 s.plan_ms_median, s.plan_ms_p95, s.execute_s_median);
  }
  AppendFormat(out, "success rate by quality decile (trials in brackets):\n");
  for (const PrimitiveSummary& s : r.summaries) {
    AppendFormat(out, "  %-8s", PrimitiveName(s.primitive));
    for (int d = 0; d < 10; ++d) {
      const int n = s.decile_trials[static_cast<size_t>(d)];
      if (n)
        AppendFormat(out, " %.1f:%.2f(%d)", d / 10.0,
                     static_cast<double>(s.decile_successes[static_cast<size_t>(d)]) / n, n);
    }
    AppendFormat(out, "\n");
  }
  return out;
}

}  // namespace mechsearch
