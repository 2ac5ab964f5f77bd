// mechsearch target-images / perception-eval: the target image set and the perception figures
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/evaluation/perception_figures.h"
#include "mechsearch/perception/target_views.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;

void RegisterTargetImages(CLI::App& app) {
  struct Args {
    std::string object;
    int k = 8, tilted = 24;
    uint64_t seed = 0;
    std::string out;
    std::string objects, config;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("target-images",
                                     "Render k views of one object alone (stable resting poses, "
                                     "several yaws) and --tilted more turned at random, cropped "
                                     "RGB + mask + depth");
  cmd->add_option("--object", a->object, "Object name (as in `objects list`)")->required();
  cmd->add_option("--k", a->k, "Views at rest")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--tilted", a->tilted, "Views turned at random, held above the floor")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of the drop orientations and yaws")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder")->required();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->callback([a] {
    const SimulationConfig config = LoadCommandConfig(a->config);
    ObjectSet set = OpenObjectSet(a->objects);
    const auto& s = set.summaries();
    const auto it = std::find_if(s.begin(), s.end(),
                                 [&](const ObjectSummary& o) { return o.name == a->object; });
    if (it == s.end())
      throw std::runtime_error("no object named '" + a->object + "' in " + set.dir().string());
    const ObjectModel model = set.Load(static_cast<size_t>(it - s.begin()));
    Renderer renderer;
    // the heap's bin, camera and physics; the settle time and margin of trial.perception
    TargetViewParams p;
    p.k = a->k;
    p.tilted = a->tilted;
    p.seed = a->seed;
    p.bin = config.heap.bin;
    p.camera = config.heap.camera;
    p.physics = config.heap.physics;
    p.max_settle_time = config.trial.perception.target_view_settle_time;
    p.margin = config.trial.perception.target_view_margin;
    const auto t0 = Clock::now();
    const std::vector<TargetView> views = RenderTargetViews(model, p, renderer);
    WriteTargetViews(a->out, model.name, views);
    std::printf("%s: %d views in %.2f s -> %s\n", model.name.c_str(),
                static_cast<int>(views.size()),
                std::chrono::duration<double>(Clock::now() - t0).count(), a->out.c_str());
  });
}

// eval perception's flags, over a PerceptionEvalConfig
struct PerceptionEvalArgs {
  PerceptionEvalConfig config;
  int jobs = 0;
  std::string sizes = "10,15,20";
  std::string objects, json, config_file;
};

void AddPerceptionEvalOptions(CLI::App* cmd, PerceptionEvalArgs& a) {
  PerceptionEvalConfig& c = a.config;
  cmd->add_option("--heaps", c.heaps, "Heaps in all, sizes assigned round-robin")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  AddSizesOption(cmd, a.sizes, "heaps take the sizes round-robin, and each size is reported");
  cmd->add_option("--seed", c.first_seed, "First heap seed (heap i has seed + i)")
      ->capture_default_str();
  AddJobsOption(cmd, a.jobs);
  cmd->add_option("--k", c.k_views, "Target images per heap, at rest")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--k-tilted", c.k_tilted,
                  "Target images per heap turned at random, as objects lie in a heap")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--threshold", c.recognition.threshold,
                  "Recognition threshold t_r (overrides trial.perception.recognition.threshold)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--noise", c.noise_sigma,
                  "Depth noise sigma, m (> 0 also drops returns at steep angles and edges)")
      ->check(CLI::Range(0.0, 0.05))
      ->capture_default_str();
  cmd->add_option("--noise-sweep", c.noise_sweep,
                  "Extra noise sigmas (m) for AP vs noise, e.g. 0.0005,0.001,0.002")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 0.05));
  cmd->add_option("--search-views", c.search_views,
                  "Views per heap after the first, along a search: each time the largest "
                  "visible object that is not the target is taken out and the heap settles")
      ->check(CLI::Range(0, 60))
      ->capture_default_str();
  cmd->add_option("--min-area", c.min_gt_area,
                  "Ground-truth masks under this many pixels are ignored")
      ->capture_default_str();
  AddObjectsOption(cmd, a.objects);
  AddConfigOption(cmd, a.config_file);
  cmd->add_option("--pictures", c.pictures,
                  "Write the first view of the first this many heaps as PNGs (colour | true "
                  "instances | ours, the target outlined in yellow) into --pictures-dir")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--pictures-dir", c.pictures_dir, "Folder of those pictures")
      ->capture_default_str();
  cmd->add_option("--json", a.json, "Write the figures to this JSON file");
}

// the configuration from the file and the flags given over it; the figures printed and written
void RunPerceptionEvalCommand(PerceptionEvalArgs& a, CLI::App* cmd) {
  ResolveSizesText(cmd, a.sizes);
  ObjectSet set = OpenObjectSet(a.objects);
  PerceptionEvalConfig config = a.config;
  config.jobs = ResolveJobs(a.jobs);
  config.sizes = ParseSizes(a.sizes);
  // the heap and the recogniser from the configuration, the flags given over it
  const SimulationConfig file = LoadCommandConfig(a.config_file);
  config.heap = file.heap;
  if (cmd->count("--threshold") == 0) config.recognition = file.trial.perception.recognition;
  config.segmentation = file.trial.perception.segmentation;
  const auto t0 = Clock::now();
  const PerceptionEvalResult result = RunPerceptionEval(set, config, [&](int done, int total) {
    PrintProgress("eval perception", done, total,
                  std::chrono::duration<double>(Clock::now() - t0).count());
  });
  // failed heaps are counted and left out
  for (const HeapPerception& h : result.heaps) {
    if (!h.error.empty()) {
      std::fprintf(stderr, "note: heap seed %llu: %s\n", static_cast<unsigned long long>(h.seed),
                   h.error.c_str());
    }
  }
  std::fputs(PerceptionEvalText(result).c_str(), stdout);
  if (!a.json.empty()) WriteFileAtomic(a.json, PerceptionEvalJson(result).dump(2) + "\n");
}

void RegisterPerceptionEval(CLI::App* eval) {
  auto a = std::make_shared<PerceptionEvalArgs>();
  CLI::App* cmd = eval->add_subcommand("perception",
                                       "Segment rendered heaps from depth (ours vs Euclidean "
                                       "clustering) and recognise the target; COCO mask AP/AR, "
                                       "recognition precision/recall/ROC AUC and per-frame times "
                                       "against the renderer's ground truth");
  AddPerceptionEvalOptions(cmd, *a);
  cmd->callback([a, cmd] { RunPerceptionEvalCommand(*a, cmd); });
}

}  // namespace

void RegisterPerceptionEvalCommands(CLI::App& app, CLI::App* eval) {
  RegisterTargetImages(app);
  RegisterPerceptionEval(eval);
}

}  // namespace mechsearch::cli
