// Perception evaluation: recognition by the target's visible fraction over hand-made views,
// and a short evaluation whose search views uncover the target.
#include <filesystem>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/scratch_dir.h"
#include "../support/test_objects.h"
#include "mechsearch/evaluation/perception_eval.h"
#include "mechsearch/evaluation/perception_figures.h"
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

// the command's figures: a row per size and one over all, the noise sweep from the main
// level on, a failed heap counted and left out, the JSON and the text of the same figures
TEST_F(PerceptionEvalTest, FiguresPerSizeOverAllAndAgainstNoise) {
  const ObjectSet& set = testing::SmallObjectSet();
  PerceptionEvalConfig config = SmallEval(2, 0, 0);
  config.sizes = {5, 6};
  config.noise_sweep = {0.002};
  const PerceptionEvalResult r = RunPerceptionEval(set, config);
  ASSERT_EQ(r.heaps.size(), 2u);
  ASSERT_EQ(r.failed, 0);
  ASSERT_EQ(r.sizes.size(), 3u);
  EXPECT_EQ(r.sizes[0].num_objects, "5");
  EXPECT_EQ(r.sizes[1].num_objects, "6");
  EXPECT_EQ(r.sizes[2].num_objects, "all");
  EXPECT_EQ(r.sizes[0].heaps, 1);
  EXPECT_EQ(r.sizes[2].heaps, 2);
  // "all" is the AP over both heaps' images, the sweep's first level the main one
  const ApSummary all = CocoMaskAp({&r.heaps[0].ours[0], &r.heaps[1].ours[0]});
  EXPECT_EQ(r.sizes[2].ours.ap, all.ap);
  EXPECT_EQ(r.sizes[2].ours.images, 2);
  ASSERT_EQ(r.noise_sweep.size(), 2u);
  EXPECT_EQ(r.noise_sweep[0].sigma_m, 0.0);
  EXPECT_EQ(r.noise_sweep[1].sigma_m, 0.002);
  EXPECT_EQ(r.noise_sweep[0].ours.ap, all.ap);
  EXPECT_EQ(r.segmentation.frames, 2);
  // a failed heap is counted and changes no figure
  std::vector<HeapPerception> with_failed = r.heaps;
  HeapPerception failed;
  failed.seed = 99;
  failed.num_objects = 5;
  failed.error = "physics blew up";
  with_failed.push_back(failed);
  const PerceptionEvalResult f = SummarizePerception(config, with_failed, 0.0);
  EXPECT_EQ(f.failed, 1);
  EXPECT_EQ(f.sizes[0].heaps, 1);
  EXPECT_EQ(f.sizes[2].ours.ap, all.ap);
  // the JSON and the text carry the same figures
  const nlohmann::json j = PerceptionEvalJson(f);
  EXPECT_EQ(j.at("failed"), 1);
  ASSERT_EQ(j.at("groups").size(), 3u);
  EXPECT_EQ(j.at("groups")[2].at("ours").at("ap").get<double>(), all.ap);
  EXPECT_EQ(j.at("noise_sweep").size(), 2u);
  EXPECT_EQ(j.at("per_heap").size(), 3u);
  EXPECT_EQ(j.at("per_heap")[2].at("error"), "physics blew up");
  const std::string text = PerceptionEvalText(f);
  for (const char* row : {"\n     5      1 |", "\n     6      1 |", "\n   all      2 |",
                          "AP vs depth noise", "(1 failed)"}) {
    EXPECT_NE(text.find(row), std::string::npos) << row << " in\n" << text;
  }
}

}  // namespace
}  // namespace mechsearch
