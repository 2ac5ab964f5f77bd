#include "mechsearch/evaluation/heap_stats.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "mechsearch/base/statistics.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/sim/renderer.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

DriftStats DriftOf(const std::vector<double>& drifts) {
  return {static_cast<int>(drifts.size()), Quantile(drifts, 0.5), Quantile(drifts, 0.9)};
}

nlohmann::json QuartilesJson(const Quartiles& q) {
  return {{"q1", q.q1}, {"median", q.median}, {"q3", q.q3}};
}

nlohmann::json DriftJson(const DriftStats& d) {
  return {{"objects", d.objects}, {"median_m", d.median}, {"p90_m", d.p90}};
}

// the colour image of a settled heap with the target's visible part outlined in yellow
// and its hidden outline in white
HeapPreview RenderPreview(HeapScene& scene, Renderer& renderer, const HeapConfig& config) {
  const mjModel* m = scene.world->model();
  mjData* d = scene.world->data();
  Frame frame = renderer.Render(m, d, config.camera, kRenderRgb | kRenderModal);
  HeapPreview preview{frame.rgb.clone(), ""};
  const int t = scene.heap.target;
  if (t >= 0) {
    const std::vector<cv::Mat> amodal = renderer.RenderAmodal(m, d, config.camera);
    auto outline = [&](const cv::Mat& mask, const cv::Scalar& colour) {
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(preview.rgb, contours, -1, colour, 2, cv::LINE_AA);
    };
    if (static_cast<size_t>(t) < amodal.size())
      outline(amodal[static_cast<size_t>(t)], {255, 255, 255});
    outline(frame.modal == static_cast<uint16_t>(t + 1), {255, 230, 0});
  }
  return preview;
}

// the objects over the target as the camera sees the settled heap (-1, not measured, without
// a target or its mask)
int TargetOccluders(HeapScene& scene, Renderer& renderer, const HeapConfig& config) {
  const int t = scene.heap.target;
  if (t < 0) return -1;
  const mjModel* m = scene.world->model();
  mjData* d = scene.world->data();
  const Frame frame = renderer.Render(m, d, config.camera, kRenderModal);
  const std::vector<cv::Mat> amodal = renderer.RenderAmodal(m, d, config.camera);
  if (static_cast<size_t>(t) >= amodal.size()) return -1;
  return CountTargetOccluders(frame.modal, amodal[static_cast<size_t>(t)], t);
}

std::string PreviewCaption(int n, int index, const HeapMeasure& measure) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "N=%d #%d  target %.0f%%, %d over it  %d on others", n, index,
                100 * measure.target_visible_fraction, measure.target_occluders, measure.on_object);
  return buf;
}

}  // namespace

Quartiles QuartilesOf(const std::vector<double>& values) {
  return {Quantile(values, 0.25), Quantile(values, 0.5), Quantile(values, 0.75)};
}

HeapSizeStats SummarizeHeaps(int num_objects, const std::vector<HeapMeasure>& heaps,
                             const std::vector<double>& seconds, int failed) {
  HeapSizeStats s;
  s.num_objects = num_objects;
  s.heaps = static_cast<int>(heaps.size());
  s.failed = failed;
  std::vector<double> target, occluders, under_half, on_object, height, all_drift;
  std::map<std::string, std::vector<double>> family_drift;
  int hidden = 0, half = 0, wall = 0, in_bin = 0;
  for (const HeapMeasure& h : heaps) {
    // the target's start, and the heap's counts
    target.push_back(h.target_visible_fraction);
    hidden += h.target >= 0 && h.target_visible_fraction < kHiddenFraction;
    half += h.target >= 0 && h.target_visible_fraction < kHalfVisibleFraction;
    if (h.target >= 0 && h.target_occluders >= 0) occluders.push_back(h.target_occluders);
    under_half.push_back(h.under_half_visible);
    on_object.push_back(h.on_object);
    height.push_back(h.height);
    // each object still in the bin: drift and walls
    for (const HeapObjectMeasure& o : h.objects) {
      if (!o.in_bin) continue;
      ++in_bin;
      wall += o.touches_wall;
      all_drift.push_back(o.drift);
      family_drift[o.family].push_back(o.drift);
    }
  }
  const double n = std::max<size_t>(1, heaps.size());
  s.target_visible = QuartilesOf(target);
  s.target_hidden = hidden / n;
  s.target_under_half = half / n;
  s.target_occluders = EstimateMean(occluders);
  s.under_half_visible = QuartilesOf(under_half);
  s.on_object = QuartilesOf(on_object);
  s.wall_share = in_bin > 0 ? static_cast<double>(wall) / in_bin : 0.0;
  s.height = QuartilesOf(height);
  s.drift = DriftOf(all_drift);
  for (const auto& [family, drifts] : family_drift) s.drift_by_family[family] = DriftOf(drifts);
  s.seconds_per_heap = QuartilesOf(seconds);
  return s;
}

namespace {

// one heap of the study: its size (an index into the options' sizes), its index, and its
// slot in the montage (-1: none)
struct HeapUnit {
  size_t size = 0;
  int index = 0;
  int preview = -1;
};

// every (size, heap) unit; previews go to the first heaps of each size in turn, and preview p
// lands in slot p of the montage
std::vector<HeapUnit> HeapUnits(const HeapStatsOptions& options) {
  std::vector<HeapUnit> units;
  for (size_t s = 0; s < options.sizes.size(); ++s) {
    for (int i = 0; i < options.heaps; ++i) units.push_back({s, i, -1});
  }
  const int sizes = static_cast<int>(options.sizes.size());
  for (int p = 0; p < options.previews && p < static_cast<int>(units.size()); ++p) {
    units[static_cast<size_t>((p % sizes) * options.heaps + p / sizes)].preview = p;
  }
  return units;
}

// size s over its measured heaps, the failed ones counted and their reasons noted
HeapSizeStats SummarizeSize(const HeapStatsOptions& options, size_t s,
                            const std::vector<HeapUnit>& units, std::vector<HeapMeasure>& measures,
                            const std::vector<double>& seconds,
                            const std::vector<std::string>& failures, HeapStatsResult& result) {
  std::vector<HeapMeasure> ok;
  std::vector<double> times;
  int failed = 0;
  for (size_t u = 0; u < units.size(); ++u) {
    if (units[u].size != s) continue;
    if (!failures[u].empty()) {
      ++failed;
      result.notes.push_back(failures[u]);
      continue;
    }
    ok.push_back(std::move(measures[u]));
    times.push_back(seconds[u]);
  }
  return SummarizeHeaps(options.sizes[s], ok, times, failed);
}

}  // namespace

HeapStatsResult RunHeapStats(const ObjectSet& objects, const HeapConfig& config,
                             const HeapStatsOptions& options) {
  if (options.heaps <= 0) throw std::invalid_argument("heaps must be positive");
  if (options.sizes.empty()) throw std::invalid_argument("no heap sizes");
  const std::vector<HeapUnit> units = HeapUnits(options);
  // per unit: its measure, its time, its preview, or why it failed
  std::vector<HeapMeasure> measures(units.size());
  std::vector<double> seconds(units.size(), 0.0);
  std::vector<HeapPreview> previews(static_cast<size_t>(std::max(0, options.previews)));
  std::vector<std::string> failures(units.size());
  const auto start = Clock::now();
  // each worker: a generator per heap size and one renderer (one GL context per thread)
  struct Worker {
    std::map<int, HeapGenerator> generators;
    Renderer renderer;
  };
  WorkerPoolOptions pool;
  pool.workers = options.workers;
  pool.progress = options.progress;
  pool.progress_period_s = 0.2;
  ParallelFor(
      static_cast<int>(units.size()), pool, [](int) { return std::make_unique<Worker>(); },
      [&](std::unique_ptr<Worker>& w, int i) {
        const size_t u = static_cast<size_t>(i);
        const int n = options.sizes[units[u].size];
        auto it = w->generators.find(n);
        if (it == w->generators.end()) {
          HeapConfig c = config;
          c.num_objects = n;
          it = w->generators.try_emplace(n, objects, c).first;
        }
        const uint64_t seed = BenchHeapSeed(options.seed, n, units[u].index);
        try {
          HeapScene scene = it->second.Generate(seed, w->renderer);
          seconds[u] = scene.heap.timings.Total();
          measures[u] = MeasureHeap(scene);
          measures[u].target_occluders = TargetOccluders(scene, w->renderer, it->second.config());
          if (units[u].preview >= 0) {
            HeapPreview& preview = previews[static_cast<size_t>(units[u].preview)];
            preview = RenderPreview(scene, w->renderer, it->second.config());
            preview.caption = PreviewCaption(n, units[u].index, measures[u]);
          }
        } catch (const std::runtime_error& e) {
          failures[u] = e.what();
        }
      });

  // summarise each size over its measured heaps, in unit order (deterministic)
  HeapStatsResult result;
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  for (size_t s = 0; s < options.sizes.size(); ++s)
    result.sizes.push_back(SummarizeSize(options, s, units, measures, seconds, failures, result));
  // previews in montage order, leaving out heaps that failed
  for (HeapPreview& preview : previews) {
    if (!preview.rgb.empty()) result.previews.push_back(std::move(preview));
  }
  return result;
}

nlohmann::json HeapStatsJson(const HeapStatsResult& result) {
  nlohmann::json sizes = nlohmann::json::array();
  for (const HeapSizeStats& s : result.sizes) {
    nlohmann::json families = nlohmann::json::object();
    for (const auto& [family, drift] : s.drift_by_family) families[family] = DriftJson(drift);
    sizes.push_back({{"num_objects", s.num_objects},
                     {"heaps", s.heaps},
                     {"failed", s.failed},
                     {"target_visible_fraction", QuartilesJson(s.target_visible)},
                     {"target_hidden_share", s.target_hidden},
                     {"target_under_half_share", s.target_under_half},
                     {"objects_over_target",
                      {{"heaps", s.target_occluders.n},
                       {"mean", s.target_occluders.mean},
                       {"se", s.target_occluders.se}}},
                     {"under_half_visible_per_heap", QuartilesJson(s.under_half_visible)},
                     {"on_object_per_heap", QuartilesJson(s.on_object)},
                     {"wall_share", s.wall_share},
                     {"height_m", QuartilesJson(s.height)},
                     {"drift", DriftJson(s.drift)},
                     {"drift_by_family", families},
                     {"seconds_per_heap", QuartilesJson(s.seconds_per_heap)}});
  }
  return {{"hidden_fraction", kHiddenFraction},
          {"half_visible_fraction", kHalfVisibleFraction},
          {"support_normal_z", kSupportNormalZ},
          {"sizes", sizes},
          {"notes", result.notes},
          {"wall_s", result.wall_s}};
}

std::string HeapStatsTable(const HeapStatsResult& result) {
  std::string out;
  char buf[512];
  // two header lines over columns as wide as their figures
  const char* header = "%4s %6s %19s %7s %7s %12s %12s %12s %6s %15s %13s %9s\n";
  std::snprintf(buf, sizeof(buf), header, "N", "heaps", "target visible", "target", "target",
                "over target", "under half", "on another", "walls", "height mm", "drift mm",
                "s/heap");
  out += buf;
  std::snprintf(buf, sizeof(buf), header, "", "", "q1/med/q3", "hidden", "<half", "mean+-SE",
                "q1/med/q3", "q1/med/q3", "", "q1/med/q3", "med/p90", "median");
  out += buf;
  for (const HeapSizeStats& s : result.sizes) {
    // objects over the target: "-" where no heap measured them
    char over[32] = "-";
    if (s.target_occluders.n > 0)
      std::snprintf(over, sizeof(over), "%.2f+-%.2f", s.target_occluders.mean,
                    s.target_occluders.se);
    std::snprintf(buf, sizeof(buf),
                  "%4d %6d %7.2f/%5.2f/%5.2f %6.0f%% %6.0f%% %12s %4.0f/%3.0f/%3.0f "
                  "%4.0f/%3.0f/%3.0f %5.0f%% %5.0f/%4.0f/%4.0f %7.0f/%5.0f %9.3f\n",
                  s.num_objects, s.heaps, s.target_visible.q1, s.target_visible.median,
                  s.target_visible.q3, 100 * s.target_hidden, 100 * s.target_under_half, over,
                  s.under_half_visible.q1, s.under_half_visible.median, s.under_half_visible.q3,
                  s.on_object.q1, s.on_object.median, s.on_object.q3, 100 * s.wall_share,
                  1000 * s.height.q1, 1000 * s.height.median, 1000 * s.height.q3,
                  1000 * s.drift.median, 1000 * s.drift.p90, s.seconds_per_heap.median);
    out += buf;
  }
  // drift per family, one column per size
  out += "\ndrift from the drop point by family, mm (median / p90)\n";
  std::snprintf(buf, sizeof(buf), "%-14s", "family");
  out += buf;
  for (const HeapSizeStats& s : result.sizes) {
    std::snprintf(buf, sizeof(buf), " %16s", ("N=" + std::to_string(s.num_objects)).c_str());
    out += buf;
  }
  out += "\n";
  std::map<std::string, bool> families;
  for (const HeapSizeStats& s : result.sizes) {
    for (const auto& entry : s.drift_by_family) families[entry.first] = true;
  }
  for (const auto& entry : families) {
    std::snprintf(buf, sizeof(buf), "%-14s", entry.first.c_str());
    out += buf;
    for (const HeapSizeStats& s : result.sizes) {
      auto it = s.drift_by_family.find(entry.first);
      if (it == s.drift_by_family.end()) {
        std::snprintf(buf, sizeof(buf), " %16s", "-");
      } else {
        std::snprintf(buf, sizeof(buf), " %8.0f / %5.0f", 1000 * it->second.median,
                      1000 * it->second.p90);
      }
      out += buf;
    }
    out += "\n";
  }
  return out;
}

std::vector<std::string> PileTargetLines(const HeapStatsResult& result) {
  std::vector<std::string> lines;
  for (const HeapSizeStats& s : result.sizes) {
    if (s.num_objects != 15) continue;
    auto line = [&](const char* what, double value, const char* op, double bound, bool met) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "%-44s %6.2f %s %5.2f  %s", what, value, op, bound,
                    met ? "met" : "NOT met");
      lines.push_back(buf);
    };
    line("median target visible fraction", s.target_visible.median, "<=", 0.10,
         s.target_visible.median <= 0.10);
    line("share of heaps with the target fully hidden", s.target_hidden, ">=", 0.40,
         s.target_hidden >= 0.40);
    line("median objects under half visible per heap", s.under_half_visible.median, ">=", 5,
         s.under_half_visible.median >= 5);
    line("median objects resting on another per heap", s.on_object.median, ">=", 5,
         s.on_object.median >= 5);
  }
  return lines;
}

cv::Mat HeapMontage(const std::vector<HeapPreview>& previews, int columns, int cell_width) {
  if (previews.empty() || columns <= 0 || cell_width <= 0) return {};
  const cv::Mat& first = previews.front().rgb;
  const int cell_height = cell_width * first.rows / std::max(1, first.cols);
  const int caption = 22;
  const int rows = (static_cast<int>(previews.size()) + columns - 1) / columns;
  cv::Mat out(rows * (cell_height + caption), columns * cell_width, CV_8UC3,
              cv::Scalar(24, 24, 24));
  for (size_t p = 0; p < previews.size(); ++p) {
    const int r = static_cast<int>(p) / columns, c = static_cast<int>(p) % columns;
    const cv::Rect cell(c * cell_width, r * (cell_height + caption) + caption, cell_width,
                        cell_height);
    cv::Mat scaled;
    cv::resize(previews[p].rgb, scaled, cell.size(), 0, 0, cv::INTER_AREA);
    scaled.copyTo(out(cell));
    cv::putText(out, previews[p].caption, {cell.x + 4, cell.y - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.36,
                cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace mechsearch
