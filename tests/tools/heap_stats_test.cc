// Heap statistics over many heaps: summaries of hand-made measures, the pile targets, the
// montage, and figures that do not depend on the worker count.
#include <cmath>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/mujoco_test.h"
#include "mechsearch/evaluation/heap_stats.h"

namespace mechsearch {
namespace {

HeapObjectMeasure Object(const std::string& family, double visible, bool on_object, bool wall,
                         double drift, bool in_bin = true) {
  HeapObjectMeasure o;
  o.family = family;
  o.visible_fraction = visible;
  o.on_object = on_object;
  o.touches_wall = wall;
  o.drift = drift;
  o.in_bin = in_bin;
  return o;
}

HeapMeasure Heap(double target_visible, int under_half, int on_object, double height,
                 std::vector<HeapObjectMeasure> objects) {
  HeapMeasure h;
  h.target = 0;
  h.target_visible_fraction = target_visible;
  h.under_half_visible = under_half;
  h.on_object = on_object;
  h.height = height;
  h.objects = std::move(objects);
  h.num_objects = static_cast<int>(h.objects.size());
  return h;
}

// four heaps whose figures are known by hand
std::vector<HeapMeasure> FourHeaps() {
  return {Heap(0.0, 4, 2, 0.10,
               {Object("box", 0.0, true, false, 0.01), Object("ring", 1, false, true, 0.20)}),
          Heap(0.02, 6, 5, 0.20, {Object("box", 0.02, true, false, 0.03)}),
          Heap(0.40, 8, 6, 0.30,
               {Object("box", 0.4, false, true, 0.05), Object("ring", 1, false, true, 0.5, false)}),
          Heap(0.90, 2, 1, 0.40, {Object("ring", 0.9, false, false, 0.10)})};
}

TEST(HeapStats, SummaryQuartilesAndSharesOfHandMadeHeaps) {
  const HeapSizeStats s = SummarizeHeaps(15, FourHeaps(), {1.0, 2.0, 3.0, 4.0}, 1);
  EXPECT_EQ(s.num_objects, 15);
  EXPECT_EQ(s.heaps, 4);
  EXPECT_EQ(s.failed, 1);
  // target visible 0, 0.02, 0.4, 0.9: median between the middle two
  EXPECT_NEAR(s.target_visible.median, 0.21, 1e-12);
  EXPECT_NEAR(s.target_visible.q1, 0.015, 1e-12);
  EXPECT_NEAR(s.target_hidden, 0.5, 1e-12);       // 0 and 0.02 are under 5%
  EXPECT_NEAR(s.target_under_half, 0.75, 1e-12);  // 0.9 is not
  EXPECT_NEAR(s.under_half_visible.median, 5.0, 1e-12);
  EXPECT_NEAR(s.on_object.median, 3.5, 1e-12);
  EXPECT_NEAR(s.height.median, 0.25, 1e-12);
  EXPECT_NEAR(s.seconds_per_heap.median, 2.5, 1e-12);
  // no heap measured its occluders (-1): no mean
  EXPECT_EQ(s.target_occluders.n, 0);
}

TEST(HeapStats, ObjectsOverTheTargetAreAMeanWithItsStandardError) {
  std::vector<HeapMeasure> heaps = FourHeaps();
  const int over[4] = {3, 1, 2, -1};  // the last heap was not measured
  for (size_t i = 0; i < heaps.size(); ++i) heaps[i].target_occluders = over[i];
  const HeapSizeStats s = SummarizeHeaps(15, heaps, {1.0, 2.0, 3.0, 4.0}, 0);
  EXPECT_EQ(s.target_occluders.n, 3);
  EXPECT_NEAR(s.target_occluders.mean, 2.0, 1e-12);
  EXPECT_NEAR(s.target_occluders.se, 1.0 / std::sqrt(3.0), 1e-12);  // SD 1 over 3 heaps
  const nlohmann::json j =
      HeapStatsJson(HeapStatsResult{{s}, {}, {}, 0.0})["sizes"][0]["objects_over_target"];
  EXPECT_EQ(j["heaps"], 3);
  EXPECT_NEAR(j["mean"].get<double>(), 2.0, 1e-12);
}

TEST(HeapStats, WallShareAndDriftCountOnlyObjectsInTheBin) {
  const HeapSizeStats s = SummarizeHeaps(15, FourHeaps(), {1, 1, 1, 1}, 0);
  // five objects in the bin, two of them against a wall; the escaped ring counts nowhere
  EXPECT_NEAR(s.wall_share, 2.0 / 5.0, 1e-12);
  EXPECT_EQ(s.drift.objects, 5);
  ASSERT_EQ(s.drift_by_family.count("box"), 1u);
  ASSERT_EQ(s.drift_by_family.count("ring"), 1u);
  EXPECT_EQ(s.drift_by_family.at("box").objects, 3);
  EXPECT_NEAR(s.drift_by_family.at("box").median, 0.03, 1e-12);
  EXPECT_EQ(s.drift_by_family.at("ring").objects, 2);
  EXPECT_NEAR(s.drift_by_family.at("ring").median, 0.15, 1e-12);
  EXPECT_NEAR(s.drift_by_family.at("ring").p90, 0.19, 1e-12);
}

TEST(HeapStats, PileTargetsAreJudgedAtFifteenObjectsOnly) {
  HeapStatsResult r;
  r.sizes.push_back(SummarizeHeaps(10, FourHeaps(), {1, 1, 1, 1}, 0));
  EXPECT_TRUE(PileTargetLines(r).empty());
  r.sizes.push_back(SummarizeHeaps(15, FourHeaps(), {1, 1, 1, 1}, 0));
  const std::vector<std::string> lines = PileTargetLines(r);
  ASSERT_EQ(lines.size(), 4u);
  // median visible 0.21 misses 0.10; 50% hidden meets 40%; 5 under half meets 5; 3.5 misses 5
  EXPECT_NE(lines[0].find("NOT met"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1].find("NOT met"), std::string::npos) << lines[1];
  EXPECT_EQ(lines[2].find("NOT met"), std::string::npos) << lines[2];
  EXPECT_NE(lines[3].find("NOT met"), std::string::npos) << lines[3];
}

TEST(HeapStats, MontageIsAGridOfCaptionedCells) {
  std::vector<HeapPreview> previews(6, {cv::Mat(384, 512, CV_8UC3, cv::Scalar(200, 10, 10)), "x"});
  const cv::Mat m = HeapMontage(previews, 4, 320);
  EXPECT_EQ(m.cols, 4 * 320);
  EXPECT_EQ(m.rows, 2 * (240 + 22));
  // the seventh and eighth cells are empty background
  EXPECT_EQ(m.at<cv::Vec3b>(m.rows - 10, m.cols - 10), cv::Vec3b(24, 24, 24));
  EXPECT_EQ(m.at<cv::Vec3b>(22 + 120, 160), cv::Vec3b(200, 10, 10));
  EXPECT_TRUE(HeapMontage({}).empty());
}

class HeapStatsRun : public testing::MujocoTest {};

TEST_F(HeapStatsRun, FiguresAreTheSameForOneAndTwoWorkers) {
  HeapStatsOptions options;
  options.sizes = {4, 6};
  options.heaps = 3;
  options.seed = 9;
  options.previews = 3;
  options.workers = 1;
  const HeapStatsResult one = RunHeapStats(testing::SmallObjectSet(), HeapConfig(), options);
  options.workers = 2;
  const HeapStatsResult two = RunHeapStats(testing::SmallObjectSet(), HeapConfig(), options);
  // every figure but the timings
  auto figures = [](const HeapStatsResult& r) {
    nlohmann::json j = HeapStatsJson(r);
    j.erase("wall_s");
    for (nlohmann::json& s : j["sizes"]) s.erase("seconds_per_heap");
    return j;
  };
  EXPECT_EQ(figures(one), figures(two));
  EXPECT_GT(one.sizes[0].heaps, 0);
  EXPECT_GT(one.sizes[1].heaps, 0);
  // the run measured what lies over each target
  EXPECT_EQ(one.sizes[0].target_occluders.n, one.sizes[0].heaps);
  ASSERT_EQ(one.sizes.size(), 2u);
  EXPECT_EQ(one.sizes[0].heaps + one.sizes[0].failed, 3);
  EXPECT_EQ(one.previews.size(), 3u);
  EXPECT_NE(one.previews[0].caption.find("N=4 #0 "), std::string::npos);
  EXPECT_NE(one.previews[1].caption.find("N=6 #0 "), std::string::npos);
}

}  // namespace
}  // namespace mechsearch
