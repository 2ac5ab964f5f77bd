// mechsearch benchmark: heap generation cost by phase and render frame rate
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <numeric>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/models/statistics.h"
#include "mechsearch/models/io.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;


}  // namespace

void RegisterBenchmarkCommand(CLI::App& app) {
  struct Args {
    std::vector<int> sizes = {10, 15, 20};
    int heaps = 20;
    int frames = 200;
    uint64_t seed = 1000;
    std::string objects;
    std::string json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "benchmark", "Time heap generation (compile, drop-and-settle, render) and depth+mask rendering, one core");
  cmd->add_option("--sizes", a->sizes, "Heap sizes")->delimiter(',')->check(CLI::Range(1, 60))->capture_default_str();
  cmd->add_option("--heaps", a->heaps, "Heaps per size")->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames for the render rate")->check(CLI::Range(1, 1000000))->capture_default_str();
  cmd->add_option("--seed", a->seed, "First heap seed")->capture_default_str();
  cmd->add_option("--objects", a->objects, "Object set folder (default: the built-in set)");
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a] {
    ObjectSet set = OpenObjectSet(a->objects);
    Renderer renderer;
    std::printf("renderer: %s (%s)\n", renderer.context().renderer().c_str(), renderer.context().platform().c_str());
    nlohmann::json out = {{"renderer", renderer.context().renderer()}, {"heaps_per_size", a->heaps}, {"sizes", nlohmann::json::array()}};
    std::printf("%5s %6s %9s %9s %9s %9s %9s %9s %7s\n", "N", "heaps", "total_ms", "p95_ms", "build_ms", "compile", "settle",
                "render", "steps");
    for (int n : a->sizes) {
      HeapConfig config;
      config.num_objects = n;
      HeapGenerator generator(set, config);
      std::vector<double> total, build, compile, settle, render, steps;
      int retried = 0;
      HeapScene last;
      for (int i = 0; i < a->heaps; ++i) {
        HeapScene scene = generator.Generate(a->seed + static_cast<uint64_t>(i), renderer);
        const HeapTimings& t = scene.heap.timings;
        total.push_back(1e3 * t.Total());
        build.push_back(1e3 * (t.load + t.build));
        compile.push_back(1e3 * t.compile);
        settle.push_back(1e3 * t.settle);
        render.push_back(1e3 * t.render);
        steps.push_back(t.steps);
        retried += scene.heap.attempt > 0;
        last = std::move(scene);
      }
      std::printf("%5d %6d %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %7.0f\n", n, a->heaps, Median(total), Quantile(total, 0.95),
                  Median(build), Median(compile), Median(settle), Median(render), Median(steps));
      // frame rate of one depth + modal-mask render of the last heap
      const auto t0 = Clock::now();
      for (int f = 0; f < a->frames; ++f) {
        renderer.Render(last.world->model(), last.world->data(), config.camera, kRenderDepth | kRenderModal);
      }
      const double fps = a->frames / std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("      depth+mask render %dx%d: %.0f frames/s\n", config.camera.width, config.camera.height, fps);
      out["sizes"].push_back({{"num_objects", n},
                              {"median_total_ms", Median(total)},
                              {"p95_total_ms", Quantile(total, 0.95)},
                              {"median_build_ms", Median(build)},
                              {"median_compile_ms", Median(compile)},
                              {"median_settle_ms", Median(settle)},
                              {"median_render_ms", Median(render)},
                              {"median_steps", Median(steps)},
                              {"heaps_retried", retried},
                              {"depth_mask_fps", fps}});
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, out.dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
