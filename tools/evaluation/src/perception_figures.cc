#include "mechsearch/evaluation/perception_figures.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "mechsearch/base/statistics.h"
#include "mechsearch/base/text.h"

namespace mechsearch {
namespace {

using nlohmann::json;

json ApJson(const ApSummary& s) {
  return {{"ap", s.ap},
          {"ap50", s.ap50},
          {"ap75", s.ap75},
          {"ar", s.ar},
          {"images", s.images},
          {"gt", s.gt},
          {"detections", s.detections}};
}

json RecognitionJson(const RecognitionSummary& s) {
  return {{"heaps", s.heaps},
          {"target_visible", s.target_visible},
          {"chosen", s.chosen},
          {"correct", s.correct},
          {"precision", s.precision},
          {"recall", s.recall},
          {"roc_auc", s.auc},
          {"half_visible", s.half_visible},
          {"recall_half_visible", s.recall_half_visible}};
}

// target confidence (-1: no mask is the target) and the best other confidence
std::pair<double, double> TargetAndRest(const std::vector<double>& conf,
                                        const std::vector<char>& is_target) {
  double target = -1, rest = 0;
  for (size_t i = 0; i < conf.size(); ++i) {
    double& slot = is_target[i] ? target : rest;
    slot = std::max(slot, conf[i]);
  }
  return {target, rest};
}

json HeapJson(const HeapPerception& h) {
  json j = {{"seed", h.seed}, {"num_objects", h.num_objects}};
  if (!h.error.empty()) {
    j["error"] = h.error;
    return j;
  }
  const auto [gt_t, gt_r] = TargetAndRest(h.gt_conf, h.gt_is_target);
  const auto [pr_t, pr_r] = TargetAndRest(h.pred_conf, h.pred_is_target);
  j.update({{"target_visible_fraction", h.target_visible},
            {"masks", h.pred_conf.size()},
            {"gt_masks", {{"target_conf", gt_t}, {"best_other_conf", gt_r}}},
            {"our_masks", {{"target_conf", pr_t}, {"best_other_conf", pr_r}}},
            {"segment_ms", h.segment_ms},
            {"recognize_ms", h.recognize_ms},
            {"cluster_ms", h.cluster_ms}});
  j["views"] = json::array();
  for (const RecognitionView& v : h.views) {
    j["views"].push_back({{"removed", v.removed},
                          {"target_visible_fraction", v.target_visible},
                          {"target_masked", v.target_masked},
                          {"target_conf", v.target_conf},
                          {"best_other_conf", v.best_other_conf},
                          {"chosen", v.chosen},
                          {"correct", v.correct}});
  }
  return j;
}

json BinJson(const VisibilityBin& b) {
  return {{"visible_from", b.from},
          {"visible_to", b.to},
          {"views", b.views},
          {"target_masked", b.target_masked},
          {"chosen", b.chosen},
          {"correct", b.correct},
          {"wrong", b.wrong},
          {"recall", b.recall},
          {"recall_masked", b.recall_masked},
          {"precision", b.precision},
          {"wrong_rate", b.wrong_rate}};
}

json TimeJson(const FrameTime& t) {
  return {{"median_ms", t.median_ms}, {"p95_ms", t.p95_ms}, {"frames", t.frames}};
}

FrameTime TimeOf(const std::vector<double>& ms) {
  return {Quantile(ms, 0.5), Quantile(ms, 0.95), static_cast<int>(ms.size())};
}

void AppendBin(std::string& out, const char* name, const VisibilityBin& b) {
  AppendFormat(out, "  %-16s %6d %8.1f%% %8.3f %10.3f %9.3f %9.3f\n", name, b.views,
               b.views ? 100.0 * b.target_masked / b.views : 0.0, b.recall, b.recall_masked,
               b.precision, b.wrong_rate);
}

// the heaps that did not fail
std::vector<const HeapPerception*> Evaluated(const std::vector<HeapPerception>& heaps) {
  std::vector<const HeapPerception*> out;
  for (const HeapPerception& h : heaps) {
    if (h.error.empty()) out.push_back(&h);
  }
  return out;
}

// the figures of the heaps of size n (0: every size)
PerceptionSizeFigures SizeFigures(const std::vector<const HeapPerception*>& evaluated, int n,
                                  const RecognitionParams& recognition) {
  std::vector<const HeapPerception*> hs;
  std::vector<const ImageMatches*> ours, depth_only, base;
  for (const HeapPerception* h : evaluated) {
    if (n != 0 && h->num_objects != n) continue;
    hs.push_back(h);
    ours.push_back(&h->ours[0]);
    depth_only.push_back(&h->ours_depth[0]);
    base.push_back(&h->baseline[0]);
  }
  PerceptionSizeFigures f;
  f.num_objects = n == 0 ? "all" : std::to_string(n);
  f.heaps = static_cast<int>(hs.size());
  f.ours = CocoMaskAp(ours);
  f.ours_depth_only = CocoMaskAp(depth_only);
  f.clustering = CocoMaskAp(base);
  f.recognition_gt_masks = SummarizeRecognition(hs, true, recognition);
  f.recognition_our_masks = SummarizeRecognition(hs, false, recognition);
  return f;
}

}  // namespace

PerceptionEvalResult SummarizePerception(const PerceptionEvalConfig& config,
                                         std::vector<HeapPerception> heaps, double wall_s) {
  PerceptionEvalResult r;
  r.config = config;
  r.heaps = std::move(heaps);
  r.wall_s = wall_s;
  const std::vector<const HeapPerception*> evaluated = Evaluated(r.heaps);
  r.failed = static_cast<int>(r.heaps.size() - evaluated.size());
  // each size, then all of them
  for (int n : config.sizes) r.sizes.push_back(SizeFigures(evaluated, n, config.recognition));
  r.sizes.push_back(SizeFigures(evaluated, 0, config.recognition));
  // recognition by how much of the target is visible, over the first and the search views
  r.by_visibility = RecognitionByVisibility(evaluated);
  r.at_least_quarter_visible = RecognitionAtLeast(evaluated, 0.25);
  r.all_views = RecognitionAtLeast(evaluated, -1.0);
  // AP against the noise level
  std::vector<double> levels = {config.noise_sigma};
  levels.insert(levels.end(), config.noise_sweep.begin(), config.noise_sweep.end());
  for (size_t l = 0; levels.size() > 1 && l < levels.size(); ++l) {
    std::vector<const ImageMatches*> ours, base;
    for (const HeapPerception* h : evaluated) {
      ours.push_back(&h->ours[l]);
      base.push_back(&h->baseline[l]);
    }
    r.noise_sweep.push_back({levels[l], CocoMaskAp(ours), CocoMaskAp(base)});
  }
  // per-frame times
  std::vector<double> seg, seg_depth, clus, rec, both;
  for (const HeapPerception* h : evaluated) {
    seg.push_back(h->segment_ms), clus.push_back(h->cluster_ms), rec.push_back(h->recognize_ms);
    seg_depth.push_back(h->depth_segment_ms);
    both.push_back(h->segment_ms + h->recognize_ms);
  }
  r.segmentation = TimeOf(seg);
  r.segmentation_depth_only = TimeOf(seg_depth);
  r.recognition = TimeOf(rec);
  r.segmentation_plus_recognition = TimeOf(both);
  r.clustering = TimeOf(clus);
  return r;
}

PerceptionEvalResult RunPerceptionEval(const ObjectSet& objects, const PerceptionEvalConfig& config,
                                       const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<HeapPerception> heaps = EvaluatePerception(objects, config, progress);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return SummarizePerception(config, std::move(heaps), wall);
}

json PerceptionEvalJson(const PerceptionEvalResult& r) {
  const PerceptionEvalConfig& c = r.config;
  json out = {{"heaps", c.heaps},
              {"failed", r.failed},
              {"jobs", c.jobs},
              {"first_seed", c.first_seed},
              {"k_views", c.k_views},
              {"k_tilted", c.k_tilted},
              {"threshold", c.recognition.threshold},
              {"margin_floor", c.recognition.margin_floor},
              {"margin", c.recognition.margin},
              {"min_gt_area", c.min_gt_area},
              {"segmentation", c.segmentation},
              {"search_views", c.search_views},
              {"noise_sigma_m", c.noise_sigma},
              {"wall_s", r.wall_s},
              {"groups", json::array()},
              {"noise_sweep", json::array()}};
  for (const PerceptionSizeFigures& g : r.sizes) {
    out["groups"].push_back({{"num_objects", g.num_objects},
                             {"heaps", g.heaps},
                             {"ours", ApJson(g.ours)},
                             {"ours_depth_only", ApJson(g.ours_depth_only)},
                             {"clustering", ApJson(g.clustering)},
                             {"recognition_gt_masks", RecognitionJson(g.recognition_gt_masks)},
                             {"recognition_our_masks", RecognitionJson(g.recognition_our_masks)}});
  }
  out["recognition_by_visibility"] = json::array();
  for (const VisibilityBin& b : r.by_visibility)
    out["recognition_by_visibility"].push_back(BinJson(b));
  out["recognition_at_least_quarter_visible"] = BinJson(r.at_least_quarter_visible);
  out["recognition_all_views"] = BinJson(r.all_views);
  for (const NoiseLevelFigures& l : r.noise_sweep) {
    out["noise_sweep"].push_back(
        {{"sigma_m", l.sigma_m}, {"ours", ApJson(l.ours)}, {"clustering", ApJson(l.clustering)}});
  }
  out["timing"] = {{"segmentation", TimeJson(r.segmentation)},
                   {"segmentation_depth_only", TimeJson(r.segmentation_depth_only)},
                   {"recognition", TimeJson(r.recognition)},
                   {"segmentation_plus_recognition", TimeJson(r.segmentation_plus_recognition)},
                   {"clustering", TimeJson(r.clustering)}};
  out["per_heap"] = json::array();
  for (const HeapPerception& h : r.heaps) out["per_heap"].push_back(HeapJson(h));
  return out;
}

std::string PerceptionEvalText(const PerceptionEvalResult& r) {
  const PerceptionEvalConfig& c = r.config;
  std::string out;
  // mask AP/AR and recognition per size
  AppendFormat(
      out,
      "\nmask AP/AR (COCO, IoU .50:.05:.95; ground truth under %d px ignored), noise sigma "
      "%.4f m\n",
      c.min_gt_area, c.noise_sigma);
  AppendFormat(out, "%6s %6s | %-26s | %-26s | %-26s\n", "N", "heaps", "ours: AP  AP50  AP75  AR",
               "depth only: AP AP50 AP75 AR", "clustering: AP AP50 AP75 AR");
  for (const PerceptionSizeFigures& g : r.sizes) {
    const ApSummary &so = g.ours, &sd = g.ours_depth_only, &sb = g.clustering;
    AppendFormat(out,
                 "%6s %6d | %5.1f %5.1f %5.1f %5.1f    | %5.1f %5.1f %5.1f %5.1f    | %5.1f %5.1f "
                 "%5.1f %5.1f\n",
                 g.num_objects.c_str(), g.heaps, so.ap, so.ap50, so.ap75, so.ar, sd.ap, sd.ap50,
                 sd.ap75, sd.ar, sb.ap, sb.ap50, sb.ap75, sb.ar);
    for (const auto& [name, rs] : {std::pair{"ground-truth masks:", &g.recognition_gt_masks},
                                   std::pair{"our masks:         ", &g.recognition_our_masks}}) {
      AppendFormat(out,
                   "       recognition, %s P %.3f R %.3f AUC %.3f (R on >= half visible %.3f, %d "
                   "heaps)\n",
                   name, rs->precision, rs->recall, rs->auc, rs->recall_half_visible,
                   rs->half_visible);
    }
  }
  // recognition by the target's visible fraction
  AppendFormat(
      out,
      "\nrecognition on our masks by the target's visible fraction (first view + %d search "
      "views per heap; the best mask is taken above %.2f, or above %.2f and %.2f over the "
      "next)\n",
      c.search_views, c.recognition.threshold, c.recognition.margin_floor, c.recognition.margin);
  AppendFormat(out, "  %-16s %6s %9s %8s %10s %9s %9s\n", "visible", "views", "masked", "recall",
               "R(masked)", "precision", "wrong");
  for (const VisibilityBin& b : r.by_visibility) {
    char name[32];
    if (b.to == 0) {
      std::snprintf(name, sizeof name, "hidden");
    } else {
      std::snprintf(name, sizeof name, "%.0f-%.0f%%", 100 * b.from, 100 * b.to);
    }
    AppendBin(out, name, b);
  }
  AppendBin(out, ">= 25%", r.at_least_quarter_visible);
  AppendBin(out, "all views", r.all_views);
  out +=
      "  (masked: one of our masks is the target; recall: views where the chosen mask is the "
      "target; R(masked): the same over masked views; wrong: a mask not the target chosen, "
      "per view)\n";
  // AP against the noise level
  if (!r.noise_sweep.empty()) {
    AppendFormat(out, "\nAP vs depth noise (all sizes)\n%10s %8s %8s %8s %8s\n", "sigma_m",
                 "ours_AP", "ours_AR", "clus_AP", "clus_AR");
    for (const NoiseLevelFigures& l : r.noise_sweep) {
      AppendFormat(out, "%10.4f %8.1f %8.1f %8.1f %8.1f\n", l.sigma_m, l.ours.ap, l.ours.ar,
                   l.clustering.ap, l.clustering.ar);
    }
  }
  // per-frame times
  AppendFormat(out, "\nper %dx%d frame, one thread each (%d workers): median / p95 ms\n", 512, 384,
               c.jobs);
  for (const auto& [name, t] :
       {std::pair{"segmentation (ours)     ", &r.segmentation},
        std::pair{"segmentation, depth only", &r.segmentation_depth_only},
        std::pair{"recognition (our masks) ", &r.recognition},
        std::pair{"segmentation+recognition", &r.segmentation_plus_recognition},
        std::pair{"clustering baseline     ", &r.clustering}}) {
    AppendFormat(out, "  %s %7.2f / %7.2f\n", name, t->median_ms, t->p95_ms);
  }
  AppendFormat(out, "%d heaps (%d failed) in %.1f s\n", static_cast<int>(r.heaps.size()), r.failed,
               r.wall_s);
  return out;
}

}  // namespace mechsearch
