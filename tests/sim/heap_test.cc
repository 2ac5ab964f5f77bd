// Heap generation contracts: determinism, settled objects inside the bin, masks, target.
#include <algorithm>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/perception/depth.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_output.h"

namespace mechsearch {
namespace {

class HeapTest : public testing::MujocoTest {};

TEST_F(HeapTest, SameSeedSameHeapForOneAndTwoWorkers) {
  HeapConfig config;
  config.num_objects = 8;
  const std::vector<uint64_t> seeds = {11, 12, 13, 14};
  std::vector<Heap> one = GenerateHeaps(testing::SmallObjectSet(), config, seeds, 1);
  std::vector<Heap> two = GenerateHeaps(testing::SmallObjectSet(), config, seeds, 2);
  ASSERT_EQ(one.size(), seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) {
    SCOPED_TRACE("seed " + std::to_string(seeds[i]));
    ASSERT_EQ(one[i].objects.size(), two[i].objects.size());
    EXPECT_EQ(one[i].target, two[i].target);
    for (size_t k = 0; k < one[i].objects.size(); ++k) {
      // bit for bit, not approximately
      EXPECT_EQ(one[i].objects[k].position, two[i].objects[k].position);
      EXPECT_EQ(one[i].objects[k].orientation.coeffs(), two[i].objects[k].orientation.coeffs());
      EXPECT_EQ(one[i].objects[k].modal_pixels, two[i].objects[k].modal_pixels);
    }
  }
  EXPECT_NE(one[0].objects[0].position, one[1].objects[0].position);
}

TEST_F(HeapTest, AMassCapLightensTheHeavyObjectsInTheSceneAndOnlyThose) {
  HeapConfig config;
  config.num_objects = 8;
  config.max_settle_time = 0.5;
  Renderer renderer;
  HeapGenerator plain(testing::SmallObjectSet(), config);
  const HeapScene a = plain.Generate(21, renderer);
  // a cap under the heaviest sampled object and over the lightest
  std::vector<double> masses;
  for (const ObjectModel& m : a.models) masses.push_back(m.mass);
  std::sort(masses.begin(), masses.end());
  const double cap = masses[masses.size() / 2];
  config.max_object_mass = cap;
  HeapGenerator capped(testing::SmallObjectSet(), config);
  const HeapScene b = capped.Generate(21, renderer);
  ASSERT_EQ(a.models.size(), b.models.size());
  const mjModel* m = b.world->model();
  for (size_t k = 0; k < b.models.size(); ++k) {
    SCOPED_TRACE(b.models[k].name);
    EXPECT_EQ(a.models[k].name, b.models[k].name);
    EXPECT_EQ(b.models[k].mass, std::min(a.models[k].mass, cap));
    // what MuJoCo simulates is the capped mass
    const int body = mj_name2id(m, mjOBJ_BODY, ObjectBodyName(static_cast<int>(k)).c_str());
    ASSERT_GE(body, 0);
    EXPECT_NEAR(m->body_mass[body], b.models[k].mass, 1e-9);
  }
  // the test lightens something: the median leaves objects above it
  EXPECT_GT(std::count_if(a.models.begin(), a.models.end(),
                          [&](const ObjectModel& o) { return o.mass > cap; }),
            0);
}

TEST_F(HeapTest, ASettleCutShortIsCountedAndTheCountSurvivesJson) {
  HeapConfig config;
  config.num_objects = 6;
  Renderer renderer;
  // a final settle far too short for the heap to come to rest
  config.max_settle_time = 0.004;
  HeapScene cut = HeapGenerator(testing::SmallObjectSet(), config).Generate(3, renderer);
  ASSERT_EQ(cut.heap.attempt, 0);  // this seed settles on its first attempt
  EXPECT_EQ(cut.heap.settle_caps, 1);
  const Heap back = HeapFromJson(HeapToJson(cut.heap));
  EXPECT_EQ(back.settle_caps, cut.heap.settle_caps);
  // a heap.json written before the count was kept: read back from its notes
  nlohmann::json legacy = HeapToJson(cut.heap);
  legacy.erase("settle_caps");
  EXPECT_EQ(HeapFromJson(legacy).settle_caps, cut.heap.settle_caps);
  // the default settle lets it rest
  config.max_settle_time = HeapConfig{}.max_settle_time;
  const HeapScene rested = HeapGenerator(testing::SmallObjectSet(), config).Generate(3, renderer);
  EXPECT_EQ(rested.heap.settle_caps, 0);
}

class SettledHeap : public testing::MujocoTest {
 protected:
  void SetUp() override {
    MujocoTest::SetUp();
    HeapConfig config;
    config.num_objects = 12;
    generator_.emplace(testing::SmallObjectSet(), config);
    scene_ = generator_->Generate(5, renderer_);
  }
  Renderer renderer_;
  std::optional<HeapGenerator> generator_;
  HeapScene scene_;
};

TEST_F(SettledHeap, ObjectsRestInsideTheBinAboveTheFloor) {
  const BinSpec& bin = scene_.spec.bin;
  int in_bin = 0;
  for (size_t k = 0; k < scene_.heap.objects.size(); ++k) {
    const HeapObject& o = scene_.heap.objects[k];
    if (!o.in_bin) continue;
    ++in_bin;
    // every collision vertex of a kept object lies inside the bin, above the floor
    for (const auto& hull : scene_.models[k].hulls) {
      for (const Eigen::Vector3d& v : hull) {
        Eigen::Vector3d w = o.position + o.orientation * v;
        EXPECT_GT(w.z(), -0.01) << o.name;
        EXPECT_LT(std::abs(w.x()), bin.length / 2 + 0.005) << o.name;
        EXPECT_LT(std::abs(w.y()), bin.width / 2 + 0.005) << o.name;
      }
    }
  }
  EXPECT_GE(in_bin, 10);
}

TEST_F(SettledHeap, ModalMasksInsideAmodalAndIdsMapToBodies) {
  World& world = *scene_.world;
  const Camera& cam = scene_.spec.camera;
  Frame f = renderer_.Render(world.model(), world.data(), cam, kRenderDepth | kRenderModal);
  std::vector<cv::Mat> amodal = renderer_.RenderAmodal(world.model(), world.data(), cam);
  ASSERT_EQ(amodal.size(), scene_.heap.objects.size());
  for (size_t k = 0; k < amodal.size(); ++k) {
    const HeapObject& o = scene_.heap.objects[k];
    cv::Mat modal = f.modal == static_cast<int>(k + 1);
    SCOPED_TRACE(o.name);
    EXPECT_EQ(cv::countNonZero(modal & ~amodal[k]), 0) << "modal pixels outside the amodal mask";
    EXPECT_EQ(cv::countNonZero(modal), o.modal_pixels);
    // an object seen from above shows pixels unless something covers it entirely
    if (o.in_bin && o.visible_fraction > 0) {
      EXPECT_GT(o.modal_pixels, 0);
    }
    // its pixels deproject onto the body, not somewhere else
    std::vector<Eigen::Vector3d> pts = DeprojectToWorld(f.depth, cam, modal);
    const double radius = scene_.models[k].BoundingRadius();
    for (const Eigen::Vector3d& p : pts) {
      ASSERT_LT((p - o.position).norm(), radius + 0.003)
          << "pixel labelled " << k + 1 << " is not on its body";
    }
  }
}

TEST_F(SettledHeap, TargetIsTheLeastVisibleObject) {
  ASSERT_GE(scene_.heap.target, 0);
  const double target_fraction =
      scene_.heap.objects[static_cast<size_t>(scene_.heap.target)].visible_fraction;
  for (const HeapObject& o : scene_.heap.objects) {
    if (o.in_bin && o.amodal_pixels > 0) {
      EXPECT_GE(o.visible_fraction, target_fraction);
    }
  }
}

TEST_F(SettledHeap, WritesEveryOutputFile) {
  auto dir = testing::TempDir("heapfiles");
  WriteHeapFiles(dir, scene_, renderer_);
  for (const char* f : {"heap.json", "depth.png", "depth.npy", "rgb.png", "modal.png",
                        "camera.json", "preview.png", "amodal/obj_01.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
}

TEST(ChooseTarget, SmallestModalToAmodalRatioWins) {
  Heap heap;
  heap.objects.resize(3);
  cv::Mat modal(10, 10, CV_16UC1, cv::Scalar(0));
  std::vector<cv::Mat> amodal(3, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)));
  for (auto& m : amodal) m = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  // object 0: 20 of 20 visible; object 1: 5 of 40; object 2: 10 of 20
  amodal[0](cv::Rect(0, 0, 10, 2)) = 255;
  modal(cv::Rect(0, 0, 10, 2)) = 1;
  amodal[1](cv::Rect(0, 2, 10, 4)) = 255;
  modal(cv::Rect(0, 2, 5, 1)) = 2;
  amodal[2](cv::Rect(0, 6, 10, 2)) = 255;
  modal(cv::Rect(0, 6, 10, 1)) = 3;
  ChooseTarget(heap, modal, amodal);
  EXPECT_EQ(heap.target, 1);
  EXPECT_DOUBLE_EQ(heap.objects[1].visible_fraction, 5.0 / 40.0);
  // an object that left the bin cannot be the target
  heap.objects[1].in_bin = false;
  ChooseTarget(heap, modal, amodal);
  EXPECT_EQ(heap.target, 2);
}

// a drop starts 1 cm over the heap falling at the speed of the fall it skipped; without the
// closed form, or when the spawn point is already that low, it starts at the spawn height
TEST(StartOfDrop, SkipsTheFreeFallDownToJustAboveTheHeap) {
  HeapConfig config;
  config.drop_height = 0.2;
  config.closed_form_fall = true;
  const double g = 9.81, radius = 0.04, top = 0.05;
  const DropStart start = StartOfDrop(config, top, radius, g);
  EXPECT_DOUBLE_EQ(start.z, top + radius + 0.01);
  // free fall: the height lost is g t^2 / 2
  EXPECT_NEAR(0.5 * g * start.fallen_s * start.fallen_s, 0.2 - start.z, 1e-12);
  config.closed_form_fall = false;
  const DropStart stepped = StartOfDrop(config, top, radius, g);
  EXPECT_DOUBLE_EQ(stepped.z, 0.2);
  EXPECT_EQ(stepped.fallen_s, 0.0);
  // a heap as high as the drop height: the spawn point is raised and nothing is skipped
  config.closed_form_fall = true;
  const DropStart high = StartOfDrop(config, 0.19, radius, g);
  EXPECT_DOUBLE_EQ(high.z, DropHeight(config, 0.19, radius));
  EXPECT_EQ(high.fallen_s, 0.0);
}

}  // namespace
}  // namespace mechsearch
