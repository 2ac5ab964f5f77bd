// Settled heaps kept on disk and reused across runs. A heap is a pure function of the object
// set, the heap configuration, the seed, the code (its commit, how it was compiled, MuJoCo's
// version) and the GL renderer that chose its target, so a second study on the same heaps can
// load each one instead of dropping and settling it again. A loaded heap is the generated one
// bit for bit: the same model is compiled from the same drop plan and the settled state is put
// back exactly (tests/sim/heap_store_test.cc); only the solver's warm start is not kept, which
// HeapSim::Restore clears before every trial anyway.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "mechsearch/base/version.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {

// the inputs a stored heap depends on, other than its seed
struct HeapStoreInputs {
  std::string code_version;    // CodeVersion() of the generating build
  std::string objects_hash;    // ObjectSet::ContentHash()
  std::string gl_renderer;     // GL_RENDERER and GL_VERSION of the context that rendered the
                               // target masks (the driver's version is in GL_VERSION)
  nlohmann::json heap_config;  // the HeapConfig, num_objects included
  std::string mujoco_version = mj_versionString();
  std::string build = BuildDescription();  // compiler, optimisation
};

// a version string that names its code: not empty and not built from a modified tree
bool CodeVersionIsClean(const std::string& code_version);

// the folder of one generator's heaps under a store: root/heaps-<16 hex digits>, the hash of
// every input. Value type; copyable.
class HeapStore {
 public:
  // writes root/heaps-<key>/inputs.json (what the key stands for) when it is not there yet;
  // one that is there must say the same.
  // Throws std::invalid_argument for a code version that does not name its code (a build
  // from a modified tree, "-dirty"): two such builds could differ and share a key.
  // Throws std::runtime_error naming the folder when it cannot be made or written, or when
  // its inputs.json names other inputs (a hash collision, or a folder copied in by hand).
  HeapStore(const std::filesystem::path& root, const HeapStoreInputs& inputs);

  const std::filesystem::path& dir() const { return dir_; }
  const std::string& key() const { return key_; }
  std::filesystem::path FileOf(uint64_t seed) const;

  // the stored heap of a seed; nullopt when there is none, or when its file cannot be read
  // (then *problem says why, naming the file, and the caller generates it again)
  std::optional<SettledHeap> Find(uint64_t seed, std::string* problem = nullptr) const;
  // writes a heap atomically (a reader never sees a torn file). Throws std::runtime_error
  // naming the file when it cannot be written.
  void Put(const SettledHeap& stored) const;

 private:
  std::filesystem::path dir_;
  std::string key_;
};

// a heap generator behind a store: Generate loads a seed's stored heap when there is one
// (the same model and state bit for bit; the timings are of the loading, with no steps) and
// stores each heap it generates. The store's folder is made on the first Generate, whose
// renderer is part of the key. A store that cannot be read or written is said once on stderr
// and left alone: the heaps are generated. An empty root is no store. Not thread-safe, as its
// generator; copy- and move-constructible, not assignable, as its generator (a copy uses
// the same folder).
class StoredHeapGenerator {
 public:
  StoredHeapGenerator(const ObjectSet& objects, HeapConfig config, std::filesystem::path root,
                      std::string code_version);

  // the heap of `seed`, loaded or generated. Throws std::invalid_argument for a code version
  // that does not name its code (with a store), std::runtime_error as HeapGenerator::Generate.
  HeapScene Generate(uint64_t seed, Renderer& renderer);
  // whether the last Generate loaded its heap from the store
  bool last_from_store() const { return last_from_store_; }
  const HeapConfig& config() const { return generator_.config(); }

 private:
  // the store of this generator's heaps under root_, made on first use; null without one
  const HeapStore* Store(const Renderer& renderer);
  // stops using the store, saying why once on stderr
  void DropStore(const std::string& reason);

  HeapGenerator generator_;
  std::filesystem::path root_;
  std::string code_version_;
  std::optional<HeapStore> store_;
  bool last_from_store_ = false;
};

}  // namespace mechsearch
