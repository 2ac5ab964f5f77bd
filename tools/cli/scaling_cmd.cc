// mechsearch scaling: heap generation cost by phase and render frame rate
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/report/plot.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

void RegisterScalingCommand(CLI::App& app) {
  struct Args {
    std::string sizes = "10,15,20";
    int heaps = 20;
    int frames = 200;
    uint64_t seed = 1000;
    std::string objects, config;
    std::string json, plot;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("scaling",
                                     "Cost by heap size and by hulls per object: heap generation "
                                     "(compile, drop-and-settle, render), depth+mask frames/s "
                                     "and step cost, one core (docs/scaling.md)");
  AddSizesOption(cmd, a->sizes, "each size is measured");
  cmd->add_option("--heaps", a->heaps, "Heaps per size")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames for the render rate")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "First heap seed")->capture_default_str();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->add_option("--plot", a->plot,
                  "Write the scaling plots to FILE_heap_size.png and FILE_hulls.png");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    ObjectSet set = OpenObjectSet(a->objects);
    const HeapConfig base = LoadCommandConfig(a->config).heap;
    Renderer renderer;
    // scaling: per size the median phases; per heap its hulls per object and step cost
    PlotSeries total_series, settle_series, compile_series, render_series;
    total_series.label = "total", settle_series.label = "drop + settle";
    compile_series.label = "compile", render_series.label = "render (masks)";
    std::map<int, std::vector<std::pair<double, double>>>
        hulls_vs_step;  // per size: (hulls per object, ms per step)
    std::printf("renderer: %s (%s)\n", renderer.context().renderer().c_str(),
                renderer.context().platform().c_str());
    nlohmann::json out = {{"renderer", renderer.context().renderer()},
                          {"heaps_per_size", a->heaps},
                          {"sizes", nlohmann::json::array()}};
    std::printf("%5s %6s %9s %9s %9s %9s %9s %9s %7s\n", "N", "heaps", "total_ms", "p95_ms",
                "build_ms", "compile", "settle", "render", "steps");
    for (int n : ParseSizes(a->sizes)) {
      HeapConfig config = base;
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
        if (t.steps > 0 && !scene.models.empty()) {
          double hulls = 0;
          for (const ObjectModel& m : scene.models) hulls += static_cast<double>(m.hulls.size());
          hulls_vs_step[n].emplace_back(hulls / static_cast<double>(scene.models.size()),
                                        1e3 * t.settle / t.steps);
        }
        last = std::move(scene);
      }
      std::printf("%5d %6d %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %7.0f\n", n, a->heaps, Median(total),
                  Quantile(total, 0.95), Median(build), Median(compile), Median(settle),
                  Median(render), Median(steps));
      // frame rate of one depth + modal-mask render of the last heap
      const auto t0 = Clock::now();
      for (int f = 0; f < a->frames; ++f) {
        renderer.Render(last.world->model(), last.world->data(), config.camera,
                        kRenderDepth | kRenderModal);
      }
      const double fps = a->frames / std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("      depth+mask render %dx%d: %.0f frames/s\n", config.camera.width,
                  config.camera.height, fps);
      for (auto* series : {&total_series, &settle_series, &compile_series, &render_series})
        series->x.push_back(n);
      total_series.y.push_back(Median(total));
      settle_series.y.push_back(Median(settle));
      compile_series.y.push_back(Median(compile));
      render_series.y.push_back(Median(render));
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
    // step cost against hulls per object, per heap size (sizes confound it), in bins of one
    // hull with at least 3 heaps
    std::vector<PlotSeries> hull_series;
    out["step_ms_by_hulls_per_object"] = nlohmann::json::array();
    std::printf("    N  hulls per object  heaps  ms/step (median)\n");
    for (const auto& [n, samples] : hulls_vs_step) {
      std::map<int, std::vector<double>> by_hulls;
      for (const auto& [hulls, ms] : samples)
        by_hulls[static_cast<int>(std::floor(hulls))].push_back(ms);
      PlotSeries series;
      series.label = "N = " + std::to_string(n);
      for (const auto& [h, ms] : by_hulls) {
        std::printf("%5d  %d-%d %15zu %10.3f\n", n, h, h + 1, ms.size(), Median(ms));
        out["step_ms_by_hulls_per_object"].push_back({{"num_objects", n},
                                                      {"hulls_from", h},
                                                      {"hulls_to", h + 1},
                                                      {"heaps", ms.size()},
                                                      {"median_step_ms", Median(ms)}});
        if (ms.size() < 3) continue;
        series.x.push_back(h + 0.5);
        series.y.push_back(Median(ms));
      }
      hull_series.push_back(series);
    }
    if (!a->plot.empty()) {
      PlotSpec spec;
      spec.title = "Heap generation cost by heap size (median over " + std::to_string(a->heaps) +
                   " heaps, one core)";
      spec.x_label = "heap size N (objects)";
      spec.y_label = "wall time per heap (ms)";
      const std::vector<int> sizes = ParseSizes(a->sizes);
      spec.x_ticks.assign(sizes.begin(), sizes.end());
      std::sort(spec.x_ticks.begin(), spec.x_ticks.end());
      WritePng(a->plot + "_heap_size.png",
               DrawLinePlot(spec, {total_series, settle_series, compile_series, render_series}));
      PlotSpec hs;
      hs.title = "Physics step cost by hulls per object (drop and settle; bins of >= 3 heaps)";
      hs.x_label = "mean convex hulls per object in the heap";
      hs.y_label = "ms per step";
      WritePng(a->plot + "_hulls.png", DrawLinePlot(hs, hull_series));
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, out.dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
