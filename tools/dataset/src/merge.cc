// Assembling and merging: the global files (camera.json, splits, COCO per split) rebuilt
// from the per-scene files in heap order, and complete scenes copied between datasets.
#include <cstring>
#include <stdexcept>

#include "dataset_internal.h"
#include "mechsearch/base/folder_lock.h"
#include "mechsearch/base/io.h"

namespace mechsearch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace dataset {
namespace {

// the markers of every scene, and the counts of the complete ones
std::vector<json> ReadMarkers(const fs::path& dir, const DatasetInfo& info,
                              AssembleResult& result) {
  std::vector<json> markers(static_cast<size_t>(info.heaps));
  for (int i = 0; i < info.heaps; ++i) {
    markers[static_cast<size_t>(i)] = ReadMarker(dir, i);
    const json& m = markers[static_cast<size_t>(i)];
    if (m.is_null()) {
      ++result.missing;
      result.missing_heaps.push_back(i);
      continue;
    }
    if (!m.contains("failed") && m.at("images").get<int>() != info.views) {
      throw std::runtime_error((dir / SceneRel(i) / kMarker).string() + ": holds " +
                               m.at("images").dump() + " images, the dataset " +
                               std::to_string(info.views));
    }
    ++result.complete;
    if (m.contains("failed")) ++result.failed;
    result.images += m.value("images", 0);
    result.annotations += m.value("annotations", 0);
  }
  return markers;
}

// BOP camera.json: the nominal camera (each image's own is in scene_camera.json)
void WriteNominalCamera(const DatasetInfo& info, AssemblyOutput& out) {
  const json& cam = info.config.at("camera");
  const double f = 0.5 * (cam.at("focal_min").get<double>() + cam.at("focal_max").get<double>());
  const int w = cam.at("width").get<int>(), h = cam.at("height").get<int>();
  json camera = {{"cx", (w - 1) / 2.0},
                 {"cy", (h - 1) / 2.0},
                 {"depth_scale", 1.0},
                 {"fx", f},
                 {"fy", f},
                 {"height", h},
                 {"width", w},
                 {"note", "nominal; every image has its own cam_K in scenes/*/scene_camera.json"}};
  out.Begin("camera.json");
  out.Append(camera.dump(1) + "\n");
  out.End();
}

// the complete scenes with images of one split
std::vector<int> SplitScenes(const DatasetInfo& info, const std::vector<json>& markers, bool test) {
  std::vector<int> scenes;
  for (int i = 0; i < info.heaps; ++i) {
    const json& m = markers[static_cast<size_t>(i)];
    if (!m.is_null() && !m.contains("failed") && m.value("images", 0) > 0 &&
        InTest(info.test_every, i) == test) {
      scenes.push_back(i);
    }
  }
  return scenes;
}

// splits: the rgb file of every image, relative to the dataset folder
void WriteSplitList(const std::string& split, const std::vector<int>& scenes,
                    const std::vector<json>& markers, AssemblyOutput& out) {
  out.Begin("splits/" + split + ".txt");
  for (int i : scenes) {
    for (int v = 0; v < markers[static_cast<size_t>(i)].value("images", 0); ++v) {
      out.Append(SceneRel(i) + "/rgb/" + Id6(v) + ".png\n");
    }
  }
  out.End();
}

// coco: images of every scene, then annotations of every scene (one entry a line)
void WriteCocoSplit(const fs::path& dir, const DatasetInfo& info, const std::string& split,
                    const std::vector<int>& scenes, AssemblyOutput& out) {
  json header = {
      {"description", "mechsearch synthetic heaps, " + split + " split (docs/dataset_format.md)"},
      {"format_version", kDatasetFormatVersion},
      {"seed", info.seed},
      {"split", split}};
  out.Begin("coco/instances_" + split + ".json");
  out.Append("{\"info\": " + header.dump() + ",\n\"licenses\": [],\n");
  out.Append(
      "\"categories\": [{\"id\": 1, \"name\": \"object\", \"supercategory\": \"object\"}],\n");
  for (const char* key : {"images", "annotations"}) {
    out.Append(std::string("\"") + key + "\": [");
    bool first = true;
    for (int i : scenes) {
      const fs::path file = dir / SceneRel(i) / "coco.json";
      const json part = ReadJson(file);
      if (!part.contains(key) || !part.at(key).is_array())
        throw std::runtime_error(file.string() + ": no '" + key + "' list");
      for (const json& entry : part.at(key)) {
        out.Append(first ? "\n" : ",\n");
        out.Append(entry.dump());
        first = false;
      }
    }
    out.Append(std::string("\n]") + (std::strcmp(key, "images") == 0 ? ",\n" : "}\n"));
  }
  out.End();
}

// copies every recorded file of a complete scene, then the marker last
void CopyScene(const fs::path& from, const fs::path& to, const json& marker) {
  std::error_code ec;
  fs::remove_all(to, ec);
  for (const char* sub : kImageFolders) MakeDirs(to / sub);
  for (const auto& [name, rec] : marker.at("files").items()) {
    const std::string bytes = ReadFile(from / name);
    if (ContentHash(bytes) != rec.at("fnv1a64").get<std::string>()) {
      throw std::runtime_error((from / name).string() +
                               ": content differs from its completion record; not merged");
    }
    WriteNoSync(to / name, bytes);
  }
  SyncFilesystem(to);
  WriteFileAtomic(to / kMarker, ReadFile(from / kMarker));
}

}  // namespace

void DiskOutput::Begin(const std::string& rel) {
  MakeDirs((dir_ / rel).parent_path());
  stream_ = std::make_unique<AtomicStream>(dir_ / rel);
}

void DiskOutput::End() {
  stream_->Commit();
  stream_.reset();
}

AssembleResult Assemble(const fs::path& dir, AssemblyOutput& out, bool force) {
  const DatasetInfo info = ReadDatasetInfo(dir);
  AssembleResult result;
  result.scenes = info.heaps;
  const std::vector<json> markers = ReadMarkers(dir, info, result);
  if (result.missing > 0 && !force) return result;

  WriteNominalCamera(info, out);
  for (const bool test : {false, true}) {
    const std::string split = test ? "test" : "train";
    const std::vector<int> scenes = SplitScenes(info, markers, test);
    WriteSplitList(split, scenes, markers, out);
    WriteCocoSplit(dir, info, split, scenes, out);
  }
  result.written = true;
  return result;
}

}  // namespace dataset

// ---------------------------------------------------------------- public

AssembleResult AssembleDataset(const fs::path& dir) {
  dataset::DiskOutput out(dir);
  return dataset::Assemble(dir, out, false);
}

DatasetShardProgress ReadDatasetShardProgress(const fs::path& dir, int shard_index,
                                              int shard_count) {
  const dataset::DatasetInfo info = dataset::ReadDatasetInfo(dir);
  DatasetShardProgress p;
  for (int i = 0; i < info.heaps; ++i) {
    if (shard_count < 1 || i % shard_count != shard_index) continue;
    ++p.heaps_expected;
    if (!dataset::ReadMarker(dir, i).is_null()) ++p.heaps_complete;
  }
  return p;
}

AssembleResult MergeDatasets(const std::vector<fs::path>& sources, const fs::path& out) {
  if (sources.empty()) throw std::invalid_argument("merge: no source folders");
  const FolderLock writer = FolderLock::Acquire(out, "dataset merge");
  std::vector<dataset::DatasetInfo> infos;
  for (const fs::path& s : sources) infos.push_back(dataset::ReadDatasetInfo(s));
  for (size_t i = 1; i < infos.size(); ++i) {
    if (infos[i].config != infos[0].config) {
      throw std::runtime_error(sources[i].string() + ": dataset settings or code differ from " +
                               sources[0].string() + ": the first difference is " +
                               DescribeDifference(infos[0].config, infos[i].config, "there"));
    }
  }
  dataset::PrepareDatasetDir(out, infos[0].config);
  std::error_code ec;
  for (size_t s = 0; s < sources.size(); ++s) {
    if (fs::equivalent(sources[s], out, ec)) continue;
    for (int i = 0; i < infos[s].heaps; ++i) {
      const json src = dataset::ReadMarker(sources[s], i);
      if (src.is_null()) continue;
      const json have = dataset::ReadMarker(out, i);
      if (!have.is_null()) {
        if (have != src) {
          throw std::runtime_error(dataset::SceneRel(i) + ": differs between " +
                                   sources[s].string() + " and " + out.string() +
                                   " (other renderer or settings?)");
        }
        continue;
      }
      dataset::CopyScene(sources[s] / dataset::SceneRel(i), out / dataset::SceneRel(i), src);
    }
  }
  return AssembleDataset(out);
}

nlohmann::json AssembleResultJson(const AssembleResult& r) {
  return {{"scenes", r.scenes},
          {"complete", r.complete},
          {"failed", r.failed},
          {"missing", r.missing},
          {"missing_heaps", r.missing_heaps},
          {"images", r.images},
          {"annotations", r.annotations},
          {"written", r.written}};
}

}  // namespace mechsearch
