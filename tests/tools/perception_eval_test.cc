// Perception evaluation: recognition by the target's visible fraction over hand-made views,
// and a short evaluation whose search views uncover the target.
#include <filesystem>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/scratch_dir.h"
#include "../support/test_objects.h"
#include "mechsearch/evaluation/perception_eval.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch {
namespace {

RecognitionView View(double visible, bool masked, bool chosen, bool correct) {
  RecognitionView v;
  v.target_visible = visible;
  v.target_masked = masked;
  v.chosen = chosen;
  v.correct = correct;
  return v;
}

TEST(RecognitionByVisibility, BinsViewsByVisibleFractionAndCountsWrongChoices) {
  HeapPerception a, b;
  a.views = {View(0.0, false, true, false),  // hidden, something chosen: wrong
             View(0.1, true, false, false),  // 0-25%, missed
             View(0.3, true, true, true),    // 25-50%, right
             View(0.8, true, true, false),   // 75-100%, another mask chosen
             View(1.0, true, true, true)};   // 75-100% (1.0 falls in the last bin)
  b.views = {View(0.6, false, false, false), View(0.55, true, true, true)};
  const std::vector<const HeapPerception*> heaps = {&a, &b};
  const std::vector<VisibilityBin> bins = RecognitionByVisibility(heaps);
  ASSERT_EQ(bins.size(), 5u);
  EXPECT_EQ(bins[0].views, 1);
  EXPECT_EQ(bins[0].wrong, 1);
  EXPECT_DOUBLE_EQ(bins[0].wrong_rate, 1.0);
  EXPECT_EQ(bins[1].views, 1);
  EXPECT_EQ(bins[1].correct, 0);
  EXPECT_EQ(bins[2].views, 1);
  EXPECT_DOUBLE_EQ(bins[2].recall, 1.0);
  // 50-75%: one view without a target mask, one right: recall 1/2, over masked views 1
  EXPECT_EQ(bins[3].views, 2);
  EXPECT_DOUBLE_EQ(bins[3].recall, 0.5);
  EXPECT_DOUBLE_EQ(bins[3].recall_masked, 1.0);
  EXPECT_EQ(bins[4].views, 2);
  EXPECT_DOUBLE_EQ(bins[4].precision, 0.5);
  EXPECT_DOUBLE_EQ(bins[4].wrong_rate, 0.5);
  // at least a quarter visible: the five views from 0.3 on
  const VisibilityBin quarter = RecognitionAtLeast(heaps, 0.25);
  EXPECT_EQ(quarter.views, 5);
  EXPECT_EQ(quarter.correct, 3);
  EXPECT_EQ(quarter.wrong, 1);
}

class PerceptionEvalTest : public testing::MujocoTest {};

// a small evaluation: heaps of 6, few target views
PerceptionEvalConfig SmallEval(int heaps, int search_views, int k_tilted) {
  PerceptionEvalConfig config;
  config.sizes = {6};
  config.heaps = heaps;
  config.search_views = search_views;
  config.k_views = 2;
  config.k_tilted = k_tilted;
  return config;
}

TEST_F(PerceptionEvalTest, SearchViewsUncoverTheTargetAndDoNotDependOnJobs) {
  const ObjectSet& set = testing::SmallObjectSet();
  PerceptionEvalConfig config = SmallEval(2, 3, 2);
  const std::vector<HeapPerception> one = EvaluatePerception(set, config);
  config.jobs = 2;
  const std::vector<HeapPerception> two = EvaluatePerception(set, config);
  for (size_t h = 0; h < one.size(); ++h) {
    ASSERT_TRUE(one[h].error.empty()) << one[h].error;
    ASSERT_EQ(one[h].views.size(), 4u) << "the first view and three search views";
    EXPECT_EQ(one[h].views[0].removed, 0);
    EXPECT_EQ(one[h].views[3].removed, 3);
    // taking the largest visible objects out shows the target more, never less by much
    EXPECT_GE(one[h].views.back().target_visible, one[h].views.front().target_visible - 0.05);
    ASSERT_EQ(two[h].views.size(), one[h].views.size());
    for (size_t v = 0; v < one[h].views.size(); ++v) {
      EXPECT_EQ(two[h].views[v].target_visible, one[h].views[v].target_visible);
      EXPECT_EQ(two[h].views[v].target_conf, one[h].views[v].target_conf);
    }
  }
}

// "ours" is the configured segmenter: with the colour cues off it is the depth-only one, and
// a configured min_area is honoured; the pictures asked for are written
TEST_F(PerceptionEvalTest, OursIsTheConfiguredSegmenter) {
  const ObjectSet& set = testing::SmallObjectSet();
  PerceptionEvalConfig config = SmallEval(1, 0, 0);
  auto detections = [](const ImageMatches& m) { return m.scores.size(); };
  const std::filesystem::path pictures = testing::FreshScratchDir("perception_eval_pictures");
  config.pictures = 1;
  config.pictures_dir = pictures.string();
  const HeapPerception with_colour = EvaluatePerception(set, config).at(0);
  ASSERT_TRUE(with_colour.error.empty()) << with_colour.error;
  // colour | truth | depth only | RGB-D, each the camera's size
  const cv::Size picture =
      CheckPngHeader(pictures / ("heap_" + std::to_string(with_colour.seed) + ".png"));
  EXPECT_EQ(picture, cv::Size(4 * config.heap.camera.width, config.heap.camera.height));
  std::filesystem::remove_all(pictures);
  config.pictures = 0;
  config.segmentation.colour.use = false;
  const HeapPerception off = EvaluatePerception(set, config).at(0);
  EXPECT_EQ(off.ours[0].scores, off.ours_depth[0].scores);
  EXPECT_EQ(off.ours_depth[0].scores, with_colour.ours_depth[0].scores);
  config.segmentation.min_area = 100000;  // bigger than the image: nothing is left
  const HeapPerception none = EvaluatePerception(set, config).at(0);
  EXPECT_EQ(detections(none.ours[0]), 0u);
  EXPECT_GT(detections(off.ours[0]), 0u);
}

}  // namespace
}  // namespace mechsearch
