// The heap store: a stored heap loads as the generated one bit for bit, under a key that
// every input of the heap changes; a damaged file is generated again, never trusted.
#include <fstream>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/scratch_dir.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/heap_store.h"

namespace mechsearch {
namespace {

// a version string as a build from a committed tree stamps it
constexpr const char* kCleanVersion = "0.0.0+test";

class HeapStoreTest : public testing::MujocoTest {
 protected:
  static HeapConfig Config() {
    HeapConfig c;
    c.num_objects = 6;
    return c;
  }
  Renderer renderer_;
};

// every bit of a heap's world state
void ExpectSameState(const HeapScene& a, const HeapScene& b) {
  const mjModel *ma = a.world->model(), *mb = b.world->model();
  ASSERT_EQ(ma->nq, mb->nq);
  ASSERT_EQ(ma->nv, mb->nv);
  ASSERT_EQ(ma->ngeom, mb->ngeom);
  ASSERT_EQ(ma->nconmax, mb->nconmax);
  for (int i = 0; i < ma->nq; ++i)
    EXPECT_EQ(a.world->data()->qpos[i], b.world->data()->qpos[i]) << i;
  for (int i = 0; i < ma->nv; ++i) EXPECT_EQ(a.world->data()->qvel[i], b.world->data()->qvel[i]);
}

TEST_F(HeapStoreTest, StoredHeapLoadsAsTheGeneratedOneAndSimulatesTheSame) {
  const auto root = testing::FreshScratchDir("heap_store");
  HeapGenerator plain(testing::SmallObjectSet(), Config());
  HeapScene generated = plain.Generate(7, renderer_);

  // the first run generates and stores, the second loads
  HeapGenerator first(testing::SmallObjectSet(), Config());
  first.UseStore(root, kCleanVersion);
  HeapScene stored_run = first.Generate(7, renderer_);
  EXPECT_FALSE(first.last_from_store());
  HeapGenerator second(testing::SmallObjectSet(), Config());
  second.UseStore(root, kCleanVersion);
  HeapScene loaded = second.Generate(7, renderer_);
  EXPECT_TRUE(second.last_from_store());
  EXPECT_EQ(loaded.heap.timings.steps, 0);  // nothing was dropped

  // the record: objects, poses, target, pixel counts, notes
  ASSERT_EQ(loaded.heap.objects.size(), generated.heap.objects.size());
  EXPECT_EQ(loaded.heap.seed, generated.heap.seed);
  EXPECT_EQ(loaded.heap.attempt, generated.heap.attempt);
  EXPECT_EQ(loaded.heap.target, generated.heap.target);
  EXPECT_EQ(loaded.heap.notes, generated.heap.notes);
  for (size_t k = 0; k < generated.heap.objects.size(); ++k) {
    const HeapObject &g = generated.heap.objects[k], &l = loaded.heap.objects[k];
    EXPECT_EQ(l.name, g.name);
    EXPECT_EQ(l.set_index, g.set_index);
    EXPECT_EQ(l.in_bin, g.in_bin);
    EXPECT_EQ(l.position, g.position);
    EXPECT_EQ(l.orientation.coeffs(), g.orientation.coeffs());
    EXPECT_EQ(l.drop_xy, g.drop_xy);
    EXPECT_EQ(l.modal_pixels, g.modal_pixels);
    EXPECT_EQ(l.amodal_pixels, g.amodal_pixels);
    EXPECT_EQ(l.visible_fraction, g.visible_fraction);
  }
  {
    SCOPED_TRACE("loaded");
    ExpectSameState(generated, loaded);
  }
  {
    SCOPED_TRACE("generated with the store");
    ExpectSameState(generated, stored_run);
  }

  // the same model and state: the heap moves the same way, bit for bit, after a push
  HeapSim a(std::move(generated)), b(std::move(loaded));
  for (HeapSim* sim : {&a, &b}) {
    sim->Restore(sim->Save());
    sim->world().data()->qvel[0] = 0.3;  // the first object shoved sideways
    for (int s = 0; s < 100; ++s) sim->Step();
  }
  for (int i = 0; i < a.model()->nq; ++i) {
    ASSERT_EQ(a.world().data()->qpos[i], b.world().data()->qpos[i]) << "qpos " << i;
  }
}

TEST_F(HeapStoreTest, EveryInputOfTheHeapChangesTheKey) {
  const auto root = testing::FreshScratchDir("heap_store_key");
  const HeapStoreInputs base{kCleanVersion, "set-a", "llvmpipe", nlohmann::json(Config())};
  const std::string key = HeapStore(root, base).key();
  EXPECT_EQ(HeapStore(root, base).key(), key);  // a pure function of the inputs
  HeapStoreInputs code = base, set = base, gl = base, heap = base;
  code.code_version = "0.0.0+other";
  set.objects_hash = "set-b";
  gl.gl_renderer = "NVIDIA H100";
  HeapConfig friction = Config();
  friction.physics.friction = 0.5;
  heap.heap_config = nlohmann::json(friction);
  for (const HeapStoreInputs& other : {code, set, gl, heap}) {
    EXPECT_NE(HeapStore(root, other).key(), key) << nlohmann::json(other.heap_config).dump();
  }
  // a generator with another configuration does not load this one's heaps
  HeapGenerator first(testing::SmallObjectSet(), Config());
  first.UseStore(root, kCleanVersion);
  first.Generate(3, renderer_);
  HeapConfig more = Config();
  more.num_objects = 7;
  HeapGenerator other(testing::SmallObjectSet(), more);
  other.UseStore(root, kCleanVersion);
  other.Generate(3, renderer_);
  EXPECT_FALSE(other.last_from_store());
}

TEST_F(HeapStoreTest, ABuildFromAModifiedTreeIsRefused) {
  const auto root = testing::FreshScratchDir("heap_store_dirty");
  EXPECT_FALSE(CodeVersionIsClean("0.3.0+abc1234-dirty"));
  EXPECT_FALSE(CodeVersionIsClean(""));
  EXPECT_TRUE(CodeVersionIsClean("0.3.0+abc1234"));
  HeapGenerator g(testing::SmallObjectSet(), Config());
  g.UseStore(root, "0.3.0+abc1234-dirty");
  try {
    g.Generate(3, renderer_);
    ADD_FAILURE() << "a dirty code version was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-dirty"), std::string::npos) << e.what();
  }
}

TEST_F(HeapStoreTest, ADamagedFileIsGeneratedAgainAndReplaced) {
  const auto root = testing::FreshScratchDir("heap_store_damaged");
  HeapGenerator first(testing::SmallObjectSet(), Config());
  first.UseStore(root, kCleanVersion);
  const HeapScene generated = first.Generate(4, renderer_);
  const HeapStore store(root, {kCleanVersion, testing::SmallObjectSet().ContentHash(),
                               renderer_.context().renderer(), nlohmann::json(Config())});
  ASSERT_TRUE(std::filesystem::exists(store.FileOf(4)));
  // a torn file: the store says why, naming it, and does not load it
  const auto size = std::filesystem::file_size(store.FileOf(4));
  std::filesystem::resize_file(store.FileOf(4), size / 2);
  std::string problem;
  EXPECT_FALSE(store.Find(4, &problem).has_value());
  EXPECT_NE(problem.find(store.FileOf(4).string()), std::string::npos) << problem;
  // a generator meets it, generates the heap again and stores it whole
  HeapGenerator second(testing::SmallObjectSet(), Config());
  second.UseStore(root, kCleanVersion);
  const HeapScene again = second.Generate(4, renderer_);
  EXPECT_FALSE(second.last_from_store());
  EXPECT_EQ(again.heap.target, generated.heap.target);
  EXPECT_TRUE(store.Find(4).has_value());
  EXPECT_EQ(std::filesystem::file_size(store.FileOf(4)), size);
  // a file of another seed under this seed's name is not trusted either
  std::filesystem::copy_file(store.FileOf(4), store.FileOf(5));
  EXPECT_FALSE(store.Find(5, &problem).has_value());
  EXPECT_NE(problem.find("seed 4"), std::string::npos) << problem;
}

}  // namespace
}  // namespace mechsearch
