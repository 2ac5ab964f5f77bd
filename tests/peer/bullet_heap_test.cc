// The Bullet peer baseline: a dropped box rests on the floor, and both engines get one plan.
#include <algorithm>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/peer/bullet_heap.h"
#include "mechsearch/peer/peer_comparison.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {
namespace {

class BulletHeapTest : public testing::MujocoTest {};

TEST(BulletHeap, DroppedBoxRestsOnTheFloorAtItsHalfHeight) {
  const ObjectModel box = testing::BoxObject("box", {0.06, 0.04, 0.03});
  HeapConfig config;
  config.num_objects = 1;
  HeapDropPlan plan;
  HeapDrop drop;
  drop.name = box.name;
  drop.set_index = 0;
  drop.xy = {0.02, -0.01};
  // yawed only: it lands flat, on its 6 x 4 cm face
  drop.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  plan.drops.push_back(drop);
  const BulletHeap heap = SimulateBulletHeap(plan, {&box}, config);
  ASSERT_FALSE(heap.blew_up) << (heap.notes.empty() ? "" : heap.notes.back());
  EXPECT_FALSE(heap.settle_capped);
  ASSERT_EQ(heap.objects.size(), 1u);
  const HeapObject& o = heap.objects[0];
  EXPECT_TRUE(o.in_bin);
  EXPECT_NEAR(o.position.z(), 0.015, 0.002);
  // near where it fell (Bullet's one-point-per-step manifold lets it skid about 1 cm)
  EXPECT_NEAR(o.position.x(), 0.02, 0.02);
  EXPECT_NEAR(o.position.y(), -0.01, 0.02);
  // still flat: its z axis points up
  EXPECT_GT((o.orientation * Eigen::Vector3d::UnitZ()).z(), 0.999);
  EXPECT_LT(heap.max_penetration, 0.002);
  EXPECT_GT(heap.simulated_time, 0.0);
}

// the damping the peer applies is the one MuJoCo's Euler step gives a damped free joint
TEST_F(BulletHeapTest, DampingMatchesOneMujocoStepOfADampedFreeBody) {
  const double mass = 0.05, damping = 0.02, h = 0.004;
  const Eigen::Vector3d inertia(2e-5, 3e-5, 1.2e-5);
  const std::string xml =
      "<mujoco><option timestep='0.004' gravity='0 0 0'/><worldbody><body>"
      "<joint type='free' damping='0.02'/>"
      "<inertial pos='0 0 0' mass='0.05' diaginertia='2e-5 3e-5 1.2e-5'/>"
      "</body></worldbody></mujoco>";
  World world = World::FromXml(xml);
  mjModel* m = world.model();
  mjData* d = world.data();
  // moving along a slant and spinning about one principal axis (no gyroscopic torque)
  for (int axis = 0; axis < 3; ++axis) {
    mj_resetData(m, d);
    BodyVelocity v;
    v.linear = {0.3, -0.2, 0.5};
    v.angular = 7.0 * Eigen::Vector3d::Unit(axis);
    for (int i = 0; i < 3; ++i) d->qvel[i] = v.linear[i], d->qvel[3 + i] = v.angular[i];
    mj_step(m, d);
    const BodyVelocity damped =
        DampLikeMujoco(v, 1.0 / mass, inertia.cwiseInverse().asDiagonal(), damping, h);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(damped.linear[i], d->qvel[i], 1e-12) << "axis " << axis;
      EXPECT_NEAR(damped.angular[i], d->qvel[3 + i], 1e-9) << "axis " << axis;
    }
    // and it damps: on the thin axis the spin loses h d / I, a large share, in one step
    EXPECT_NEAR(damped.angular[axis], 7.0 / (1.0 + h * damping / inertia[axis]), 1e-12);
  }
}

// the free fall to just above the heap is taken in closed form, as in the MuJoCo generator:
// the same landing for fewer steps
TEST(BulletHeap, ClosedFormFallLandsTheSameForFewerSteps) {
  const ObjectModel box = testing::BoxObject("box", {0.06, 0.04, 0.03});
  HeapDropPlan plan;
  HeapDrop drop;
  drop.name = box.name;
  drop.set_index = 0;
  drop.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  plan.drops.push_back(drop);
  HeapConfig stepped;
  stepped.num_objects = 1;
  stepped.closed_form_fall = false;
  HeapConfig closed = stepped;
  closed.closed_form_fall = true;
  const BulletHeap a = SimulateBulletHeap(plan, {&box}, stepped);
  const BulletHeap b = SimulateBulletHeap(plan, {&box}, closed);
  ASSERT_FALSE(a.blew_up || b.blew_up);
  // 0.2 m down to 1 cm over the box's bounding sphere: about 0.17 s, 43 steps of 4 ms
  const DropStart start = StartOfDrop(closed, 0.0, box.BoundingRadius(), 9.81);
  EXPECT_GT(start.fallen_s, 0.15);
  EXPECT_LT(b.steps, a.steps - 30);
  EXPECT_NEAR(b.objects[0].position.z(), a.objects[0].position.z(), 0.002);
  EXPECT_NEAR(b.objects[0].position.x(), a.objects[0].position.x(), 0.01);
}

TEST_F(BulletHeapTest, PlanIsPureAndIsTheOneTheMujocoGeneratorDrops) {
  HeapConfig config;
  config.num_objects = 6;
  const ObjectSet& set = testing::SmallObjectSet();
  const HeapDropPlan a = PlanHeapDrop(set, config, 21, 0);
  const HeapDropPlan b = PlanHeapDrop(set, config, 21, 0);
  ASSERT_EQ(a.drops.size(), 6u);
  ASSERT_EQ(b.drops.size(), a.drops.size());
  for (size_t k = 0; k < a.drops.size(); ++k) {
    EXPECT_EQ(a.drops[k].set_index, b.drops[k].set_index);
    EXPECT_EQ(a.drops[k].name, b.drops[k].name);
    EXPECT_EQ(a.drops[k].xy, b.drops[k].xy);
    EXPECT_EQ(a.drops[k].orientation.coeffs(), b.drops[k].orientation.coeffs());
  }
  // another attempt draws another plan
  EXPECT_NE(PlanHeapDrop(set, config, 21, 1).drops[0].xy, a.drops[0].xy);
  // the MuJoCo generator drops the objects of the plan of the attempt it kept, in order
  HeapGenerator generator(set, config);
  Renderer renderer;
  const HeapScene scene = generator.Generate(21, renderer);
  const HeapDropPlan used = PlanHeapDrop(set, config, 21, scene.heap.attempt);
  ASSERT_EQ(scene.heap.objects.size(), used.drops.size());
  for (size_t k = 0; k < used.drops.size(); ++k) {
    EXPECT_EQ(scene.heap.objects[k].name, used.drops[k].name);
    EXPECT_EQ(scene.heap.objects[k].set_index, used.drops[k].set_index);
  }
}

TEST_F(BulletHeapTest, BothEnginesLightenTheSameObjectsToAMassCap) {
  HeapConfig config;
  config.num_objects = 6;
  const ObjectSet& set = testing::SmallObjectSet();
  const HeapDropPlan plan = PlanHeapDrop(set, config, 21, 0);
  std::vector<double> masses;
  for (const ObjectModel* m : BulletHeapGenerator(set, config).Models(plan))
    masses.push_back(m->mass);
  const double cap = *std::min_element(masses.begin(), masses.end()) * 1.5;
  config.max_object_mass = cap;
  BulletHeapGenerator bullet(set, config);
  const std::vector<const ObjectModel*> capped = bullet.Models(plan);
  Renderer renderer;
  const HeapScene scene = HeapGenerator(set, config).Generate(21, renderer);
  ASSERT_EQ(scene.heap.attempt, 0);  // the heap of this plan
  ASSERT_EQ(scene.models.size(), capped.size());
  for (size_t k = 0; k < capped.size(); ++k) {
    EXPECT_EQ(capped[k]->mass, std::min(masses[k], cap));
    EXPECT_EQ(capped[k]->mass, scene.models[k].mass);
  }
}

TEST_F(BulletHeapTest, BulletSettlesASmallHeapInsideTheBin) {
  HeapConfig config;
  config.num_objects = 6;
  BulletHeapGenerator generator(testing::SmallObjectSet(), config);
  const BulletHeap heap = generator.Generate(3);
  ASSERT_FALSE(heap.blew_up) << heap.notes.back();
  ASSERT_EQ(heap.objects.size(), 6u);
  int kept = 0;
  for (const HeapObject& o : heap.objects) kept += o.in_bin;
  EXPECT_GE(kept, 5);
  EXPECT_LT(heap.max_penetration, config.max_penetration);
}

// both engines drop the same heaps; each engine's figures are over its heaps that did not
// fail, and the JSON and the table carry them
TEST_F(BulletHeapTest, BothEnginesDropTheSameHeapsAndAreSummarised) {
  HeapConfig heap;
  heap.num_objects = 4;
  PeerConfig config;
  config.heaps = 2;
  config.seed = 21;
  int calls = 0;
  const PeerResult r =
      RunPeerComparison(testing::SmallObjectSet(), heap, config, [&](int done, int total) {
        ++calls;
        EXPECT_EQ(total, 2);
        EXPECT_EQ(done, calls);
      });
  EXPECT_EQ(calls, 2);
  ASSERT_EQ(r.heaps.size(), 2u);
  EXPECT_EQ(r.heaps[1].seed, 22u);
  for (const EngineFigures* f : {&r.mujoco, &r.bullet}) {
    EXPECT_EQ(f->heaps + f->failed, 2) << f->engine;
    EXPECT_GT(f->heaps_per_s, 0) << f->engine;
    EXPECT_GE(f->p95_ms, f->median_ms) << f->engine;
    EXPECT_LE(f->mean_objects_in_bin, 4.0) << f->engine;
  }
  for (const PeerHeap& h : r.heaps) {
    ASSERT_TRUE(h.mujoco.error.empty()) << h.mujoco.error;
    EXPECT_GT(h.mujoco.ms, 0);
  }
  EXPECT_NEAR(r.mujoco_over_bullet, r.mujoco.heaps_per_s / r.bullet.heaps_per_s, 1e-12);
  const nlohmann::json j = PeerJson(r);
  EXPECT_EQ(j.at("num_objects"), 4);
  ASSERT_EQ(j.at("engines").size(), 2u);
  EXPECT_EQ(j.at("engines")[0].at("engine"), "mujoco");
  EXPECT_EQ(j.at("per_heap").size(), 2u);
  EXPECT_EQ(j.at("per_heap")[0].at("seed"), 21);
  const std::string text = PeerText(r);
  EXPECT_NE(text.find("\nmujoco      2 "), std::string::npos) << text;
  EXPECT_NE(text.find("mujoco/bullet heaps/s:"), std::string::npos) << text;
}

}  // namespace
}  // namespace mechsearch
