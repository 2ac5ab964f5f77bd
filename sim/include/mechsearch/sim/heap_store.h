// Settled heaps kept on disk and reused across runs. A heap is a pure function of the object
// set, the heap configuration, the seed, the code and the GL renderer that chose its target,
// so a second study on the same heaps can load each one instead of dropping and settling it
// again. A loaded heap is the generated one bit for bit: the same model is compiled from the
// same drop plan and the settled state is copied back exactly (tests/sim/heap_store_test.cc).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

// what the store keeps of one heap: its record and the settled state of its world
struct StoredHeap {
  Heap heap;             // timings are those of the run that generated it
  int buffer_scale = 1;  // the contact buffers the successful attempt compiled with
  std::vector<mjtNum> qpos, qvel, act, ctrl, mocap_pos, mocap_quat;
  mjtNum time = 0;
};

// the inputs a stored heap depends on, other than its seed
struct HeapStoreInputs {
  std::string code_version;    // CodeVersion() of the generating build
  std::string objects_hash;    // ObjectSet::ContentHash()
  std::string gl_renderer;     // GL_RENDERER of the context that rendered the target masks
  nlohmann::json heap_config;  // the HeapConfig, num_objects included
};

// a version string that names its code: not empty and not built from a modified tree
bool CodeVersionIsClean(const std::string& code_version);

// the folder of one generator's heaps under a store: root/heaps-<16 hex digits>, the hash of
// every input. Value type; copyable.
class HeapStore {
 public:
  // writes root/heaps-<key>/inputs.json (what the key stands for) when it is not there yet.
  // Throws std::invalid_argument for a code version that does not name its code (a build
  // from a modified tree, "-dirty"): two such builds could differ and share a key.
  // Throws std::runtime_error naming the folder when it cannot be made.
  HeapStore(const std::filesystem::path& root, const HeapStoreInputs& inputs);

  const std::filesystem::path& dir() const { return dir_; }
  const std::string& key() const { return key_; }
  std::filesystem::path FileOf(uint64_t seed) const;

  // the stored heap of a seed; nullopt when there is none, or when its file cannot be read
  // (then *problem says why, naming the file, and the caller generates it again)
  std::optional<StoredHeap> Find(uint64_t seed, std::string* problem = nullptr) const;
  // writes a heap atomically (a reader never sees a torn file). Throws std::runtime_error
  // naming the file when it cannot be written.
  void Put(const StoredHeap& stored) const;

 private:
  std::filesystem::path dir_;
  std::string key_;
};

// the state of a world that a stored heap keeps
void CaptureWorldState(const mjModel* m, const mjData* d, StoredHeap& out);
// puts a stored state into a world compiled from the same model; false when the sizes do not
// match the model (then nothing is changed)
bool RestoreWorldState(const StoredHeap& stored, const mjModel* m, mjData* d);

}  // namespace mechsearch
