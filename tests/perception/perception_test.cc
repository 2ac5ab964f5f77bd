// Perception on rendered scenes with known ground truth: segmentation, recognition, noise,
// and the evaluation metrics.
#include <cmath>
#include <limits>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "../support/mujoco_test.h"
#include "mechsearch/evaluation/perception_eval.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/perception/segmentation.h"
#include "mechsearch/perception/sensor_noise.h"
#include "mechsearch/perception/target_views.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/renderer.h"
#include "mechsearch/sim/scene.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {
namespace {

// the first object of a family in the small set
ObjectModel FirstOfFamily(const std::string& family) {
  const ObjectSet& set = testing::SmallObjectSet();
  for (size_t i = 0; i < set.size(); ++i) {
    if (set.summaries()[i].family == family) return set.Load(i);
  }
  throw std::runtime_error("no " + family + " in the small set");
}

// a flat plate of the given size and colour (centre of mass at the origin)
ObjectModel Plate(double sx, double sy, double sz, const Eigen::Vector4f& rgba) {
  ObjectModel o;
  o.name = "plate";
  o.family = "box";
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back((i & 1 ? 0.5 : -0.5) * sx, (i & 2 ? 0.5 : -0.5) * sy,
                         (i & 4 ? 0.5 : -0.5) * sz);
  }
  o.hulls = {corners};
  o.visual = ConvexHullMesh(corners);
  SetMassFromHulls(o, 500);
  o.rgba = rgba;
  return o;
}

// best IoU of a ground-truth mask with any instance
double BestIou(const Segmentation& seg, const cv::Mat& gt_mask) {
  double best = 0;
  for (int k = 1; k <= seg.count; ++k) {
    const cv::Mat m = seg.Mask(k);
    const int inter = cv::countNonZero(m & gt_mask), uni = cv::countNonZero(m | gt_mask);
    if (uni > 0) best = std::max(best, static_cast<double>(inter) / uni);
  }
  return best;
}

class PerceptionTest : public testing::MujocoTest {
 protected:
  // objects dropped apart onto the floor and settled; `parked` objects are held out of view
  void DropApart(const std::vector<Eigen::Vector2d>& xy, int parked = 0) {
    spec_.objects.clear();
    for (size_t k = 0; k < models_.size(); ++k) {
      const Eigen::Vector3d p =
          k < xy.size() ? Eigen::Vector3d(xy[k].x(), xy[k].y(), models_[k].BoundingRadius() + 0.01)
                        : Eigen::Vector3d(3.0 + static_cast<double>(k), 3.0, 0.5);
      spec_.objects.push_back(
          {&models_[k], p,
           Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + static_cast<double>(k),
                                                Eigen::Vector3d(1, 1, 0).normalized()))});
    }
    world_.emplace(World::FromXml(BuildMjcf(spec_)));
    mjModel* m = world_->model();
    mjData* d = world_->data();
    for (int s = 0; s < 500; ++s) {
      mj_step(m, d);
      for (int k = static_cast<int>(models_.size()) - parked; k < static_cast<int>(models_.size());
           ++k)
        Hold(k, spec_.objects[static_cast<size_t>(k)].position);
    }
    mju_zero(d->qvel, m->nv);
    mj_forward(m, d);
  }
  // pins object k at p, level (zero velocity)
  void Hold(int k, const Eigen::Vector3d& p) {
    mjtNum* q = world_->data()->qpos + ObjectQposAddress(world_->model(), k);
    q[0] = p.x(), q[1] = p.y(), q[2] = p.z();
    q[3] = 1, q[4] = q[5] = q[6] = 0;
    mju_zero(world_->data()->qvel + ObjectDofAddress(world_->model(), k), 6);
  }
  // recognition on the frame's ground-truth masks (objects 1..count)
  Recognition RecognizeOnTruth(const TargetRecognizer& recognizer, const Frame& f, int count) {
    cv::Mat gt;
    f.modal.convertTo(gt, CV_32SC1);
    return RecognizeTarget(recognizer, f.rgb, f.depth, spec_.camera, gt, count);
  }
  Frame RenderAll() {
    return renderer_.Render(world_->model(), world_->data(), spec_.camera,
                            kRenderDepth | kRenderModal | kRenderRgb);
  }

  SceneSpec spec_;
  std::vector<ObjectModel> models_;
  std::optional<World> world_;
  Renderer renderer_;
};

TEST_F(PerceptionTest, SegmentationRecoversIsolatedObjects) {
  for (const char* family : {"box", "cylinder", "polytope", "cup", "ellipsoid"})
    models_.push_back(FirstOfFamily(family));
  DropApart({{-0.17, 0.09}, {0.0, 0.1}, {0.17, 0.09}, {-0.12, -0.1}, {0.12, -0.1}});
  const Frame f = RenderAll();
  const Segmentation seg = SegmentDepth(f.depth, spec_.camera, spec_.bin);
  EXPECT_EQ(seg.count, 5);
  for (int k = 0; k < 5; ++k) {
    const cv::Mat gt = f.modal == (k + 1);
    ASSERT_GT(cv::countNonZero(gt), 300) << models_[static_cast<size_t>(k)].name;
    EXPECT_GT(BestIou(seg, gt), 0.9) << models_[static_cast<size_t>(k)].name;
  }
  // the matching figures agree: every object found at IoU 0.5
  const ImageMatches im = MatchInstances(seg, f.modal, 5, 100);
  EXPECT_EQ(im.num_gt, 5);
  int tp = 0;
  for (signed char s : im.status[0]) tp += s == 1;
  EXPECT_EQ(tp, 5);
}

TEST_F(PerceptionTest, HalfOccludedTargetIsRecognised) {
  models_.push_back(FirstOfFamily("cylinder"));
  models_.push_back(FirstOfFamily("box"));
  models_.push_back(Plate(0.3, 0.3, 0.004, Eigen::Vector4f(0.55f, 0.55f, 0.6f, 1.0f)));
  DropApart({{0.0, 0.0}, {0.16, 0.08}}, 1);
  // the target's image set, rendered alone
  TargetViewParams vp;
  vp.k = 6;
  const TargetRecognizer recognizer(RenderTargetViews(models_[0], vp, renderer_));
  ASSERT_EQ(recognizer.num_views(), 6u);
  const Frame alone = RenderAll();
  const cv::Mat amodal = alone.modal == 1;
  const cv::Rect box = cv::boundingRect(amodal);
  // a plate over the left half of the target (image x is world x)
  const double top = 0.8 - [&] {
    double zmin = 1;
    for (int r = 0; r < alone.depth.rows; ++r)
      for (int c = 0; c < alone.depth.cols; ++c)
        if (amodal.at<unsigned char>(r, c))
          zmin = std::min(zmin, static_cast<double>(alone.depth.at<float>(r, c)));
    return zmin;
  }();
  const double split_u = box.x + box.width / 2.0;
  const Eigen::Vector3d split =
      spec_.camera.world_from_camera *
      spec_.camera.Deproject(split_u, box.y + box.height / 2.0, 0.8 - top);
  Hold(2, {split.x() - 0.15, split.y(), top + 0.03});
  mj_forward(world_->model(), world_->data());
  const Frame f = RenderAll();
  const cv::Mat modal = f.modal == 1;
  const double visible = static_cast<double>(cv::countNonZero(modal)) / cv::countNonZero(amodal);
  ASSERT_GT(visible, 0.35);
  ASSERT_LT(visible, 0.65);
  // on the ground-truth masks: the target scores above t_r, the other objects below
  const Recognition on_gt = RecognizeOnTruth(recognizer, f, 3);
  const double t_r = recognizer.params().threshold;
  EXPECT_GT(on_gt.confidences[0], t_r);
  EXPECT_LT(on_gt.confidences[1], t_r);
  EXPECT_LT(on_gt.confidences[2], t_r);
  EXPECT_EQ(on_gt.target, 1);
  RecordProperty("visible_fraction", std::to_string(visible));
  RecordProperty("target_confidence", std::to_string(on_gt.confidences[0]));
  RecordProperty("other_confidences",
                 std::to_string(on_gt.confidences[1]) + " " + std::to_string(on_gt.confidences[2]));
  // on our own segmentation, through the policy-facing call
  const Perception p = Perceive(f.depth, f.rgb, spec_.camera, spec_.bin, recognizer);
  ASSERT_GT(p.recognition.target, 0);
  const cv::Mat chosen = p.segmentation.Mask(p.recognition.target);
  EXPECT_GT(
      static_cast<double>(cv::countNonZero(chosen & modal)) / cv::countNonZero(chosen | modal),
      0.7);
  EXPECT_GT(p.recognition.best, t_r);
}

// the case: an object of the target's colour but another shape (as wide as it is
// long, with the target's area) is not the target; the target beside it is
TEST_F(PerceptionTest, SameColourOtherShapeIsNotTheTarget) {
  const Eigen::Vector4f colour(0.85f, 0.45f, 0.15f, 1.0f);
  models_.push_back(Plate(0.2, 0.04, 0.03, colour));   // the target: long and narrow
  models_.push_back(Plate(0.09, 0.09, 0.03, colour));  // same colour, about its area, square
  DropApart({}, 2);
  Hold(0, {-0.1, 0.0, 0.015});
  Hold(1, {0.12, 0.0, 0.015});
  mj_forward(world_->model(), world_->data());
  TargetViewParams vp;
  vp.k = 8;
  vp.tilted = 24;
  const TargetRecognizer recognizer(RenderTargetViews(models_[0], vp, renderer_));
  const Frame f = RenderAll();
  const Recognition r = RecognizeOnTruth(recognizer, f, 2);
  const double t_r = recognizer.params().threshold;
  EXPECT_GT(r.confidences[0], t_r);
  EXPECT_LT(r.confidences[1], t_r);
  EXPECT_EQ(r.target, 1);
  // without the width bound the square one passes for the target: the bound is what decides
  RecognitionParams no_width;
  no_width.width_bound = false;
  const TargetRecognizer colour_and_size(RenderTargetViews(models_[0], vp, renderer_), no_width);
  const Recognition r2 = RecognizeOnTruth(colour_and_size, f, 2);
  EXPECT_GT(r2.confidences[1], t_r);
}

// a V-shaped trough of one colour: two wings that meet in a concave crease along y
ObjectModel Trough(const Eigen::Vector4f& rgba) {
  ObjectModel o;
  o.name = "trough";
  o.family = "box";
  for (double side : {-1.0, 1.0}) {
    std::vector<Eigen::Vector3d> wing;
    for (double y : {-0.05, 0.05}) {
      // each wing reaches a little past the middle, so no crack shows between them
      wing.emplace_back(-side * 0.004, y, 0.0);
      wing.emplace_back(-side * 0.004, y, 0.012);
      wing.emplace_back(side * 0.08, y, 0.04);
      wing.emplace_back(side * 0.08, y, 0.052);
    }
    o.hulls.push_back(wing);
    const TriMesh part = ConvexHullMesh(wing);
    const int base = static_cast<int>(o.visual.vertices.size());
    o.visual.vertices.insert(o.visual.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (const Eigen::Vector3i& f : part.faces)
      o.visual.faces.push_back(f + Eigen::Vector3i::Constant(base));
  }
  SetMassFromHulls(o, 500);
  o.rgba = rgba;
  return o;
}

// the colour cues split what depth cannot (two objects side by side at one height, of two
// colours) and keep whole what depth splits (one object's own concave crease)
TEST_F(PerceptionTest, ColourSplitsNeighboursAtOneHeightAndKeepsCreasedObjectsWhole) {
  models_.push_back(Plate(0.1, 0.1, 0.03, Eigen::Vector4f(0.8f, 0.2f, 0.2f, 1)));
  models_.push_back(Plate(0.1, 0.1, 0.03, Eigen::Vector4f(0.2f, 0.3f, 0.85f, 1)));
  models_.push_back(Trough(Eigen::Vector4f(0.2f, 0.75f, 0.3f, 1)));
  DropApart({}, 3);
  // the plates touch along x = -0.1; the trough lies apart, its valley on the floor
  Hold(0, {-0.15, 0.0, 0.015});
  Hold(1, {-0.05, 0.0, 0.015});
  double lowest = 0;  // the trough's model frame is its centre of mass
  for (const auto& hull : models_[2].hulls) {
    for (const Eigen::Vector3d& v : hull) lowest = std::min(lowest, v.z());
  }
  Hold(2, {0.15, 0.0, 0.0005 - lowest});
  mj_forward(world_->model(), world_->data());
  const Frame f = RenderAll();
  const Segmentation depth_only = SegmentDepth(f.depth, spec_.camera, spec_.bin);
  const Segmentation rgbd = SegmentRgbd(f.depth, f.rgb, spec_.camera, spec_.bin);
  const cv::Mat plate0 = f.modal == 1, plate1 = f.modal == 2, trough = f.modal == 3;
  ASSERT_GT(cv::countNonZero(trough), 2000);
  // depth alone: the plates are one surface, the trough two wings
  EXPECT_LT(BestIou(depth_only, plate0), 0.7);
  EXPECT_LT(BestIou(depth_only, trough), 0.7);
  // with colour: three objects, each whole
  EXPECT_EQ(rgbd.count, 3);
  EXPECT_GT(BestIou(rgbd, plate0), 0.9);
  EXPECT_GT(BestIou(rgbd, plate1), 0.9);
  EXPECT_GT(BestIou(rgbd, trough), 0.9);
  // and colour off is depth alone
  SegmentationParams off;
  off.colour.use = false;
  EXPECT_EQ(SegmentRgbd(f.depth, f.rgb, spec_.camera, spec_.bin, off).count, depth_only.count);
}

TEST_F(PerceptionTest, EmptyBinGivesNoMasks) {
  world_.emplace(World::FromXml(BuildMjcf(spec_)));
  mj_forward(world_->model(), world_->data());
  const Frame f = renderer_.Render(world_->model(), world_->data(), spec_.camera, kRenderDepth);
  EXPECT_EQ(SegmentDepth(f.depth, spec_.camera, spec_.bin).count, 0);
  EXPECT_EQ(ClusterEuclidean(f.depth, spec_.camera, spec_.bin).count, 0);
  // also with sensor noise and dropout, at the parameters made for that noise
  DepthNoiseParams np;
  np.sigma = 0.001;
  const cv::Mat noisy = ApplyDepthNoise(f.depth, spec_.camera, np, 1);
  EXPECT_EQ(SegmentDepth(noisy, spec_.camera, spec_.bin, SegmentationParamsForNoise(0.001)).count,
            0);
  EXPECT_EQ(ClusterEuclidean(noisy, spec_.camera, spec_.bin, ClusteringParamsForNoise(0.001)).count,
            0);
}

TEST_F(PerceptionTest, HolesAndNanInDepthAreHandled) {
  for (const char* family : {"box", "ellipsoid", "polytope"})
    models_.push_back(FirstOfFamily(family));
  DropApart({{-0.12, 0.05}, {0.1, 0.08}, {0.0, -0.1}});
  const Frame f = RenderAll();
  cv::Mat depth = f.depth.clone();
  // a hole through the middle of each object, NaN and inf speckle, negative returns
  for (int k = 1; k <= 3; ++k) {
    const cv::Rect b = cv::boundingRect(f.modal == k);
    depth(cv::Rect(b.x + b.width / 3, b.y + b.height / 3, std::max(1, b.width / 6),
                   std::max(1, b.height / 6)))
        .setTo(0.0f);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  for (int r = 0; r < depth.rows; r += 7) {
    for (int c = (r * 3) % 11; c < depth.cols; c += 11)
      depth.at<float>(r, c) = (r + c) % 3 == 0 ? nan : (r + c) % 3 == 1 ? inf : -1.0f;
  }
  const Segmentation seg = SegmentDepth(depth, spec_.camera, spec_.bin);
  EXPECT_EQ(seg.count, 3);
  for (int k = 1; k <= 3; ++k) EXPECT_GT(BestIou(seg, f.modal == k), 0.85) << "object " << k;
  const Segmentation base = ClusterEuclidean(depth, spec_.camera, spec_.bin);
  EXPECT_GE(base.count, 1);
  // nothing valid at all: no masks, no crash
  const cv::Mat all_nan(f.depth.size(), CV_32FC1, cv::Scalar(nan));
  EXPECT_EQ(SegmentDepth(all_nan, spec_.camera, spec_.bin).count, 0);
  EXPECT_EQ(ClusterEuclidean(all_nan, spec_.camera, spec_.bin).count, 0);
  DepthNoiseParams np;
  const cv::Mat noisy = ApplyDepthNoise(depth, spec_.camera, np, 3);
  EXPECT_EQ(SegmentDepth(noisy, spec_.camera, spec_.bin, SegmentationParamsForNoise(np.sigma))
                .labels.size(),
            depth.size());
  // recognition on a mask without depth still scores (colour only)
  const TargetRecognizer rec({TargetView{f.rgb, f.modal == 1, cv::Mat(), 552.5}});
  const Recognition r = RecognizeTarget(rec, f.rgb, all_nan, spec_.camera, seg.labels, seg.count);
  EXPECT_EQ(r.confidences.size(), 3u);
  EXPECT_GT(r.best, 0.9);
}

TEST(PerceptionNoise, DeterministicAndDropsSteepAndEdgePixels) {
  // a floor with a raised square: edges and a flat top
  Camera cam = OverheadCamera(0.8);
  cv::Mat depth(cam.height, cam.width, CV_32FC1, cv::Scalar(0.8f));
  depth(cv::Rect(200, 150, 100, 80)).setTo(0.7f);
  DepthNoiseParams np;
  np.sigma = 0.002;
  np.edge_dropout = 1.0;
  const cv::Mat a = ApplyDepthNoise(depth, cam, np, 42), b = ApplyDepthNoise(depth, cam, np, 42);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  EXPECT_GT(cv::countNonZero(a != ApplyDepthNoise(depth, cam, np, 43)), 1000);
  // the step's pixels are lost; the flat parts keep noisy returns of about sigma
  EXPECT_EQ(a.at<float>(150, 250), 0.0f);
  EXPECT_EQ(a.at<float>(149, 250), 0.0f);
  cv::Scalar mean, sd;
  cv::meanStdDev(a(cv::Rect(10, 10, 100, 100)), mean, sd);
  EXPECT_NEAR(sd[0], 0.002, 0.0003);
  EXPECT_NEAR(mean[0], 0.8, 0.0005);
}

TEST(PerceptionMetrics, CocoApAndRocAuc) {
  // a perfect prediction: AP = AR = 100; a missing one halves recall
  cv::Mat gt(40, 40, CV_16UC1, cv::Scalar(0));
  gt(cv::Rect(0, 0, 20, 20)).setTo(1);
  gt(cv::Rect(20, 20, 20, 20)).setTo(2);
  gt(cv::Rect(0, 30, 3, 3)).setTo(3);  // 9 px: ignored
  Segmentation perfect;
  gt.convertTo(perfect.labels, CV_32SC1);
  perfect.count = 3;
  perfect.scores = {0.9, 0.8, 0.1};
  const ImageMatches im = MatchInstances(perfect, gt, 3, 100);
  EXPECT_EQ(im.num_gt, 2);
  EXPECT_EQ(im.status[9][2], -1);  // matched to the ignored instance
  ApSummary s = CocoMaskAp({&im});
  EXPECT_NEAR(s.ap, 100.0, 1e-9);
  EXPECT_NEAR(s.ar, 100.0, 1e-9);
  Segmentation half = perfect;
  half.labels.setTo(0, half.labels == 2);
  half.count = 1;
  half.labels.setTo(0, half.labels == 3);
  half.scores = {0.9};
  const ImageMatches ih = MatchInstances(half, gt, 3, 100);
  s = CocoMaskAp({&ih});
  EXPECT_NEAR(s.ar, 50.0, 1e-9);
  EXPECT_NEAR(s.ap, 100.0 * 51 / 101, 1e-9);
  EXPECT_NEAR(RocAuc({0.1, 0.4, 0.35, 0.8}, {0, 0, 1, 1}), 0.75, 1e-12);
  EXPECT_NEAR(RocAuc({0.5, 0.5}, {0, 1}), 0.5, 1e-12);
  EXPECT_EQ(RocAuc({0.5}, {1}), -1);
}

TEST(TargetChoice, AboveTheThresholdOrWellAboveEveryOtherMask) {
  RecognitionParams p;
  p.threshold = 0.9, p.margin_floor = 0.6, p.margin = 0.4;
  EXPECT_TRUE(TakesBestAsTarget(0.95, 0.94, p)) << "above t_r, however close the next";
  EXPECT_TRUE(TakesBestAsTarget(0.8, 0.3, p)) << "a partial match far above the rest";
  EXPECT_FALSE(TakesBestAsTarget(0.8, 0.5, p)) << "under t_r and not clear of the next";
  EXPECT_FALSE(TakesBestAsTarget(0.55, 0.0, p)) << "under the floor";
  EXPECT_FALSE(TakesBestAsTarget(0.85, 0.0, RecognitionParams{}))
      << "by default (a floor of 1) only the threshold counts";
}

TEST_F(PerceptionTest, TiltedViewsShowFacesTheRestingViewsDoNot) {
  // a box at rest shows one face to the camera; turned at random it shows two or three,
  // shaded differently, so its pixels spread wider in brightness
  TargetViewParams vp;
  vp.k = 3;
  vp.tilted = 4;
  const ObjectModel obj = FirstOfFamily("box");
  const std::vector<TargetView> views = RenderTargetViews(obj, vp, renderer_);
  ASSERT_EQ(views.size(), 7u);
  auto spread = [](const TargetView& v) {
    cv::Mat grey;
    cv::cvtColor(v.rgb, grey, cv::COLOR_RGB2GRAY);
    cv::Scalar mean, sd;
    cv::meanStdDev(grey, mean, sd, v.mask);
    return sd[0];
  };
  double rest = 0, tilted = 0;
  for (int i = 0; i < 3; ++i) rest = std::max(rest, spread(views[static_cast<size_t>(i)]));
  for (int i = 3; i < 7; ++i) tilted = std::max(tilted, spread(views[static_cast<size_t>(i)]));
  EXPECT_GT(tilted, rest + 5) << "grey-level spread, tilted " << tilted << " at rest " << rest;
  // the resting views are those of k = 3 alone
  TargetViewParams rest_only = vp;
  rest_only.tilted = 0;
  const std::vector<TargetView> alone = RenderTargetViews(obj, rest_only, renderer_);
  ASSERT_EQ(alone.size(), 3u);
  EXPECT_EQ(cv::norm(alone[2].rgb, views[2].rgb, cv::NORM_INF), 0.0);
}

TEST_F(PerceptionTest, TargetViewsRoundTripThroughFiles) {
  TargetViewParams vp;
  vp.k = 3;
  const ObjectModel obj = FirstOfFamily("mug");
  const std::vector<TargetView> views = RenderTargetViews(obj, vp, renderer_);
  ASSERT_EQ(views.size(), 3u);
  for (const TargetView& v : views) {
    EXPECT_GT(cv::countNonZero(v.mask), 300);
    EXPECT_EQ(v.rgb.size(), v.mask.size());
  }
  const auto dir = testing::TempDir("views");
  WriteTargetViews(dir, obj.name, views);
  const std::vector<TargetView> back = ReadTargetViews(dir);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(cv::countNonZero(back[1].mask != views[1].mask), 0);
  EXPECT_EQ(cv::norm(back[2].rgb, views[2].rgb, cv::NORM_INF), 0.0);
  // the same object, params and seed give the same views
  const std::vector<TargetView> again = RenderTargetViews(obj, vp, renderer_);
  EXPECT_EQ(cv::norm(again[0].rgb, views[0].rgb, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace mechsearch
