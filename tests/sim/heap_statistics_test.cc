// Heap statistics of hand-made heaps: support, walls, hidden counts, drift, height.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/sim/heap_statistics.h"

namespace mechsearch {
namespace {

using testing::BoxObject;

class HeapStatisticsTest : public testing::MujocoTest {
 protected:
  // four 6 x 6 x 4 cm boxes: one on the floor, one stacked on it, one against the -x wall,
  // one left outside the bin; contacts at 1 mm overlap so each touch is a contact
  void SetUp() override {
    MujocoTest::SetUp();
    const Eigen::Vector3d size(0.06, 0.06, 0.04);
    std::vector<ObjectModel> models;
    for (const char* name : {"floor", "stacked", "wall", "outside"})
      models.push_back(BoxObject(name, size));
    const double wall_x = -BinSpec().InnerHalfX() + 0.03 - 0.001;
    const std::vector<Eigen::Vector3d> at = {
        {0.0, 0.0, 0.0199}, {0.01, 0.0, 0.0589}, {wall_x, 0.1, 0.0199}, {0.0, 0.5, 0.0199}};
    scene_ = SceneFromPoses(std::move(models), at,
                            std::vector<Eigen::Quaterniond>(4, Eigen::Quaterniond::Identity()));
    mj_forward(scene_.world->model(), scene_.world->data());
    std::vector<HeapObject>& objects = scene_.heap.objects;
    objects[3].in_bin = false;
    // visible fractions: floor box mostly hidden under the stacked one, wall box hidden
    const double visible[4] = {0.3, 1.0, 0.02, 0.0};
    for (int k = 0; k < 4; ++k) objects[static_cast<size_t>(k)].visible_fraction = visible[k];
    objects[0].drop_xy = {0.03, 0.04};  // 5 cm from where it rests
    objects[1].drop_xy = {0.01, 0.0};
    objects[2].drop_xy = {wall_x, 0.1};
    scene_.heap.target = 2;
  }
  HeapScene scene_;
};

TEST_F(HeapStatisticsTest, StackedBoxRestsOnAnotherAndTheOneBelowDoesNot) {
  const HeapMeasure m = MeasureHeap(scene_);
  ASSERT_EQ(m.objects.size(), 4u);
  EXPECT_FALSE(m.objects[0].on_object);
  EXPECT_TRUE(m.objects[1].on_object);
  EXPECT_FALSE(m.objects[2].on_object);
  EXPECT_EQ(m.on_object, 1);
}

TEST_F(HeapStatisticsTest, OnlyTheBoxAgainstTheWallTouchesIt) {
  const HeapMeasure m = MeasureHeap(scene_);
  EXPECT_FALSE(m.objects[0].touches_wall);
  EXPECT_FALSE(m.objects[1].touches_wall);
  EXPECT_TRUE(m.objects[2].touches_wall);
  EXPECT_EQ(m.touching_wall, 1);
}

TEST_F(HeapStatisticsTest, CountsHiddenObjectsInTheBinOnly) {
  const HeapMeasure m = MeasureHeap(scene_);
  // the outside box (0% visible) counts in nothing
  EXPECT_EQ(m.hidden, 1);              // the wall box, 2%
  EXPECT_EQ(m.under_half_visible, 2);  // and the floor box, 30%
  EXPECT_EQ(m.target, 2);
  EXPECT_DOUBLE_EQ(m.target_visible_fraction, 0.02);
}

TEST_F(HeapStatisticsTest, DriftIsPlanarDistanceFromTheDropPoint) {
  const HeapMeasure m = MeasureHeap(scene_);
  EXPECT_NEAR(m.objects[0].drift, 0.05, 1e-9);
  EXPECT_NEAR(m.objects[1].drift, 0.0, 1e-9);
  EXPECT_EQ(m.objects[0].family, "box");
}

TEST_F(HeapStatisticsTest, HeightIsTheTopOfTheStackedBox) {
  const HeapMeasure m = MeasureHeap(scene_);
  EXPECT_NEAR(m.height, 0.0589 + 0.02, 1e-9);
  EXPECT_NEAR(m.objects[0].top, 0.0399, 1e-9);
}

TEST_F(HeapStatisticsTest, GeneratedHeapsRecordWhereEachObjectWasDropped) {
  HeapConfig config;
  config.num_objects = 6;
  HeapGenerator generator(testing::SmallObjectSet(), config);
  Renderer renderer;
  HeapScene scene = generator.Generate(21, renderer);
  const HeapDropPlan plan = PlanHeapDrop(testing::SmallObjectSet(), config, 21, scene.heap.attempt);
  const HeapMeasure m = MeasureHeap(scene);
  for (size_t k = 0; k < scene.heap.objects.size(); ++k) {
    EXPECT_EQ(scene.heap.objects[k].drop_xy, plan.drops[k].xy);
    EXPECT_NEAR(m.objects[k].drift,
                (scene.heap.objects[k].position.head<2>() - plan.drops[k].xy).norm(), 1e-12);
  }
  EXPECT_GT(m.height, 0.0);
  EXPECT_LE(m.height, config.bin.height + 0.2);
}

TEST(TargetOccluders, CountsOtherObjectsSeenOnTheTargetsAmodalMask) {
  // the target (index 2, label 3) spans rows/cols 0-9; label 1 covers 12 of its pixels,
  // label 2 only 5 (a sliver, under kOccluderMinPixels), label 4 lies outside it
  cv::Mat modal(20, 20, CV_16UC1, cv::Scalar(3));
  cv::Mat amodal(20, 20, CV_8UC1, cv::Scalar(0));
  amodal(cv::Rect(0, 0, 10, 10)).setTo(255);
  modal(cv::Rect(0, 0, 4, 3)).setTo(1);
  modal(cv::Rect(5, 5, 5, 1)).setTo(2);
  modal(cv::Rect(12, 12, 8, 8)).setTo(4);
  modal(cv::Rect(0, 19, 20, 1)).setTo(0);
  EXPECT_EQ(CountTargetOccluders(modal, amodal, 2), 1);
  // a bigger share of label 2 makes it count
  modal(cv::Rect(5, 5, 5, 2)).setTo(2);
  EXPECT_EQ(CountTargetOccluders(modal, amodal, 2), 2);
  // nothing over a target seen whole
  EXPECT_EQ(CountTargetOccluders(cv::Mat(20, 20, CV_16UC1, cv::Scalar(3)), amodal, 2), 0);
  EXPECT_THROW(CountTargetOccluders(modal, cv::Mat(10, 10, CV_8UC1), 2), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
