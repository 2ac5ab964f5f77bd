#include "mechsearch/profile/scaling.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "mechsearch/base/statistics.h"
#include "mechsearch/base/text.h"
#include "mechsearch/report/plot.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

// one size's heaps timed by phase; (hulls per object, ms per step) of each heap that stepped
ScalingSize MeasureSize(const ObjectSet& objects, HeapConfig config, const ScalingConfig& c,
                        Renderer& renderer, std::vector<std::pair<double, double>>& hulls_vs_step,
                        const std::function<void()>& heap_done) {
  HeapGenerator generator(objects, config);
  std::vector<double> total, build, compile, settle, render, steps;
  ScalingSize s;
  s.num_objects = config.num_objects;
  HeapScene last;
  for (int i = 0; i < c.heaps; ++i) {
    HeapScene scene = generator.Generate(c.seed + static_cast<uint64_t>(i), renderer);
    const HeapTimings& t = scene.heap.timings;
    total.push_back(1e3 * t.Total());
    build.push_back(1e3 * (t.load + t.build));
    compile.push_back(1e3 * t.compile);
    settle.push_back(1e3 * t.settle);
    render.push_back(1e3 * t.render);
    steps.push_back(t.steps);
    s.heaps_retried += scene.heap.attempt > 0;
    if (t.steps > 0 && !scene.models.empty()) {
      double hulls = 0;
      for (const ObjectModel& m : scene.models) hulls += static_cast<double>(m.hulls.size());
      hulls_vs_step.emplace_back(hulls / static_cast<double>(scene.models.size()),
                                 1e3 * t.settle / t.steps);
    }
    last = std::move(scene);
    heap_done();
  }
  s.median_total_ms = Median(total);
  s.p95_total_ms = Quantile(total, 0.95);
  s.median_build_ms = Median(build);
  s.median_compile_ms = Median(compile);
  s.median_settle_ms = Median(settle);
  s.median_render_ms = Median(render);
  s.median_steps = Median(steps);
  // frame rate of one depth + modal-mask render of the last heap
  const auto t0 = Clock::now();
  for (int f = 0; f < c.frames; ++f) {
    renderer.Render(last.world->model(), last.world->data(), config.camera,
                    kRenderDepth | kRenderModal);
  }
  s.depth_mask_fps = c.frames / std::chrono::duration<double>(Clock::now() - t0).count();
  return s;
}

}  // namespace

ScalingResult RunScaling(const ObjectSet& objects, const HeapConfig& base,
                         const ScalingConfig& config,
                         const std::function<void(int, int)>& progress) {
  ScalingResult r;
  const int total = config.heaps * static_cast<int>(config.sizes.size());
  int done = 0;
  auto heap_done = [&] {
    if (progress) progress(++done, total);
  };
  r.config = config;
  Renderer renderer;
  r.renderer = renderer.context().renderer();
  r.platform = renderer.context().platform();
  r.width = base.camera.width;
  r.height = base.camera.height;
  for (int n : config.sizes) {
    HeapConfig c = base;
    c.num_objects = n;
    std::vector<std::pair<double, double>> hulls_vs_step;
    r.sizes.push_back(MeasureSize(objects, c, config, renderer, hulls_vs_step, heap_done));
    // step cost against hulls per object, in bins of one hull (sizes confound it)
    std::map<int, std::vector<double>> by_hulls;
    for (const auto& [hulls, ms] : hulls_vs_step)
      by_hulls[static_cast<int>(std::floor(hulls))].push_back(ms);
    for (const auto& [h, ms] : by_hulls)
      r.hull_bins.push_back({n, h, h + 1, static_cast<int>(ms.size()), Median(ms)});
  }
  // by heap size, as the sizes' table reads
  std::stable_sort(r.hull_bins.begin(), r.hull_bins.end(),
                   [](const ScalingHullBin& a, const ScalingHullBin& b) {
                     return a.num_objects < b.num_objects;
                   });
  return r;
}

nlohmann::json ScalingJson(const ScalingResult& r) {
  nlohmann::json out = {{"renderer", r.renderer},
                        {"heaps_per_size", r.config.heaps},
                        {"sizes", nlohmann::json::array()},
                        {"step_ms_by_hulls_per_object", nlohmann::json::array()}};
  for (const ScalingSize& s : r.sizes) {
    out["sizes"].push_back({{"num_objects", s.num_objects},
                            {"median_total_ms", s.median_total_ms},
                            {"p95_total_ms", s.p95_total_ms},
                            {"median_build_ms", s.median_build_ms},
                            {"median_compile_ms", s.median_compile_ms},
                            {"median_settle_ms", s.median_settle_ms},
                            {"median_render_ms", s.median_render_ms},
                            {"median_steps", s.median_steps},
                            {"heaps_retried", s.heaps_retried},
                            {"depth_mask_fps", s.depth_mask_fps}});
  }
  for (const ScalingHullBin& b : r.hull_bins) {
    out["step_ms_by_hulls_per_object"].push_back({{"num_objects", b.num_objects},
                                                  {"hulls_from", b.hulls_from},
                                                  {"hulls_to", b.hulls_to},
                                                  {"heaps", b.heaps},
                                                  {"median_step_ms", b.median_step_ms}});
  }
  return out;
}

std::string ScalingText(const ScalingResult& r) {
  std::string out;
  AppendFormat(out, "renderer: %s (%s)\n", r.renderer.c_str(), r.platform.c_str());
  AppendFormat(out, "%5s %6s %9s %9s %9s %9s %9s %9s %7s\n", "N", "heaps", "total_ms", "p95_ms",
               "build_ms", "compile", "settle", "render", "steps");
  for (const ScalingSize& s : r.sizes) {
    AppendFormat(out, "%5d %6d %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %7.0f\n", s.num_objects,
                 r.config.heaps, s.median_total_ms, s.p95_total_ms, s.median_build_ms,
                 s.median_compile_ms, s.median_settle_ms, s.median_render_ms, s.median_steps);
    AppendFormat(out, "      depth+mask render %dx%d: %.0f frames/s\n", r.width, r.height,
                 s.depth_mask_fps);
  }
  out += "    N  hulls per object  heaps  ms/step (median)\n";
  for (const ScalingHullBin& b : r.hull_bins) {
    AppendFormat(out, "%5d  %d-%d %15d %10.3f\n", b.num_objects, b.hulls_from, b.hulls_to, b.heaps,
                 b.median_step_ms);
  }
  return out;
}

cv::Mat ScalingHeapSizePlot(const ScalingResult& r) {
  PlotSeries total, settle, compile, render;
  total.label = "total", settle.label = "drop + settle";
  compile.label = "compile", render.label = "render (masks)";
  for (const ScalingSize& s : r.sizes) {
    for (PlotSeries* series : {&total, &settle, &compile, &render})
      series->x.push_back(s.num_objects);
    total.y.push_back(s.median_total_ms);
    settle.y.push_back(s.median_settle_ms);
    compile.y.push_back(s.median_compile_ms);
    render.y.push_back(s.median_render_ms);
  }
  PlotSpec spec;
  spec.title = "Heap generation cost by heap size (median over " + std::to_string(r.config.heaps) +
               " heaps, one core)";
  spec.x_label = "heap size N (objects)";
  spec.y_label = "wall time per heap (ms)";
  spec.x_ticks.assign(r.config.sizes.begin(), r.config.sizes.end());
  std::sort(spec.x_ticks.begin(), spec.x_ticks.end());
  return DrawLinePlot(spec, {total, settle, compile, render});
}

cv::Mat ScalingHullsPlot(const ScalingResult& r) {
  // a line per heap size, over the bins of at least 3 heaps
  std::vector<PlotSeries> lines;
  for (const ScalingHullBin& b : r.hull_bins) {
    if (lines.empty() || lines.back().label != "N = " + std::to_string(b.num_objects)) {
      lines.emplace_back();
      lines.back().label = "N = " + std::to_string(b.num_objects);
    }
    if (b.heaps < 3) continue;
    lines.back().x.push_back(b.hulls_from + 0.5);
    lines.back().y.push_back(b.median_step_ms);
  }
  PlotSpec spec;
  spec.title = "Physics step cost by hulls per object (drop and settle; bins of >= 3 heaps)";
  spec.x_label = "mean convex hulls per object in the heap";
  spec.y_label = "ms per step";
  return DrawLinePlot(spec, lines);
}

}  // namespace mechsearch
