#include "mechsearch/sim/heap_store.h"

#include <cstdio>
#include <exception>
#include <stdexcept>
#include <system_error>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_fields.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/sim/heap_output.h"

namespace mechsearch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// the file format of a stored heap; a file of another format is not read
constexpr const char* kStoredHeapFormat = "mechsearch-stored-heap-2";

json InputsToJson(const HeapStoreInputs& in) {
  return {{"code_version", in.code_version},
          {"objects_content_hash", in.objects_hash},
          {"gl_renderer", in.gl_renderer},
          {"mujoco_version", in.mujoco_version},
          {"build", in.build},
          {"heap", in.heap_config}};
}

}  // namespace

// the world state's JSON, one field list both ways
template <class V>
void Fields(V& v, WorldState& w) {
  v("qpos", w.qpos);
  v("qvel", w.qvel);
  v("act", w.act);
  v("ctrl", w.ctrl);
  v("mocap_pos", w.mocap_pos);
  v("mocap_quat", w.mocap_quat);
  v("time", w.time);
}
MECHSEARCH_JSON_FIELDS(WorldState)

bool CodeVersionIsClean(const std::string& code_version) {
  return !code_version.empty() && code_version.find("dirty") == std::string::npos &&
         code_version.find("unknown") == std::string::npos;
}

HeapStore::HeapStore(const fs::path& root, const HeapStoreInputs& inputs) {
  if (!CodeVersionIsClean(inputs.code_version)) {
    throw std::invalid_argument("heap store " + root.string() + ": code version '" +
                                inputs.code_version +
                                "' does not name its code (a build from a modified tree); "
                                "commit and rebuild to store heaps");
  }
  // the key: every input but the seed
  const std::string inputs_text = InputsToJson(inputs).dump();
  key_ = ContentHash(inputs_text);
  dir_ = root / ("heaps-" + key_);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("heap store " + dir_.string() + ": " + ec.message());
  // what the key stands for, for a person looking into the store; a folder of the same key
  // made from other inputs is not used
  const fs::path inputs_file = dir_ / "inputs.json";
  const std::string inputs_pretty = InputsToJson(inputs).dump(2) + "\n";
  if (!fs::exists(inputs_file, ec)) {
    WriteFileAtomic(inputs_file, inputs_pretty);
  } else if (ReadFile(inputs_file) != inputs_pretty) {
    throw std::runtime_error("heap store " + inputs_file.string() +
                             ": made from other inputs than this run's under the same key");
  }
}

fs::path HeapStore::FileOf(uint64_t seed) const {
  return dir_ / ("seed_" + std::to_string(seed) + ".msgpack");
}

std::optional<SettledHeap> HeapStore::Find(uint64_t seed, std::string* problem) const {
  const fs::path file = FileOf(seed);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    const json j = ParseMsgpack(ReadFile(file));
    if (j.at("format").get<std::string>() != kStoredHeapFormat) {
      throw std::invalid_argument("format '" + j.at("format").get<std::string>() + "', not '" +
                                  kStoredHeapFormat + "'");
    }
    SettledHeap s;
    s.heap = HeapFromJson(j.at("heap"));
    if (s.heap.seed != seed) {
      throw std::invalid_argument("holds seed " + std::to_string(s.heap.seed));
    }
    s.buffer_scale = j.at("buffer_scale").get<int>();
    if (s.buffer_scale < 1) throw std::invalid_argument("buffer scale below 1");
    s.state = j.at("state").get<WorldState>();
    return s;
  } catch (const std::exception& e) {
    if (problem) *problem = "heap store: " + file.string() + ": " + e.what();
    return std::nullopt;
  }
}

void HeapStore::Put(const SettledHeap& s) const {
  const json j = {{"format", kStoredHeapFormat},
                  {"heap", HeapToJson(s.heap)},
                  {"buffer_scale", s.buffer_scale},
                  {"state", s.state}};
  const std::vector<std::uint8_t> bytes = json::to_msgpack(j);
  WriteFileAtomic(FileOf(s.heap.seed),
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

StoredHeapGenerator::StoredHeapGenerator(const ObjectSet& objects, HeapConfig config, fs::path root,
                                         std::string code_version)
    : generator_(objects, std::move(config)),
      root_(std::move(root)),
      code_version_(std::move(code_version)) {}

const HeapStore* StoredHeapGenerator::Store(const Renderer& renderer) {
  if (root_.empty()) return nullptr;
  if (store_) return &*store_;
  HeapStoreInputs inputs;
  inputs.code_version = code_version_;
  inputs.gl_renderer = renderer.context().renderer() + ", " + renderer.context().version();
  inputs.heap_config = json(generator_.config());
  // a store that cannot be used is a cache miss for good: said once, and the heaps generated
  try {
    inputs.objects_hash = generator_.objects().ContentHash();
    store_.emplace(root_, inputs);
  } catch (const std::runtime_error& e) {
    DropStore(e.what());
    return nullptr;
  }
  return &*store_;
}

void StoredHeapGenerator::DropStore(const std::string& reason) {
  std::fprintf(stderr, "%s; heaps are generated and not stored\n", reason.c_str());
  store_.reset();
  root_.clear();
}

HeapScene StoredHeapGenerator::Generate(uint64_t seed, Renderer& renderer) {
  last_from_store_ = false;
  const HeapStore* store = Store(renderer);
  if (!store) return generator_.Generate(seed, renderer);
  // the stored heap, when there is one that fits
  std::string problem;
  if (std::optional<SettledHeap> stored = store->Find(seed, &problem)) {
    std::optional<HeapScene> loaded = generator_.Rebuild(seed, std::move(*stored), &problem);
    if (loaded) {
      last_from_store_ = true;
      return std::move(*loaded);
    }
    problem = "heap store: " + store->FileOf(seed).string() + ": " + problem;
  }
  if (!problem.empty()) std::fprintf(stderr, "%s; generating it again\n", problem.c_str());
  // generated, and kept for the next run on the same heaps
  SettledHeap settled;
  HeapScene out = generator_.Generate(seed, renderer, &settled);
  try {
    store->Put(settled);
  } catch (const std::runtime_error& e) {
    DropStore(std::string("heap store: ") + e.what());  // the heap is good; the store is not
  }
  return out;
}

}  // namespace mechsearch
