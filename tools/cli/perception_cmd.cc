// mechsearch target-images / perception-eval: the target image set and the perception figures
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/evaluation/perception_eval.h"
#include "mechsearch/perception/target_views.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json ApJson(const ApSummary& s) {
  return {{"ap", s.ap},
          {"ap50", s.ap50},
          {"ap75", s.ap75},
          {"ar", s.ar},
          {"images", s.images},
          {"gt", s.gt},
          {"detections", s.detections}};
}

nlohmann::json RecJson(const RecognitionSummary& s) {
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

nlohmann::json HeapJson(const HeapPerception& h) {
  nlohmann::json j = {{"seed", h.seed}, {"num_objects", h.num_objects}};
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
  j["views"] = nlohmann::json::array();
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

nlohmann::json BinJson(const VisibilityBin& b) {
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

void PrintBin(const char* name, const VisibilityBin& b) {
  std::printf("  %-16s %6d %8.1f%% %8.3f %10.3f %9.3f %9.3f\n", name, b.views,
              b.views ? 100.0 * b.target_masked / b.views : 0.0, b.recall, b.recall_masked,
              b.precision, b.wrong_rate);
}

nlohmann::json TimeJson(const std::vector<double>& v) {
  return {{"median_ms", Quantile(v, 0.5)}, {"p95_ms", Quantile(v, 0.95)}, {"frames", v.size()}};
}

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

void RegisterPerceptionEval(CLI::App* eval) {
  struct Args {
    PerceptionEvalConfig config;
    int jobs = 0;
    std::string sizes = "10,15,20";
    std::string objects, json, config_file;
    CLI::App* cmd = nullptr;
  };
  auto a = std::make_shared<Args>();
  PerceptionEvalConfig& c = a->config;
  CLI::App* cmd = eval->add_subcommand("perception",
                                       "Segment rendered heaps from depth (ours vs Euclidean "
                                       "clustering) and recognise the target; COCO mask AP/AR, "
                                       "recognition precision/recall/ROC AUC and per-frame times "
                                       "against the renderer's ground truth");
  cmd->add_option("--heaps", c.heaps, "Heaps in all, sizes assigned round-robin")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  a->cmd = cmd;
  AddSizesOption(cmd, a->sizes, "heaps take the sizes round-robin, and each size is reported");
  cmd->add_option("--seed", c.first_seed, "First heap seed (heap i has seed + i)")
      ->capture_default_str();
  AddJobsOption(cmd, a->jobs);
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
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config_file);
  cmd->add_option("--pictures", c.pictures,
                  "Write the first view of the first this many heaps as PNGs (colour | true "
                  "instances | ours, the target outlined in yellow) into --pictures-dir")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--pictures-dir", c.pictures_dir, "Folder of those pictures")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    ObjectSet set = OpenObjectSet(a->objects);
    PerceptionEvalConfig config = a->config;
    config.jobs = ResolveJobs(a->jobs);
    config.sizes = ParseSizes(a->sizes);
    // the heap and the recogniser from the configuration, the flags given over it
    const SimulationConfig file = LoadCommandConfig(a->config_file);
    config.heap = file.heap;
    if (a->cmd->count("--threshold") == 0) config.recognition = file.trial.perception.recognition;
    config.segmentation = file.trial.perception.segmentation;
    const auto t0 = Clock::now();
    const std::vector<HeapPerception> results =
        EvaluatePerception(set, config, [&](int done, int total) {
          PrintProgress("eval perception", done, total,
                        std::chrono::duration<double>(Clock::now() - t0).count());
        });
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<double> levels = {config.noise_sigma};
    levels.insert(levels.end(), config.noise_sweep.begin(), config.noise_sweep.end());

    // heaps by size (0 = all); failed heaps are counted and left out
    int failed = 0;
    for (const HeapPerception& h : results) {
      if (!h.error.empty()) {
        ++failed;
        std::fprintf(stderr, "note: heap seed %llu: %s\n", static_cast<unsigned long long>(h.seed),
                     h.error.c_str());
      }
    }
    std::vector<int> groups = config.sizes;
    groups.push_back(0);
    nlohmann::json out = {{"heaps", config.heaps},
                          {"failed", failed},
                          {"jobs", config.jobs},
                          {"first_seed", config.first_seed},
                          {"k_views", config.k_views},
                          {"k_tilted", config.k_tilted},
                          {"threshold", config.recognition.threshold},
                          {"margin_floor", config.recognition.margin_floor},
                          {"margin", config.recognition.margin},
                          {"min_gt_area", config.min_gt_area},
                          {"segmentation", config.segmentation},
                          {"search_views", config.search_views},
                          {"noise_sigma_m", config.noise_sigma},
                          {"wall_s", wall},
                          {"groups", nlohmann::json::array()},
                          {"noise_sweep", nlohmann::json::array()}};
    std::printf(
        "\nmask AP/AR (COCO, IoU .50:.05:.95; ground truth under %d px ignored), noise sigma %.4f "
        "m\n",
        config.min_gt_area, config.noise_sigma);
    std::printf("%6s %6s | %-26s | %-26s | %-26s\n", "N", "heaps", "ours: AP  AP50  AP75  AR",
                "depth only: AP AP50 AP75 AR", "clustering: AP AP50 AP75 AR");
    for (int g : groups) {
      std::vector<const HeapPerception*> hs;
      std::vector<const ImageMatches*> ours, depth_only, base;
      for (const HeapPerception& h : results) {
        if (!h.error.empty() || (g != 0 && h.num_objects != g)) continue;
        hs.push_back(&h);
        ours.push_back(&h.ours[0]);
        depth_only.push_back(&h.ours_depth[0]);
        base.push_back(&h.baseline[0]);
      }
      const ApSummary so = CocoMaskAp(ours), sd = CocoMaskAp(depth_only), sb = CocoMaskAp(base);
      const RecognitionSummary rg = SummarizeRecognition(hs, true, config.recognition);
      const RecognitionSummary rp = SummarizeRecognition(hs, false, config.recognition);
      std::printf(
          "%6s %6zu | %5.1f %5.1f %5.1f %5.1f    | %5.1f %5.1f %5.1f %5.1f    | %5.1f %5.1f %5.1f "
          "%5.1f\n",
          g == 0 ? "all" : std::to_string(g).c_str(), hs.size(), so.ap, so.ap50, so.ap75, so.ar,
          sd.ap, sd.ap50, sd.ap75, sd.ar, sb.ap, sb.ap50, sb.ap75, sb.ar);
      std::printf(
          "       recognition, ground-truth masks: P %.3f R %.3f AUC %.3f (R on >= half visible "
          "%.3f, %d heaps)\n",
          rg.precision, rg.recall, rg.auc, rg.recall_half_visible, rg.half_visible);
      std::printf(
          "       recognition, our masks:          P %.3f R %.3f AUC %.3f (R on >= half visible "
          "%.3f, %d heaps)\n",
          rp.precision, rp.recall, rp.auc, rp.recall_half_visible, rp.half_visible);
      out["groups"].push_back({{"num_objects", g == 0 ? "all" : std::to_string(g)},
                               {"heaps", hs.size()},
                               {"ours", ApJson(so)},
                               {"ours_depth_only", ApJson(sd)},
                               {"clustering", ApJson(sb)},
                               {"recognition_gt_masks", RecJson(rg)},
                               {"recognition_our_masks", RecJson(rp)}});
    }
    // recognition by how much of the target is visible, over the first and the search views
    {
      std::vector<const HeapPerception*> hs;
      for (const HeapPerception& h : results) {
        if (h.error.empty()) hs.push_back(&h);
      }
      const std::vector<VisibilityBin> bins = RecognitionByVisibility(hs);
      std::printf(
          "\nrecognition on our masks by the target's visible fraction (first view + %d search "
          "views per heap; the best mask is taken above %.2f, or above %.2f and %.2f over the "
          "next)\n",
          config.search_views, config.recognition.threshold, config.recognition.margin_floor,
          config.recognition.margin);
      std::printf("  %-16s %6s %9s %8s %10s %9s %9s\n", "visible", "views", "masked", "recall",
                  "R(masked)", "precision", "wrong");
      out["recognition_by_visibility"] = nlohmann::json::array();
      for (const VisibilityBin& b : bins) {
        char name[32];
        if (b.to == 0) {
          std::snprintf(name, sizeof name, "hidden");
        } else {
          std::snprintf(name, sizeof name, "%.0f-%.0f%%", 100 * b.from, 100 * b.to);
        }
        PrintBin(name, b);
        out["recognition_by_visibility"].push_back(BinJson(b));
      }
      const VisibilityBin quarter = RecognitionAtLeast(hs, 0.25);
      PrintBin(">= 25%", quarter);
      const VisibilityBin every = RecognitionAtLeast(hs, -1.0);
      PrintBin("all views", every);
      std::printf(
          "  (masked: one of our masks is the target; recall: views where the chosen mask is the "
          "target; R(masked): the same over masked views; wrong: a mask not the target chosen, "
          "per view)\n");
      out["recognition_at_least_quarter_visible"] = BinJson(quarter);
      out["recognition_all_views"] = BinJson(every);
    }
    // AP against the noise level
    if (levels.size() > 1) {
      std::printf("\nAP vs depth noise (all sizes)\n%10s %8s %8s %8s %8s\n", "sigma_m", "ours_AP",
                  "ours_AR", "clus_AP", "clus_AR");
      for (size_t l = 0; l < levels.size(); ++l) {
        std::vector<const ImageMatches*> ours, base;
        for (const HeapPerception& h : results) {
          if (!h.error.empty()) continue;
          ours.push_back(&h.ours[l]);
          base.push_back(&h.baseline[l]);
        }
        const ApSummary so = CocoMaskAp(ours), sb = CocoMaskAp(base);
        std::printf("%10.4f %8.1f %8.1f %8.1f %8.1f\n", levels[l], so.ap, so.ar, sb.ap, sb.ar);
        out["noise_sweep"].push_back(
            {{"sigma_m", levels[l]}, {"ours", ApJson(so)}, {"clustering", ApJson(sb)}});
      }
    }
    // per-frame times (each measured on one worker thread)
    std::vector<double> seg, seg_depth, clus, rec, both;
    for (const HeapPerception& h : results) {
      if (!h.error.empty()) continue;
      seg.push_back(h.segment_ms), clus.push_back(h.cluster_ms), rec.push_back(h.recognize_ms);
      seg_depth.push_back(h.depth_segment_ms);
      both.push_back(h.segment_ms + h.recognize_ms);
    }
    std::printf("\nper %dx%d frame, one thread each (%d workers): median / p95 ms\n", 512, 384,
                config.jobs);
    std::printf("  segmentation (ours)      %7.2f / %7.2f\n", Quantile(seg, 0.5),
                Quantile(seg, 0.95));
    std::printf("  segmentation, depth only %7.2f / %7.2f\n", Quantile(seg_depth, 0.5),
                Quantile(seg_depth, 0.95));
    std::printf("  recognition (our masks)  %7.2f / %7.2f\n", Quantile(rec, 0.5),
                Quantile(rec, 0.95));
    std::printf("  segmentation+recognition %7.2f / %7.2f\n", Quantile(both, 0.5),
                Quantile(both, 0.95));
    std::printf("  clustering baseline      %7.2f / %7.2f\n", Quantile(clus, 0.5),
                Quantile(clus, 0.95));
    std::printf("%d heaps (%d failed) in %.1f s\n", config.heaps, failed, wall);
    out["timing"] = {{"segmentation", TimeJson(seg)},
                     {"segmentation_depth_only", TimeJson(seg_depth)},
                     {"recognition", TimeJson(rec)},
                     {"segmentation_plus_recognition", TimeJson(both)},
                     {"clustering", TimeJson(clus)}};
    out["per_heap"] = nlohmann::json::array();
    for (const HeapPerception& h : results) out["per_heap"].push_back(HeapJson(h));
    if (!a->json.empty()) WriteFileAtomic(a->json, out.dump(2) + "\n");
  });
}

}  // namespace

void RegisterPerceptionEvalCommands(CLI::App& app, CLI::App* eval) {
  RegisterTargetImages(app);
  RegisterPerceptionEval(eval);
}

}  // namespace mechsearch::cli
