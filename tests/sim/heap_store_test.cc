// The heap store: a stored heap loads as the generated one bit for bit, under a key that
// every input of the heap changes; a damaged file is generated again, never trusted.
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/scratch_dir.h"
#include "mechsearch/base/io.h"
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
  const mjData *da = a.world->data(), *db = b.world->data();
  for (int i = 0; i < ma->nq; ++i) EXPECT_EQ(da->qpos[i], db->qpos[i]) << "qpos " << i;
  for (int i = 0; i < ma->nv; ++i) EXPECT_EQ(da->qvel[i], db->qvel[i]) << "qvel " << i;
  EXPECT_EQ(CaptureState(ma, da).ctrl, CaptureState(mb, db).ctrl);
  EXPECT_EQ(CaptureState(ma, da).mocap_pos, CaptureState(mb, db).mocap_pos);
  EXPECT_EQ(CaptureState(ma, da).mocap_quat, CaptureState(mb, db).mocap_quat);
  EXPECT_EQ(da->time, db->time);
  // what mj_forward derives from them: poses and contacts
  for (int i = 0; i < 3 * ma->nbody; ++i) EXPECT_EQ(da->xpos[i], db->xpos[i]) << "xpos " << i;
  for (int i = 0; i < 4 * ma->nbody; ++i) EXPECT_EQ(da->xquat[i], db->xquat[i]) << "xquat " << i;
  EXPECT_EQ(da->ncon, db->ncon);
}

TEST_F(HeapStoreTest, StoredHeapLoadsAsTheGeneratedOneAndSimulatesTheSame) {
  const auto root = testing::FreshScratchDir("heap_store");
  HeapGenerator plain(testing::SmallObjectSet(), Config());
  HeapScene generated = plain.Generate(7, renderer_);

  // the first run generates and stores, the second loads
  StoredHeapGenerator first(testing::SmallObjectSet(), Config(), root, kCleanVersion);
  HeapScene stored_run = first.Generate(7, renderer_);
  EXPECT_FALSE(first.last_from_store());
  StoredHeapGenerator second(testing::SmallObjectSet(), Config(), root, kCleanVersion);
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
  HeapStoreInputs base;
  base.code_version = kCleanVersion;
  base.objects_hash = "set-a";
  base.gl_renderer = "llvmpipe";
  base.heap_config = nlohmann::json(Config());
  const std::string key = HeapStore(root, base).key();
  EXPECT_EQ(HeapStore(root, base).key(), key);  // a pure function of the inputs
  HeapStoreInputs code = base, set = base, gl = base, heap = base, mujoco = base, build = base;
  code.code_version = "0.0.0+other";
  set.objects_hash = "set-b";
  gl.gl_renderer = "NVIDIA H100";
  HeapConfig friction = Config();
  friction.physics.friction = 0.5;
  heap.heap_config = nlohmann::json(friction);
  mujoco.mujoco_version = "3.1.0";
  build.build = "Clang 14.0.6, not optimised";
  std::set<std::string> keys = {key};
  for (const HeapStoreInputs& other : {code, set, gl, heap, mujoco, build}) {
    EXPECT_TRUE(keys.insert(HeapStore(root, other).key()).second)
        << "a key repeated for " << nlohmann::json(other.heap_config).dump();
  }
  // a folder of this key whose inputs.json names other inputs is not used
  const HeapStore store(root, base);
  WriteFileAtomic(store.dir() / "inputs.json", "{\"code_version\": \"else\"}\n");
  EXPECT_THROW(HeapStore(root, base), std::runtime_error);
  // generators of two sizes keep their heaps apart
  const auto two = testing::FreshScratchDir("heap_store_sizes");
  StoredHeapGenerator first(testing::SmallObjectSet(), Config(), two, kCleanVersion);
  first.Generate(3, renderer_);
  HeapConfig more = Config();
  more.num_objects = 7;
  StoredHeapGenerator other(testing::SmallObjectSet(), more, two, kCleanVersion);
  other.Generate(3, renderer_);
  EXPECT_FALSE(other.last_from_store());
  int folders = 0;
  for (const auto& entry : std::filesystem::directory_iterator(two))
    folders += entry.is_directory();
  EXPECT_EQ(folders, 2);
}

TEST_F(HeapStoreTest, ABuildFromAModifiedTreeIsRefused) {
  const auto root = testing::FreshScratchDir("heap_store_dirty");
  EXPECT_FALSE(CodeVersionIsClean("0.3.0+abc1234-dirty"));
  EXPECT_FALSE(CodeVersionIsClean(""));
  EXPECT_TRUE(CodeVersionIsClean("0.3.0+abc1234"));
  StoredHeapGenerator g(testing::SmallObjectSet(), Config(), root, "0.3.0+abc1234-dirty");
  try {
    g.Generate(3, renderer_);
    ADD_FAILURE() << "a dirty code version was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-dirty"), std::string::npos) << e.what();
  }
}

TEST_F(HeapStoreTest, AStoreThatCannotBeMadeLeavesTheHeapsGenerated) {
  // the store's root is a file: no folder can be made under it
  const auto scratch = testing::FreshScratchDir("heap_store_unusable");
  WriteFileAtomic(scratch / "file", "not a folder");
  HeapGenerator plain(testing::SmallObjectSet(), Config());
  StoredHeapGenerator g(testing::SmallObjectSet(), Config(), scratch / "file", kCleanVersion);
  const HeapScene scene = g.Generate(3, renderer_);
  EXPECT_FALSE(g.last_from_store());
  EXPECT_EQ(scene.heap.target, plain.Generate(3, renderer_).heap.target);
  EXPECT_GT(scene.heap.timings.steps, 0);
}

TEST_F(HeapStoreTest, ADamagedFileIsGeneratedAgainAndReplaced) {
  const auto root = testing::FreshScratchDir("heap_store_damaged");
  StoredHeapGenerator first(testing::SmallObjectSet(), Config(), root, kCleanVersion);
  const HeapScene generated = first.Generate(4, renderer_);
  HeapStoreInputs inputs;
  inputs.code_version = kCleanVersion;
  inputs.objects_hash = testing::SmallObjectSet().ContentHash();
  inputs.gl_renderer = renderer_.context().renderer() + ", " + renderer_.context().version();
  inputs.heap_config = nlohmann::json(Config());
  const HeapStore store(root, inputs);
  ASSERT_TRUE(std::filesystem::exists(store.FileOf(4)));
  // a torn file: the store says why, naming it, and does not load it
  const auto size = std::filesystem::file_size(store.FileOf(4));
  std::filesystem::resize_file(store.FileOf(4), size / 2);
  std::string problem;
  EXPECT_FALSE(store.Find(4, &problem).has_value());
  EXPECT_NE(problem.find(store.FileOf(4).string()), std::string::npos) << problem;
  // a generator meets it, generates the heap again and stores it whole
  StoredHeapGenerator second(testing::SmallObjectSet(), Config(), root, kCleanVersion);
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

TEST_F(HeapStoreTest, ARebuiltHeapIsTheGeneratedOneAndAnotherSeedsIsRefused) {
  HeapGenerator g(testing::SmallObjectSet(), Config());
  SettledHeap settled;
  const HeapScene generated = g.Generate(7, renderer_, &settled);
  EXPECT_EQ(settled.heap.seed, 7u);
  // its own seed: the same world, with no steps taken
  std::string problem;
  const std::optional<HeapScene> rebuilt = g.Rebuild(7, settled, &problem);
  ASSERT_TRUE(rebuilt.has_value()) << problem;
  ExpectSameState(generated, *rebuilt);
  EXPECT_EQ(rebuilt->heap.target, generated.heap.target);
  EXPECT_EQ(rebuilt->heap.timings.steps, 0);
  // another seed's drop plan, or a state of another model: refused, saying why
  EXPECT_FALSE(g.Rebuild(8, settled, &problem).has_value());
  EXPECT_NE(problem.find("drop plan"), std::string::npos) << problem;
  SettledHeap cut = settled;
  cut.state.qpos.pop_back();
  EXPECT_FALSE(g.Rebuild(7, cut, &problem).has_value());
  EXPECT_NE(problem.find("does not fit"), std::string::npos) << problem;
}

TEST_F(HeapStoreTest, AnEmptyRootIsNoStore) {
  const auto scratch = testing::FreshScratchDir("heap_store_none");
  const auto before = std::filesystem::current_path();
  std::filesystem::current_path(scratch);
  StoredHeapGenerator g(testing::SmallObjectSet(), Config(), "", kCleanVersion);
  const HeapScene first = g.Generate(3, renderer_);
  const HeapScene second = g.Generate(3, renderer_);
  std::filesystem::current_path(before);
  EXPECT_FALSE(g.last_from_store());
  EXPECT_GT(second.heap.timings.steps, 0);
  ExpectSameState(first, second);
  EXPECT_TRUE(std::filesystem::is_empty(scratch));
}

}  // namespace
}  // namespace mechsearch
