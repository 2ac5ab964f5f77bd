#include "mechsearch/sim/heap_store.h"

#include <exception>
#include <stdexcept>
#include <system_error>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/sim/heap_output.h"

namespace mechsearch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// the file format of a stored heap; a file of another format is not read
constexpr const char* kStoredHeapFormat = "mechsearch-stored-heap-1";

json InputsToJson(const HeapStoreInputs& in) {
  return {{"code_version", in.code_version},
          {"objects_content_hash", in.objects_hash},
          {"gl_renderer", in.gl_renderer},
          {"heap", in.heap_config}};
}

template <class T>
std::vector<T> Array(const json& j, const char* key) {
  return j.at(key).get<std::vector<T>>();
}

}  // namespace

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
  // what the key stands for, for a person looking into the store
  if (!fs::exists(dir_ / "inputs.json", ec)) {
    WriteFileAtomic(dir_ / "inputs.json", InputsToJson(inputs).dump(2) + "\n");
  }
}

fs::path HeapStore::FileOf(uint64_t seed) const {
  return dir_ / ("seed_" + std::to_string(seed) + ".msgpack");
}

std::optional<StoredHeap> HeapStore::Find(uint64_t seed, std::string* problem) const {
  const fs::path file = FileOf(seed);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    const json j = ParseMsgpack(ReadFile(file));
    if (j.at("format").get<std::string>() != kStoredHeapFormat) {
      throw std::invalid_argument("format '" + j.at("format").get<std::string>() + "', not '" +
                                  kStoredHeapFormat + "'");
    }
    StoredHeap s;
    s.heap = HeapFromJson(j.at("heap"));
    if (s.heap.seed != seed) {
      throw std::invalid_argument("holds seed " + std::to_string(s.heap.seed));
    }
    s.buffer_scale = j.at("buffer_scale").get<int>();
    if (s.buffer_scale < 1) throw std::invalid_argument("buffer scale below 1");
    s.qpos = Array<mjtNum>(j, "qpos");
    s.qvel = Array<mjtNum>(j, "qvel");
    s.act = Array<mjtNum>(j, "act");
    s.ctrl = Array<mjtNum>(j, "ctrl");
    s.mocap_pos = Array<mjtNum>(j, "mocap_pos");
    s.mocap_quat = Array<mjtNum>(j, "mocap_quat");
    s.time = j.at("time").get<mjtNum>();
    return s;
  } catch (const std::exception& e) {
    if (problem) *problem = "heap store: " + file.string() + ": " + e.what();
    return std::nullopt;
  }
}

void HeapStore::Put(const StoredHeap& s) const {
  const json j = {{"format", kStoredHeapFormat},
                  {"heap", HeapToJson(s.heap)},
                  {"buffer_scale", s.buffer_scale},
                  {"qpos", s.qpos},
                  {"qvel", s.qvel},
                  {"act", s.act},
                  {"ctrl", s.ctrl},
                  {"mocap_pos", s.mocap_pos},
                  {"mocap_quat", s.mocap_quat},
                  {"time", s.time}};
  const std::vector<std::uint8_t> bytes = json::to_msgpack(j);
  WriteFileAtomic(FileOf(s.heap.seed),
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void CaptureWorldState(const mjModel* m, const mjData* d, StoredHeap& out) {
  out.qpos.assign(d->qpos, d->qpos + m->nq);
  out.qvel.assign(d->qvel, d->qvel + m->nv);
  out.act.assign(d->act, d->act + m->na);
  out.ctrl.assign(d->ctrl, d->ctrl + m->nu);
  out.mocap_pos.assign(d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
  out.mocap_quat.assign(d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  out.time = d->time;
}

bool RestoreWorldState(const StoredHeap& s, const mjModel* m, mjData* d) {
  auto fits = [](const std::vector<mjtNum>& v, int n) {
    return v.size() == static_cast<size_t>(n);
  };
  if (!fits(s.qpos, m->nq) || !fits(s.qvel, m->nv) || !fits(s.act, m->na) || !fits(s.ctrl, m->nu) ||
      !fits(s.mocap_pos, 3 * m->nmocap) || !fits(s.mocap_quat, 4 * m->nmocap)) {
    return false;
  }
  mju_copy(d->qpos, s.qpos.data(), m->nq);
  mju_copy(d->qvel, s.qvel.data(), m->nv);
  mju_copy(d->act, s.act.data(), m->na);
  mju_copy(d->ctrl, s.ctrl.data(), m->nu);
  mju_copy(d->mocap_pos, s.mocap_pos.data(), 3 * m->nmocap);
  mju_copy(d->mocap_quat, s.mocap_quat.data(), 4 * m->nmocap);
  d->time = s.time;
  return true;
}

}  // namespace mechsearch
