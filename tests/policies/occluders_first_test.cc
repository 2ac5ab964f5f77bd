// Occluders-First (issue 16) on hand-made depth images: what lies on the target comes first,
// what only touches it next, the rest as Largest-First had them, and the memory rule on top.
#include <gtest/gtest.h>

#include "mechsearch/policies/occlusion.h"
#include "mechsearch/policies/search_policy.h"

namespace mechsearch {
namespace {

constexpr double kCameraHeight = 0.8;

// a heap seen from above: each box is a label with a top at `height` metres above the floor
struct Box {
  cv::Rect rect;
  double height;
};

// labels 1..n are the boxes, drawn in order (later ones on top, as an object on another)
Observation Heap(const std::vector<Box>& boxes, int target) {
  cv::Mat labels(384, 512, CV_16UC1, cv::Scalar(0));
  cv::Mat depth(384, 512, CV_32FC1, cv::Scalar(kCameraHeight));
  for (size_t k = 0; k < boxes.size(); ++k) {
    labels(boxes[k].rect) = static_cast<int>(k + 1);
    depth(boxes[k].rect) = kCameraHeight - boxes[k].height;
  }
  return MakeObservation(depth, cv::Mat(), labels, OverheadCamera(kCameraHeight), BinSpec{},
                         target);
}

// the scene of most tests:
//   1: the target, 60 x 60 px, 4 cm tall, at (200, 150)
//   2: a small box lying across the target's right edge, 8 cm high
//   3: a box beside the target's left edge, 2 cm high (touches it, lies lower)
//   4: the largest box, far from the target
std::vector<Box> Scene() {
  return {{{200, 150, 60, 60}, 0.04},
          {{245, 160, 40, 30}, 0.08},
          {{160, 150, 38, 60}, 0.02},
          {{380, 250, 100, 100}, 0.03}};
}

// a point the camera sees at pixel (u, v) on the surface there
Eigen::Vector3d PointAt(const Observation& obs, int u, int v) {
  return obs.camera.world_from_camera *
         obs.camera.Deproject(u, v, static_cast<double>(obs.depth.at<float>(v, u)));
}

TEST(OccludersFirst, WhatLiesOnTheTargetCoversItWhatTouchesItIsOnlyNear) {
  const Observation obs = Heap(Scene(), 1);
  const TargetSurroundings around = SurroundingsOfTarget(obs, OccluderParams{});
  EXPECT_GT(around.Cover(2), 0);
  EXPECT_EQ(around.Cover(3), 0);  // lower than the target
  EXPECT_GT(around.Near(3), 0);
  EXPECT_EQ(around.Cover(4), 0);  // far away
  EXPECT_EQ(around.Near(4), 0);
  EXPECT_EQ(around.Cover(1), 0);  // the target does not cover itself
  EXPECT_EQ(around.Near(1), 0);
  // the reach is the radius at the target's depth: 4 cm is 29 px at 0.76 m, so box 3's far
  // columns (up to 40 px from the target) are out of it; 1 cm (8 px) reaches fewer
  EXPECT_GT(around.Near(3), 25 * 60);
  EXPECT_LT(around.Near(3), 32 * 60);
  OccluderParams short_reach;
  short_reach.radius = 0.01;
  EXPECT_GT(SurroundingsOfTarget(obs, short_reach).Near(3), 4 * 60);
  EXPECT_LT(SurroundingsOfTarget(obs, short_reach).Near(3), 10 * 60);
}

TEST(OccludersFirst, TheTargetThenWhatCoversItThenWhatTouchesItThenLargestFirst) {
  const Observation obs = Heap(Scene(), 1);
  Rng rng(1);
  // Largest-First: the target, then by area 4, 3, 2
  EXPECT_EQ(MakeSearchPolicy("largest-first")->Prioritize(obs, rng),
            (std::vector<int>{1, 4, 3, 2}));
  EXPECT_EQ(MakeSearchPolicy("occluders-first")->Prioritize(obs, rng),
            (std::vector<int>{1, 2, 3, 4}));
  // without the nearness step, what only touches the target keeps its Largest-First place
  EXPECT_EQ(OccludersFirstOrder(obs, OccluderParams{}, false), (std::vector<int>{1, 2, 4, 3}));
}

TEST(OccludersFirst, MoreCoveringPixelsComeFirst) {
  std::vector<Box> boxes = Scene();
  // a fifth box over the target's top edge, covering a wider band than box 2
  boxes.push_back({{190, 130, 80, 35}, 0.09});
  const Observation obs = Heap(boxes, 1);
  const TargetSurroundings around = SurroundingsOfTarget(obs, OccluderParams{});
  ASSERT_GT(around.Cover(5), around.Cover(2));
  Rng rng(1);
  const std::vector<int> order = MakeSearchPolicy("occluders-first")->Prioritize(obs, rng);
  ASSERT_EQ(order.size(), 5u);
  EXPECT_EQ(order[0], 1);
  EXPECT_EQ(order[1], 5);
  EXPECT_EQ(order[2], 2);
}

TEST(OccludersFirst, WithTheTargetHiddenItIsLargestFirst) {
  const Observation obs = Heap(Scene(), 0);
  EXPECT_TRUE(SurroundingsOfTarget(obs, OccluderParams{}).cover.empty());
  Rng rng(1);
  EXPECT_EQ(MakeSearchPolicy("occluders-first")->Prioritize(obs, rng),
            MakeSearchPolicy("largest-first")->Prioritize(obs, rng));
}

TEST(OccludersFirst, AFailedGraspOnTheCoverWaitsUntilTheSceneChanges) {
  Observation obs = Heap(Scene(), 1);
  Rng rng(1);
  const auto policy = MakeSearchPolicy("occluders-first");
  // the target's grasp failed, then the cover's: both wait behind the others
  obs.history = {{Primitive::kSuction, 1, PointAt(obs, 220, 200), false},
                 {Primitive::kSuction, 2, PointAt(obs, 270, 175), false}};
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{3, 4, 1, 2}));
  // something came out since: nothing is held against anyone
  obs.history.push_back({Primitive::kParallelJaw, 4, PointAt(obs, 400, 300), true});
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{1, 2, 3, 4}));
}

TEST(OccludersFirst, ThePushingVariantKeepsTThreshForEveryObject) {
  const auto plain = MakeSearchPolicy("occluders-first");
  const auto pushing = MakeSearchPolicy("occluders-first-push");
  EXPECT_FALSE(plain->pushes());
  EXPECT_TRUE(pushing->pushes());
  const Observation obs = Heap(Scene(), 1);
  const SearchConfig config;
  // the seed's pushing policies need t_high on other objects; this one t_thresh
  EXPECT_EQ(GraspThreshold(*MakeSearchPolicy("largest-first-push"), config, obs, 2), config.t_high);
  EXPECT_EQ(GraspThreshold(*pushing, config, obs, 2), config.t_thresh);
  EXPECT_EQ(GraspThreshold(*pushing, config, obs, 1), config.t_thresh);
}

}  // namespace
}  // namespace mechsearch
