// mechsearch heap: generate one heap, render it, write its files;
// mechsearch heap-stats: what many heaps look like, per size
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/version.h"
#include "mechsearch/evaluation/heap_stats.h"
#include "mechsearch/evaluation/physics_sweep.h"
#include "mechsearch/sim/heap_output.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch::cli {

void RegisterHeapCommand(CLI::App& app) {
  struct Args {
    std::string sizes = "15";
    uint64_t seed = 0;
    std::string out, objects, save_mjcf, config;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "heap", "Drop a heap into the bin, settle it, render it and write its files");
  AddSizesOption(cmd, a->sizes, "with several, the seed draws the heap's size from them");
  cmd->add_option("--seed", a->seed, "Heap seed (same set and seed, same heap)")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder")->required();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--save-mjcf", a->save_mjcf, "Also write the settled scene as MJCF to this file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    ObjectSet set = OpenObjectSet(a->objects);
    HeapConfig config = LoadCommandConfig(a->config).heap;
    config.num_objects = DrawHeapSize(ParseSizes(a->sizes), a->seed);
    HeapGenerator generator(set, config);
    Renderer renderer;
    std::fprintf(stderr, "renderer: %s (%s, %s)\n", renderer.context().renderer().c_str(),
                 renderer.context().version().c_str(), renderer.context().platform().c_str());
    HeapScene scene = generator.Generate(a->seed, renderer);
    WriteHeapFiles(a->out, scene, renderer);
    if (!a->save_mjcf.empty()) {
      // the settled poses become the bodies' initial poses
      SceneSpec spec = scene.spec;
      for (size_t k = 0; k < spec.objects.size(); ++k) {
        spec.objects[k].position = scene.heap.objects[k].position;
        spec.objects[k].orientation = scene.heap.objects[k].orientation;
      }
      WriteFileAtomic(a->save_mjcf, BuildMjcf(spec));
    }
    const Heap& h = scene.heap;
    for (const std::string& note : h.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    int in_bin = 0;
    for (const HeapObject& o : h.objects) in_bin += o.in_bin;
    std::printf(
        "heap seed %llu: %d objects, %d in the bin, target %s (%.0f%% visible); %d steps; "
        "%.3f s (compile %.3f, settle %.3f, render %.3f) -> %s\n",
        static_cast<unsigned long long>(h.seed), static_cast<int>(h.objects.size()), in_bin,
        h.target >= 0 ? h.objects[static_cast<size_t>(h.target)].name.c_str() : "none",
        h.target >= 0 ? 100 * h.objects[static_cast<size_t>(h.target)].visible_fraction : 0.0,
        h.timings.steps, h.timings.Total(), h.timings.compile, h.timings.settle, h.timings.render,
        a->out.c_str());
  });
}

void RegisterHeapStatsCommand(CLI::App& app) {
  struct Args {
    std::string sizes = "10,15,20";
    int heaps = 200;
    uint64_t seed = 0;
    int jobs = 0;
    std::string objects, config, json, montage;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "heap-stats",
      "Generate heaps and measure them: the target's visible fraction at the start, the share "
      "of targets fully hidden (< 5% visible) and under half visible, objects per heap under "
      "half visible and resting on another object, drift from the drop point by shape family, "
      "objects touching a wall, the pile's height");
  AddSizesOption(cmd, a->sizes, "every size is measured on its own");
  cmd->add_option("--heaps", a->heaps, "Heaps per size")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed,
                  "Study seed: heap i of size N is the heap `study run --seed` runs")
      ->capture_default_str();
  AddJobsOption(cmd, a->jobs);
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->add_option("--montage", a->montage,
                  "Write a 4 x 4 grid of heap previews (PNG; the target outlined: yellow where "
                  "it is seen, white where it is hidden)");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    const ObjectSet set = OpenObjectSet(a->objects);
    const SimulationConfig config = LoadCommandConfig(a->config);
    HeapStatsOptions options;
    options.sizes = ParseSizes(a->sizes);
    options.heaps = a->heaps;
    options.seed = a->seed;
    options.workers = ResolveJobs(a->jobs);
    options.previews = a->montage.empty() ? 0 : 16;
    const auto start = std::chrono::steady_clock::now();
    options.progress = [start](int done, int total) {
      PrintProgress(
          "heap-stats", done, total,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    };
    const HeapStatsResult result = RunHeapStats(set, config.heap, options);
    std::fprintf(stderr, "\n");
    for (const std::string& note : result.notes) std::fprintf(stderr, "failed: %s\n", note.c_str());
    std::printf("%s", HeapStatsTable(result).c_str());
    const std::vector<std::string> targets = PileTargetLines(result);
    if (!targets.empty()) std::printf("\npile targets at N = 15:\n");
    for (const std::string& line : targets) std::printf("  %s\n", line.c_str());
    std::printf("%d heaps in %.1f s on %d workers\n",
                a->heaps * static_cast<int>(options.sizes.size()), result.wall_s, options.workers);
    if (!a->json.empty()) {
      nlohmann::json out = HeapStatsJson(result);
      out["heaps_per_size"] = a->heaps;
      out["seed"] = a->seed;
      out["objects"] = {{"count", set.size()}, {"content_hash", set.ContentHash()}};
      out["config"] = config.heap;
      out["code_version"] = CodeVersion();
      WriteFileAtomic(a->json, out.dump(2) + "\n");
    }
    if (!a->montage.empty()) WritePng(a->montage, HeapMontage(result.previews));
  });
}

}  // namespace mechsearch::cli
