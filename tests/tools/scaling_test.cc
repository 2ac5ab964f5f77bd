// scaling: a row per heap size with every heap timed, the hull bins hold every heap that
// stepped, progress counts every heap, and the JSON, the text and the plots carry them.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/profile/scaling.h"

namespace mechsearch {
namespace {

class ScalingTest : public testing::MujocoTest {};

TEST_F(ScalingTest, EverySizeAndEveryHeapIsCounted) {
  ScalingConfig config;
  config.sizes = {4, 5};
  config.heaps = 3;
  config.frames = 2;
  int calls = 0, last_done = 0, last_total = 0;
  const ScalingResult r =
      RunScaling(testing::SmallObjectSet(), HeapConfig{}, config,
                 [&](int done, int total) { ++calls, last_done = done, last_total = total; });
  EXPECT_EQ(calls, 6);
  EXPECT_EQ(last_done, 6);
  EXPECT_EQ(last_total, 6);
  ASSERT_EQ(r.sizes.size(), 2u);
  for (size_t k = 0; k < r.sizes.size(); ++k) {
    const ScalingSize& s = r.sizes[k];
    EXPECT_EQ(s.num_objects, config.sizes[k]);
    EXPECT_GT(s.median_steps, 0);
    EXPECT_GE(s.p95_total_ms, s.median_total_ms);
    EXPECT_GE(s.median_total_ms, s.median_settle_ms);
    EXPECT_GT(s.depth_mask_fps, 0);
    // every heap of the size stepped, so each is in one bin of hulls per object
    int binned = 0;
    for (const ScalingHullBin& b : r.hull_bins) {
      if (b.num_objects != s.num_objects) continue;
      binned += b.heaps;
      EXPECT_EQ(b.hulls_to, b.hulls_from + 1);
      EXPECT_GT(b.median_step_ms, 0);
    }
    EXPECT_EQ(binned, config.heaps) << "N = " << s.num_objects;
  }
  const nlohmann::json j = ScalingJson(r);
  EXPECT_EQ(j.at("heaps_per_size"), 3);
  ASSERT_EQ(j.at("sizes").size(), 2u);
  EXPECT_EQ(j.at("sizes")[1].at("median_steps").get<double>(), r.sizes[1].median_steps);
  EXPECT_EQ(j.at("step_ms_by_hulls_per_object").size(), r.hull_bins.size());
  const std::string text = ScalingText(r);
  EXPECT_NE(text.find("\n    4      3 "), std::string::npos) << text;
  EXPECT_NE(text.find("\n    5      3 "), std::string::npos) << text;
  for (const cv::Mat& plot : {ScalingHeapSizePlot(r), ScalingHullsPlot(r)}) {
    EXPECT_FALSE(plot.empty());
    EXPECT_EQ(plot.channels(), 3);
  }
}

}  // namespace
}  // namespace mechsearch
