// mechsearch eval grasps: how well each planner's quality predicts physical success
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/evaluation/grasp_eval.h"

namespace mechsearch::cli {

// eval perception and target-images, in perception_cmd.cc
void RegisterPerceptionEvalCommands(CLI::App& app, CLI::App* eval);

namespace {

// a fit is of the planners' own qualities, in the physical mode
void RequireUncalibrated(const SimulationConfig& config, bool simulator_given,
                         const std::string& simulator, const std::vector<std::string>& primitives) {
  const bool grasps = std::any_of(primitives.begin(), primitives.end(),
                                  [](const std::string& p) { return p != "push"; });
  if (!grasps)
    throw CLI::ValidationError("--fit-calibration", "needs suction or jaw among --primitive");
  const SimulatorMode mode =
      simulator_given ? ParseSimulatorMode(simulator) : config.trial.simulator;
  if (PlanningInputOf(mode) != PlanningInput::kImages)
    throw CLI::ValidationError("--fit-calibration",
                               "fits the image planners of the physical mode; the seed's "
                               "simulator plans from its grasp tables");
  if (!config.trial.planner.suction_calibration.identity() ||
      !config.trial.planner.jaw_calibration.identity())
    throw CLI::ValidationError(
        "--fit-calibration",
        "fits the planners' own qualities, but trial.planner.suction_calibration or "
        "jaw_calibration is set: pass a configuration that empties both, such as "
        "docs/physical_mode/configs/uncalibrated.json");
}

// writes the fitted calibrations as a configuration file and prints their knots
void WriteCalibration(const std::string& path, const std::vector<GraspOutcome>& suction,
                      const std::vector<GraspOutcome>& jaw, int min_block) {
  nlohmann::json planner = nlohmann::json::object();
  for (const auto& [key, outcomes] :
       {std::pair{"suction_calibration", &suction}, std::pair{"jaw_calibration", &jaw}}) {
    // a gripper not evaluated keeps the calibration it has
    if (outcomes->empty()) {
      std::printf("%s: no planned grasps, left out of the file (the default stays)\n", key);
      continue;
    }
    const QualityCalibration c = FitQualityCalibration(*outcomes, min_block);
    if (c.quality.size() < 2)
      std::fprintf(stderr,
                   "warning: %s has one knot from %zu grasps (fewer than twice "
                   "--calibration-block): a constant, which ranks no grasp above another\n",
                   key, outcomes->size());
    planner[key] = c;
    std::printf("%s from %zu planned grasps, %zu knots (quality -> held):", key, outcomes->size(),
                c.quality.size());
    for (size_t k = 0; k < c.quality.size(); ++k)
      std::printf(" %.3f->%.3f", c.quality[k], c.success[k]);
    std::printf("\n");
  }
  if (planner.empty())
    throw std::runtime_error("--fit-calibration: no suction or jaw grasp was planned to fit");
  WriteFileAtomic(path, nlohmann::json{{"trial", {{"planner", planner}}}}.dump(2) + "\n");
  std::printf("wrote %s\n", path.c_str());
}

struct GraspEvalArgs {
  std::string sizes = "15";
  int heaps = 200;
  uint64_t seed = 0;
  std::vector<std::string> primitives = {"suction", "jaw", "push"};
  int objects_per_heap = 8;
  int jobs = 0;
  std::string objects, json, show, config, simulator = "physical";
  int show_limit = 60;
  std::string fit_calibration;
  int calibration_block = 30;
  bool cmd_simulator_given = false;
};

void AddGraspEvalOptions(CLI::App* cmd, GraspEvalArgs& a) {
  AddSizesOption(
      cmd, a.sizes,
      "each size is evaluated on --heaps heaps (JSON: one object, or a list of one per size)");
  cmd->add_option("--heaps", a.heaps, "Heaps per size")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "Base seed of the heaps")->capture_default_str();
  cmd->add_option("--primitive", a.primitives, "Primitives to evaluate (suction, jaw, push)")
      ->delimiter(',')
      ->check(CLI::IsMember({"suction", "jaw", "parallel-jaw", "push"}))
      ->capture_default_str();
  cmd->add_option("--objects-per-heap", a.objects_per_heap, "Random visible objects per heap")
      ->check(CLI::Range(1, kMaxHeapObjects))
      ->capture_default_str();
  AddJobsOption(cmd, a.jobs);
  AddObjectsOption(cmd, a.objects);
  AddConfigOption(cmd, a.config);
  AddSimulatorOption(cmd, a.simulator);
  cmd->add_option("--json", a.json, "Write the figures to this JSON file");
  cmd->add_option("--show", a.show, "Write a picture of each planned action into this folder");
  cmd->add_option("--show-limit", a.show_limit, "At most this many pictures")
      ->capture_default_str();
  cmd->add_option("--fit-calibration", a.fit_calibration,
                  "Fit each grasp planner's quality to the fraction of its grasps that held, "
                  "pooled over the sizes, and write it as a configuration file "
                  "(trial.planner.*_calibration); the planners must be uncalibrated "
                  "(docs/physical_mode/configs/uncalibrated.json)");
  CLI::Option* fit_option = cmd->get_option("--fit-calibration");
  cmd->add_option("--calibration-block", a.calibration_block,
                  "Fewest grasps behind each knot of a fitted calibration")
      ->check(CLI::Range(1, 1000000))
      ->needs(fit_option)
      ->capture_default_str();
}

// each size evaluated and printed; the figures written, then the calibration fitted
void RunGraspEvalCommand(GraspEvalArgs& a, CLI::App* cmd) {
  ResolveSizesText(cmd, a.sizes);
  a.cmd_simulator_given = cmd->count("--simulator") > 0;
  ObjectSet set = OpenObjectSet(a.objects);
  const SimulationConfig config = LoadCommandConfig(a.config);
  const bool fit = !a.fit_calibration.empty();
  if (fit) RequireUncalibrated(config, a.cmd_simulator_given, a.simulator, a.primitives);
  std::vector<GraspOutcome> suction_outcomes, jaw_outcomes;
  nlohmann::json per_size = nlohmann::json::array();
  for (const int size : ParseSizes(a.sizes)) {
    GraspEvalConfig cfg = GraspEvalConfigFrom(config);
    if (a.cmd_simulator_given) cfg.simulator = ParseSimulatorMode(a.simulator);
    cfg.heap.num_objects = size;
    cfg.heaps = a.heaps;
    cfg.seed = a.seed;
    cfg.primitives.clear();
    for (const std::string& p : a.primitives) cfg.primitives.push_back(ParsePrimitive(p));
    cfg.objects_per_heap = a.objects_per_heap;
    cfg.workers = ResolveJobs(a.jobs);
    cfg.show_dir = a.show;
    cfg.show_limit = a.show_limit;
    const auto start = std::chrono::steady_clock::now();
    GraspEvalResult r = RunGraspEval(set, cfg, [&](int done, int total) {
      PrintProgress(
          "heaps", done, total,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    });
    std::fputs(GraspEvalText(r, cfg).c_str(), stdout);
    per_size.push_back(GraspEvalToJson(r, cfg));
    // the grasps of every size are pooled for the fit
    for (auto [primitive, pooled] : {std::pair{Primitive::kSuction, &suction_outcomes},
                                     std::pair{Primitive::kParallelJaw, &jaw_outcomes}}) {
      const std::vector<GraspOutcome> o = GraspOutcomes(r, primitive);
      pooled->insert(pooled->end(), o.begin(), o.end());
    }
  }
  // the figures first, so that a fit that cannot be made loses nothing
  if (!a.json.empty()) {
    const nlohmann::json out = per_size.size() == 1 ? per_size[0] : per_size;
    WriteFileAtomic(a.json, out.dump(2) + "\n");
  }
  if (fit) WriteCalibration(a.fit_calibration, suction_outcomes, jaw_outcomes, a.calibration_block);
}

void RegisterGraspEval(CLI::App* eval) {
  auto a = std::make_shared<GraspEvalArgs>();
  CLI::App* cmd = eval->add_subcommand(
      "grasps",
      "Plan actions on random objects of random heaps, execute each from the same saved heap "
      "(physically, or as the seed's rollout with --simulator seed), and report success by "
      "quality decile and ROC AUC per primitive");
  AddGraspEvalOptions(cmd, *a);
  cmd->callback([a, cmd] { RunGraspEvalCommand(*a, cmd); });
}

}  // namespace

void RegisterEvalCommands(CLI::App& app) {
  CLI::App* eval = app.add_subcommand(
      "eval",
      "Evaluations: grasp quality against physical success, perception against ground truth");
  eval->require_subcommand(1);
  RegisterGraspEval(eval);
  RegisterPerceptionEvalCommands(app, eval);
}

}  // namespace mechsearch::cli
