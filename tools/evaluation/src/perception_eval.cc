#include "mechsearch/evaluation/perception_eval.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "mechsearch/base/random.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/perception/target_views.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// a ground-truth id image as CV_32SC1
cv::Mat ToLabels32(const cv::Mat& gt) {
  if (gt.type() == CV_32SC1) return gt;
  CV_Assert(gt.type() == CV_16UC1);
  cv::Mat out;
  gt.convertTo(out, CV_32SC1);
  return out;
}

// pixels of each label 1..count of a CV_16UC1 id image (index k - 1), in one pass
std::vector<int> LabelCounts(const cv::Mat& modal, int count) {
  CV_Assert(modal.type() == CV_16UC1);
  std::vector<int> n(static_cast<size_t>(count), 0);
  for (int r = 0; r < modal.rows; ++r) {
    const uint16_t* row = modal.ptr<uint16_t>(r);
    for (int c = 0; c < modal.cols; ++c) {
      if (row[c] > 0 && row[c] <= count) ++n[row[c] - 1u];
    }
  }
  return n;
}

// recognition on our masks of one view, and which of the masks are the target
struct ViewRecognition {
  RecognitionView view;
  std::vector<double> conf;     // per mask
  std::vector<char> is_target;  // per mask
};

}  // namespace

std::vector<std::vector<double>> MaskIous(const cv::Mat& pred_labels, int pred_count,
                                          const cv::Mat& gt_labels, int gt_count,
                                          std::vector<int>* gt_areas) {
  const cv::Mat gt = ToLabels32(gt_labels);
  CV_Assert(pred_labels.type() == CV_32SC1 && pred_labels.size() == gt.size());
  // joint histogram of (prediction, ground truth) labels
  const size_t np = static_cast<size_t>(pred_count) + 1, ng = static_cast<size_t>(gt_count) + 1;
  std::vector<int> joint(np * ng, 0);
  for (int r = 0; r < gt.rows; ++r) {
    const int* p = pred_labels.ptr<int>(r);
    const int* g = gt.ptr<int>(r);
    for (int c = 0; c < gt.cols; ++c) {
      const size_t pi = p[c] >= 0 && p[c] <= pred_count ? static_cast<size_t>(p[c]) : 0;
      const size_t gi = g[c] >= 0 && g[c] <= gt_count ? static_cast<size_t>(g[c]) : 0;
      ++joint[pi * ng + gi];
    }
  }
  std::vector<int> parea(np, 0), garea(ng, 0);
  for (size_t pi = 0; pi < np; ++pi) {
    for (size_t gi = 0; gi < ng; ++gi)
      parea[pi] += joint[pi * ng + gi], garea[gi] += joint[pi * ng + gi];
  }
  std::vector<std::vector<double>> iou(static_cast<size_t>(pred_count),
                                       std::vector<double>(static_cast<size_t>(gt_count), 0.0));
  for (size_t pi = 1; pi < np; ++pi) {
    for (size_t gi = 1; gi < ng; ++gi) {
      const int inter = joint[pi * ng + gi];
      if (inter > 0)
        iou[pi - 1][gi - 1] = static_cast<double>(inter) / (parea[pi] + garea[gi] - inter);
    }
  }
  if (gt_areas) gt_areas->assign(garea.begin() + 1, garea.end());
  return iou;
}

ImageMatches MatchInstances(const Segmentation& pred, const cv::Mat& gt_labels, int gt_count,
                            int min_gt_area) {
  std::vector<int> gt_area;
  const std::vector<std::vector<double>> iou =
      MaskIous(pred.labels, pred.count, gt_labels, gt_count, &gt_area);
  ImageMatches out;
  // ground truth: visible instances, the small ones ignored; absent ones do not exist
  std::vector<int> gts;
  std::vector<char> ignored;
  for (int g = 0; g < gt_count; ++g) {
    if (gt_area[static_cast<size_t>(g)] == 0) continue;
    const bool ig = gt_area[static_cast<size_t>(g)] < min_gt_area;
    gts.push_back(g);
    ignored.push_back(ig);
    out.num_gt += !ig;
  }
  // non-ignored ground truth first, as COCO sorts them
  std::vector<size_t> gorder(gts.size());
  std::iota(gorder.begin(), gorder.end(), 0);
  std::stable_sort(gorder.begin(), gorder.end(),
                   [&](size_t a, size_t b) { return ignored[a] < ignored[b]; });
  // detections by descending score (stable)
  std::vector<int> dorder(static_cast<size_t>(pred.count));
  std::iota(dorder.begin(), dorder.end(), 0);
  std::stable_sort(dorder.begin(), dorder.end(), [&](int a, int b) {
    return pred.scores[static_cast<size_t>(a)] > pred.scores[static_cast<size_t>(b)];
  });
  out.scores.resize(static_cast<size_t>(pred.count));
  for (int d = 0; d < pred.count; ++d)
    out.scores[static_cast<size_t>(d)] = pred.scores[static_cast<size_t>(d)];
  out.status.assign(kIouThresholds, std::vector<signed char>(static_cast<size_t>(pred.count), 0));
  for (int t = 0; t < kIouThresholds; ++t) {
    std::vector<char> taken(gts.size(), 0);
    for (int d : dorder) {
      double best = std::min(IouThreshold(t), 1.0 - 1e-10);
      int m = -1;
      for (size_t oi = 0; oi < gorder.size(); ++oi) {
        const size_t gi = gorder[oi];
        if (taken[gi]) continue;
        // once matched to a real instance, do not fall back to an ignored one
        if (m >= 0 && !ignored[static_cast<size_t>(m)] && ignored[gi]) break;
        const double v = iou[static_cast<size_t>(d)][static_cast<size_t>(gts[gi])];
        if (v < best) continue;
        best = v;
        m = static_cast<int>(gi);
      }
      signed char& s = out.status[static_cast<size_t>(t)][static_cast<size_t>(d)];
      if (m < 0) {
        s = 0;
      } else {
        taken[static_cast<size_t>(m)] = 1;
        s = ignored[static_cast<size_t>(m)] ? -1 : 1;
      }
    }
  }
  return out;
}

ApSummary CocoMaskAp(const std::vector<const ImageMatches*>& images, int max_dets) {
  ApSummary out;
  out.images = static_cast<int>(images.size());
  for (const ImageMatches* im : images)
    out.gt += im->num_gt, out.detections += static_cast<int>(im->scores.size());
  if (out.gt == 0) {
    out.ap = out.ap50 = out.ap75 = out.ar = -1;
    return out;
  }
  double ap_sum = 0, ar_sum = 0;
  for (int t = 0; t < kIouThresholds; ++t) {
    // every image's top max_dets detections, by descending score (ties: image, then rank order)
    struct Det {
      double score;
      int image, index;
      signed char status;
    };
    std::vector<Det> dets;
    for (size_t i = 0; i < images.size(); ++i) {
      const ImageMatches& im = *images[i];
      std::vector<int> order(im.scores.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return im.scores[static_cast<size_t>(a)] > im.scores[static_cast<size_t>(b)];
      });
      for (size_t r = 0; r < order.size() && static_cast<int>(r) < max_dets; ++r) {
        const int d = order[r];
        dets.push_back({im.scores[static_cast<size_t>(d)], static_cast<int>(i), static_cast<int>(r),
                        im.status[static_cast<size_t>(t)][static_cast<size_t>(d)]});
      }
    }
    std::stable_sort(dets.begin(), dets.end(), [](const Det& a, const Det& b) {
      if (a.score != b.score) return a.score > b.score;
      return a.image != b.image ? a.image < b.image : a.index < b.index;
    });
    std::vector<double> precision, recall;
    double tp = 0, fp = 0;
    for (const Det& d : dets) {
      if (d.status < 0) continue;
      (d.status ? tp : fp) += 1;
      precision.push_back(tp / (tp + fp));
      recall.push_back(tp / out.gt);
    }
    // precision envelope, then 101 recall points
    for (size_t i = precision.size(); i-- > 1;)
      precision[i - 1] = std::max(precision[i - 1], precision[i]);
    double ap = 0;
    for (int k = 0; k <= 100; ++k) {
      const double r = k / 100.0;
      const auto it = std::lower_bound(recall.begin(), recall.end(), r);
      if (it != recall.end()) ap += precision[static_cast<size_t>(it - recall.begin())];
    }
    ap /= 101.0;
    const double ar = recall.empty() ? 0.0 : recall.back();
    ap_sum += ap, ar_sum += ar;
    if (t == 0) out.ap50 = 100 * ap;
    if (t == 5) out.ap75 = 100 * ap;
  }
  out.ap = 100 * ap_sum / kIouThresholds;
  out.ar = 100 * ar_sum / kIouThresholds;
  return out;
}

SegmentationParams SegmentationParamsForNoise(double sigma, SegmentationParams base) {
  SegmentationParams p = std::move(base);
  if (sigma <= 0) return p;
  // a median filter first; thresholds above what the filtered noise reaches
  p.smooth = 5;
  p.jump = std::max(p.jump, 6.0 * sigma);
  p.crease = std::max(p.crease, 4.0 * sigma);
  p.crease_step = 3;
  p.foreground.floor_margin = std::max(p.foreground.floor_margin, 4.0 * sigma);
  return p;
}

ClusteringParams ClusteringParamsForNoise(double sigma) {
  ClusteringParams p;
  if (sigma <= 0) return p;
  p.tolerance = std::max(p.tolerance, 4.0 * sigma);
  p.foreground.floor_margin = std::max(p.foreground.floor_margin, 4.0 * sigma);
  return p;
}

// one view for people: the colour image, the true instances, ours from depth alone and
// ours with the colour cues side by side, the target's true outline in yellow on each
void WriteSegmentationPicture(const std::string& dir, uint64_t seed, const Frame& f,
                              const Segmentation& depth_only, const Segmentation& ours,
                              int target) {
  auto colourized = [](const cv::Mat& labels32) {
    cv::Mat labels16;
    labels32.convertTo(labels16, CV_16U);
    return ColorizeLabels(labels16);
  };
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(f.modal == target + 1, outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Mat> panels = {f.rgb.clone(), ColorizeLabels(f.modal),
                                 colourized(depth_only.labels), colourized(ours.labels)};
  const char* titles[] = {"colour", "true instances", "ours, depth only", "ours, RGB-D"};
  for (size_t k = 0; k < panels.size(); ++k) {
    cv::drawContours(panels[k], outline, -1, cv::Scalar(255, 255, 0), 1);
    cv::putText(panels[k], titles[k], {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  cv::Mat row;
  cv::hconcat(panels, row);
  std::filesystem::create_directories(dir);
  WritePng(std::filesystem::path(dir) / ("heap_" + std::to_string(seed) + ".png"), row);
}

namespace {

// what the evaluation of one heap shares: its configuration, camera, bin and target, and the
// target's recogniser
struct HeapContext {
  const PerceptionEvalConfig& config;
  const Camera& cam;
  const BinSpec& bin;
  const TargetRecognizer& recognizer;
  int gt_count = 0, target = -1;
  uint64_t seed = 0;
};

// recognition on our masks of one view: a mask "is" the target when most of it lies on the
// target (a target cut in two by an occluder gives two such masks; either is right)
ViewRecognition RecogniseView(const HeapContext& h, const Frame& frame, const cv::Mat& depth,
                              const Segmentation& ours) {
  ViewRecognition out_view;
  RecognitionView& v = out_view.view;
  const auto t3 = Clock::now();
  const Recognition rec =
      RecognizeTarget(h.recognizer, frame.rgb, depth, h.cam, ours.labels, ours.count);
  v.recognize_ms = Ms(t3, Clock::now());
  std::vector<int> gt_area;
  const std::vector<std::vector<double>> iou =
      MaskIous(ours.labels, ours.count, frame.modal, h.gt_count, &gt_area);
  std::vector<char>& view_is_target = out_view.is_target;
  out_view.conf = rec.confidences;
  view_is_target.assign(static_cast<size_t>(ours.count), 0);
  const size_t t = static_cast<size_t>(h.target);
  for (int p = 0; p < ours.count; ++p) {
    const double u = iou[static_cast<size_t>(p)][t];
    const double area = ours.areas[static_cast<size_t>(p)];
    const double inter = u * (area + gt_area[t]) / (1.0 + u);
    const bool is_target = inter >= h.config.target_share * area;
    view_is_target[static_cast<size_t>(p)] = is_target;
    double& slot = is_target ? v.target_conf : v.best_other_conf;
    slot = std::max(slot, rec.confidences[static_cast<size_t>(p)]);
    v.target_masked = v.target_masked || is_target;
  }
  v.chosen = rec.target > 0;
  v.correct = v.chosen && view_is_target[static_cast<size_t>(rec.target - 1)];
  return out_view;
}

// the depth image at a noise level (0: as rendered)
cv::Mat NoisyDepth(const HeapContext& h, const cv::Mat& depth, double sigma, uint64_t stream) {
  if (sigma <= 0) return depth;
  DepthNoiseParams np = h.config.noise;
  np.sigma = sigma;
  return ApplyDepthNoise(depth, h.cam, np, DeriveSeed(h.seed, stream));
}

// both segmenters and the baseline at every noise level; at the main level the times, the
// picture and the recognition on our masks. Returns the main level's depth image.
cv::Mat EvaluateLevels(const HeapContext& h, const Frame& f, const std::vector<double>& levels,
                       bool picture, HeapPerception& out) {
  const PerceptionEvalConfig& config = h.config;
  cv::Mat depth0;
  for (size_t l = 0; l < levels.size(); ++l) {
    const cv::Mat depth = NoisyDepth(h, f.depth, levels[l], 77 + l);
    const SegmentationParams sp = SegmentationParamsForNoise(levels[l], config.segmentation);
    const auto t0 = Clock::now();
    Segmentation ours = SegmentRgbd(depth, f.rgb, h.cam, h.bin, sp);
    const auto t1 = Clock::now();
    Segmentation base = ClusterEuclidean(depth, h.cam, h.bin, ClusteringParamsForNoise(levels[l]));
    const auto t2 = Clock::now();
    const Segmentation depth_only = SegmentDepth(depth, h.cam, h.bin, sp);
    const auto t3 = Clock::now();
    out.ours.push_back(MatchInstances(ours, f.modal, h.gt_count, config.min_gt_area));
    out.ours_depth.push_back(MatchInstances(depth_only, f.modal, h.gt_count, config.min_gt_area));
    out.baseline.push_back(MatchInstances(base, f.modal, h.gt_count, config.min_gt_area));
    if (l != 0) continue;
    depth0 = depth;
    if (picture)
      WriteSegmentationPicture(config.pictures_dir, out.seed, f, depth_only, ours, h.target);
    out.segment_ms = Ms(t0, t1);
    out.cluster_ms = Ms(t1, t2);
    out.depth_segment_ms = Ms(t2, t3);
    // recognition on our masks
    ViewRecognition first = RecogniseView(h, f, depth, ours);
    first.view.target_visible = out.target_visible;
    out.recognize_ms = first.view.recognize_ms;
    out.views.push_back(first.view);
    out.pred_conf = std::move(first.conf);
    out.pred_is_target = std::move(first.is_target);
  }
  return depth0;
}

// recognition on the ground-truth masks of at least min_gt_area pixels
void RecogniseGroundTruth(const HeapContext& h, const Frame& f, const cv::Mat& depth0,
                          HeapPerception& out) {
  const cv::Mat gt = ToLabels32(f.modal);
  const std::vector<MaskDescriptor> desc =
      h.recognizer.Describe(f.rgb, depth0, h.cam.fx, gt, h.gt_count);
  for (int g = 0; g < h.gt_count; ++g) {
    if (desc[static_cast<size_t>(g)].pixels < h.config.min_gt_area) continue;
    out.gt_conf.push_back(h.recognizer.Confidence(desc[static_cast<size_t>(g)]));
    out.gt_is_target.push_back(g == h.target);
  }
}

// a search: the largest visible object that is not the target leaves, the heap settles, and
// the target is recognised again (main noise level)
void EvaluateSearchViews(const HeapContext& h, HeapScene scene, const Frame& f, double level,
                         Renderer& renderer, HeapPerception& out) {
  HeapSim sim(std::move(scene));
  const size_t target = static_cast<size_t>(h.target);
  std::vector<int> visible = LabelCounts(f.modal, h.gt_count);
  for (int v = 1; v <= h.config.search_views; ++v) {
    int largest = -1, largest_pixels = 0;
    for (int k = 0; k < h.gt_count; ++k) {
      if (k == h.target || sim.parked(k)) continue;
      const int n = visible[static_cast<size_t>(k)];
      if (n > largest_pixels) largest = k, largest_pixels = n;
    }
    if (largest < 0) break;
    sim.Park(largest);
    sim.Settle(1.0, 0.01, 0.2);
    if (!sim.InBin(h.target)) break;
    for (int k = 0; k < h.gt_count; ++k) {
      if (k != h.target && !sim.parked(k) && !sim.InBin(k)) sim.Park(k);
    }
    Frame fv =
        renderer.Render(sim.model(), sim.data(), h.cam, kRenderDepth | kRenderModal | kRenderRgb);
    const cv::Mat depth = NoisyDepth(h, fv.depth, level, 177 + static_cast<uint64_t>(v));
    const Segmentation ours = SegmentRgbd(depth, fv.rgb, h.cam, h.bin,
                                          SegmentationParamsForNoise(level, h.config.segmentation));
    RecognitionView view = RecogniseView(h, fv, depth, ours).view;
    view.removed = v;
    visible = LabelCounts(fv.modal, h.gt_count);
    const std::vector<cv::Mat> amodal = renderer.RenderAmodal(sim.model(), sim.data(), h.cam);
    const int whole = cv::countNonZero(amodal[target]);
    view.target_visible = whole > 0 ? static_cast<double>(visible[target]) / whole : 0.0;
    out.views.push_back(view);
  }
}

// one heap: generate, render, segment both ways at every noise level, recognise
void EvaluateOneHeap(const ObjectSet& objects, const PerceptionEvalConfig& config,
                     const std::vector<double>& levels, int i,
                     std::map<int, HeapGenerator>& generators, Renderer& renderer,
                     HeapPerception& out) {
  out.seed = config.first_seed + static_cast<uint64_t>(i);
  out.num_objects = config.sizes[static_cast<size_t>(i) % config.sizes.size()];
  auto it = generators.find(out.num_objects);
  if (it == generators.end()) {
    HeapConfig hc = config.heap;
    hc.num_objects = out.num_objects;
    it = generators.try_emplace(out.num_objects, objects, hc).first;
  }
  HeapGenerator& gen = it->second;
  HeapScene scene = gen.Generate(out.seed, renderer);
  const Camera& cam = gen.config().camera;
  Frame f = renderer.Render(scene.world->model(), scene.world->data(), cam,
                            kRenderDepth | kRenderModal | kRenderRgb);
  const int target = scene.heap.target;
  if (target < 0) throw std::runtime_error("heap without a target");
  const HeapObject& target_object = scene.heap.objects[static_cast<size_t>(target)];
  out.target_visible = target_object.visible_fraction;
  // the target's image set (a function of the object alone)
  TargetViewParams vp;
  vp.k = config.k_views;
  vp.tilted = config.k_tilted;
  vp.seed = static_cast<uint64_t>(target_object.set_index);
  vp.bin = gen.config().bin;
  vp.camera = cam;
  vp.physics = gen.config().physics;
  const TargetRecognizer recognizer(
      RenderTargetViews(scene.models[static_cast<size_t>(target)], vp, renderer),
      config.recognition);
  const HeapContext h{
      config, cam,     gen.config().bin, recognizer, static_cast<int>(scene.heap.objects.size()),
      target, out.seed};
  const cv::Mat depth0 = EvaluateLevels(h, f, levels, i < config.pictures, out);
  RecogniseGroundTruth(h, f, depth0, out);
  if (config.search_views > 0)
    EvaluateSearchViews(h, std::move(scene), f, levels[0], renderer, out);
}

}  // namespace

std::vector<HeapPerception> EvaluatePerception(const ObjectSet& objects,
                                               const PerceptionEvalConfig& config,
                                               const std::function<void(int, int)>& progress) {
  const int total = std::max(0, config.heaps);
  if (config.pictures > 0 && config.pictures_dir.empty()) {
    throw std::runtime_error("pictures asked for without a folder to write them into");
  }
  std::vector<HeapPerception> results(static_cast<size_t>(total));
  std::vector<double> levels = {config.noise_sigma};
  levels.insert(levels.end(), config.noise_sweep.begin(), config.noise_sweep.end());
  // each worker: a generator per heap size and one renderer (one GL context per thread); a
  // heap that fails keeps only its error
  struct Worker {
    std::map<int, HeapGenerator> generators;
    Renderer renderer;
  };
  WorkerPoolOptions pool;
  pool.workers = config.jobs;
  pool.progress = progress;
  pool.progress_period_s = 0.2;
  ParallelFor(
      total, pool, [](int) { return std::make_unique<Worker>(); },
      [&](std::unique_ptr<Worker>& w, int i) {
        HeapPerception& out = results[static_cast<size_t>(i)];
        try {
          EvaluateOneHeap(objects, config, levels, i, w->generators, w->renderer, out);
        } catch (const std::runtime_error& e) {
          out.error = e.what();
          out.ours.clear(), out.ours_depth.clear(), out.baseline.clear(), out.gt_conf.clear(),
              out.gt_is_target.clear();
          out.pred_conf.clear(), out.pred_is_target.clear(), out.views.clear();
        }
      });
  return results;
}

RecognitionSummary SummarizeRecognition(const std::vector<const HeapPerception*>& heaps,
                                        bool ground_truth_masks, const RecognitionParams& params) {
  RecognitionSummary s;
  std::vector<double> all_scores;
  std::vector<char> all_pos;
  int half_correct = 0;
  for (const HeapPerception* h : heaps) {
    const std::vector<double>& conf = ground_truth_masks ? h->gt_conf : h->pred_conf;
    const std::vector<char>& pos = ground_truth_masks ? h->gt_is_target : h->pred_is_target;
    ++s.heaps;
    all_scores.insert(all_scores.end(), conf.begin(), conf.end());
    all_pos.insert(all_pos.end(), pos.begin(), pos.end());
    const bool visible = std::find(pos.begin(), pos.end(), 1) != pos.end();
    s.target_visible += visible;
    const bool half = visible && h->target_visible >= 0.5;
    s.half_visible += half;
    if (conf.empty()) continue;
    const size_t best =
        static_cast<size_t>(std::max_element(conf.begin(), conf.end()) - conf.begin());
    double second = 0;
    for (size_t i = 0; i < conf.size(); ++i) {
      if (i != best) second = std::max(second, conf[i]);
    }
    if (!TakesBestAsTarget(conf[best], second, params)) continue;
    ++s.chosen;
    if (pos[best]) {
      ++s.correct;
      half_correct += half;
    }
  }
  s.precision = s.chosen ? static_cast<double>(s.correct) / s.chosen : 0.0;
  s.recall = s.target_visible ? static_cast<double>(s.correct) / s.target_visible : 0.0;
  s.recall_half_visible = s.half_visible ? static_cast<double>(half_correct) / s.half_visible : 0.0;
  s.auc = RocAuc(all_scores, all_pos);
  return s;
}

namespace {

void Count(VisibilityBin& b, const RecognitionView& v) {
  ++b.views;
  b.target_masked += v.target_masked;
  b.chosen += v.chosen;
  b.correct += v.correct;
  b.wrong += v.chosen && !v.correct;
}

void Finish(VisibilityBin& b) {
  auto share = [](int n, int d) { return d > 0 ? static_cast<double>(n) / d : 0.0; };
  b.recall = share(b.correct, b.views);
  b.recall_masked = share(b.correct, b.target_masked);
  b.precision = share(b.correct, b.chosen);
  b.wrong_rate = share(b.wrong, b.views);
}

}  // namespace

std::vector<VisibilityBin> RecognitionByVisibility(
    const std::vector<const HeapPerception*>& heaps) {
  std::vector<VisibilityBin> bins = {{0, 0}, {0, 0.25}, {0.25, 0.5}, {0.5, 0.75}, {0.75, 1.0}};
  for (const HeapPerception* h : heaps) {
    for (const RecognitionView& v : h->views) {
      size_t i = 0;
      if (v.target_visible > 0)
        i = std::min<size_t>(4, 1 + static_cast<size_t>(4 * v.target_visible));
      Count(bins[i], v);
    }
  }
  for (VisibilityBin& b : bins) Finish(b);
  return bins;
}

VisibilityBin RecognitionAtLeast(const std::vector<const HeapPerception*>& heaps,
                                 double min_visible) {
  VisibilityBin b{min_visible, 1.0};
  for (const HeapPerception* h : heaps) {
    for (const RecognitionView& v : h->views) {
      if (v.target_visible >= min_visible) Count(b, v);
    }
  }
  Finish(b);
  return b;
}

}  // namespace mechsearch
