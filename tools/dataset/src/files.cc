// The dataset's files: atomic writes, scene markers (resume) and dataset.json (the
// manifest every run, shard and merge must agree on).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "dataset_internal.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/json_fields.h"
#include "mechsearch/base/json_read.h"

namespace mechsearch {
namespace dataset {

bool InTest(int test_every, int heap) {
  return test_every > 0 && heap % test_every == test_every - 1;
}

// ---------------------------------------------------------------- atomic writes

void WriteNoSync(const fs::path& path, std::string_view bytes) {
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(errno));
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  int err = ok ? 0 : errno;
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    err = errno;
  }
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": write failed: " + std::strerror(err ? err : EIO));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
  }
}

void SyncFilesystem(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) throw std::runtime_error(dir.string() + ": cannot open: " + std::strerror(errno));
  const int rc = ::syncfs(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error(dir.string() + ": sync failed: " + std::strerror(err));
}

void MakeDirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create folder: " + ec.message());
}

AtomicStream::AtomicStream(fs::path path) : path_(std::move(path)) {
  tmp_ = path_;
  tmp_ += ".tmp." + std::to_string(::getpid());
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) throw std::runtime_error(path_.string() + ": cannot write: " + std::strerror(errno));
}

AtomicStream::~AtomicStream() {
  if (f_) std::fclose(f_);
  if (!committed_) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicStream::Append(std::string_view bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), f_) != bytes.size()) {
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
  }
}

void AtomicStream::Commit() {
  bool ok = std::fflush(f_) == 0;
  int err = ok ? 0 : errno;
  if (ok && ::fsync(::fileno(f_)) != 0 && errno != EINVAL) ok = false, err = errno;
  if (std::fclose(f_) != 0 && ok) ok = false, err = errno;
  f_ = nullptr;
  if (!ok) throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(err));
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) throw std::runtime_error(path_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
}

// ---------------------------------------------------------------- reading

std::string HashFile(const fs::path& path) {
  RequireRegularFile(path);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path.string() + ": cannot open: " + std::strerror(errno));
  Fnv fnv;
  std::vector<char> buf(1 << 20);
  for (size_t n; (n = std::fread(buf.data(), 1, buf.size(), f)) > 0;)
    fnv.Add(std::string_view(buf.data(), n));
  std::fclose(f);
  return fnv.Hex();
}

json ReadJson(const fs::path& path) {
  const std::string text = ReadFile(path);
  try {
    return ParseJson(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

// ---------------------------------------------------------------- scene files

json ReadMarker(const fs::path& dir, int scene) {
  const fs::path marker = dir / SceneRel(scene) / kMarker;
  std::error_code ec;
  if (!fs::is_regular_file(marker, ec)) return nullptr;
  try {
    json m = ParseJson(ReadFile(marker));
    if (m.value("format_version", 0) != kDatasetFormatVersion || m.value("scene_id", -1) != scene)
      return nullptr;
    // a marker whose counts or file names could not have come from us is not one
    const json& images = m.at("images");
    if (!images.is_number_integer() || images.get<int64_t>() < 0 ||
        images.get<int64_t>() > kMaxViews)
      return nullptr;
    for (const auto& [name, rec] : m.at("files").items()) {
      if (!IsContainedRelativePath(name) || !rec.at("fnv1a64").is_string()) return nullptr;
    }
    return m;
  } catch (const std::exception&) {
  }
  return nullptr;
}

void SceneWriter::Write(const std::string& rel, std::string_view bytes) {
  WriteNoSync(dir_ / rel, bytes);
  files_[rel] = {{"bytes", bytes.size()}, {"fnv1a64", ContentHash(bytes)}};
}

void SceneWriter::WriteByImage(const std::string& rel, const json& j, int images) {
  std::string s = "{";
  for (int im = 0; im < images; ++im) {
    const std::string key = std::to_string(im);
    const json& value = j.at(key);
    s += (im ? ",\n" : "\n") + json(key).dump() + ": ";
    if (!value.is_array()) {
      s += value.dump();
      continue;
    }
    s += "[";
    for (size_t i = 0; i < value.size(); ++i) s += (i ? ",\n  " : "\n  ") + value[i].dump();
    s += "]";
  }
  Write(rel, s + "\n}\n");
}

// ---------------------------------------------------------------- manifest

DatasetInfo ReadDatasetInfo(const fs::path& dir) {
  const fs::path file = dir / "dataset.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw std::runtime_error(dir.string() + ": not a mechsearch dataset (no dataset.json)");
  DatasetInfo info;
  info.config = ReadJson(file);
  try {
    if (info.config.at("format_version").get<int>() != kDatasetFormatVersion) {
      throw std::runtime_error("format version " + info.config.at("format_version").dump() +
                               ", expected " + std::to_string(kDatasetFormatVersion));
    }
    json_fields::ReadValue(info.config.at("heaps"), info.heaps);
    json_fields::ReadValue(info.config.at("views"), info.views);
    json_fields::ReadValue(info.config.at("test_every"), info.test_every);
    json_fields::ReadValue(info.config.at("seed"), info.seed);
    // the counts everything else loops over and allocates by
    if (info.heaps < 0 || info.heaps > kMaxHeaps)
      throw std::runtime_error("heaps must lie in 0.." + std::to_string(kMaxHeaps));
    if (info.views < 1 || info.views > kMaxViews)
      throw std::runtime_error("views must lie in 1.." + std::to_string(kMaxViews));
    if (info.test_every < 0) throw std::runtime_error("test_every must be >= 0");
    // the nominal camera the assembly writes
    const json& camera = info.config.at("camera");
    for (const char* key : {"focal_min", "focal_max", "width", "height"}) {
      if (!camera.at(key).is_number())
        throw std::runtime_error(std::string("camera.") + key + " is not a number");
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return info;
}

void PrepareDatasetDir(const fs::path& dir, const json& config) {
  MakeDirs(dir / "scenes");
  const fs::path file = dir / "dataset.json";
  std::error_code ec;
  if (fs::exists(file, ec)) {
    const json existing = ReadJson(file);
    if (existing != config) {
      throw std::runtime_error(
          dir.string() +
          ": holds a dataset made with other settings or code: the first difference is " +
          ::mechsearch::DescribeDifference(existing, config, "there") +
          "; choose another folder or the same settings and code version");
    }
    return;
  }
  WriteFileAtomic(file, config.dump(1) + "\n");
}

}  // namespace dataset

// ---------------------------------------------------------------- public

template <class V>
void Fields(V& v, ViewRanges& r) {
  v("width", r.width);
  v("height", r.height);
  v("focal_min", r.focal_min);
  v("focal_max", r.focal_max);
  v("principal_offset", r.principal_offset);
  v("target_range", r.target_range);
  v("height_min", r.height_min);
  v("height_max", r.height_max);
  v("max_tilt_deg", r.max_tilt_deg);
  v("max_rotation_deg", r.max_rotation_deg);
}
MECHSEARCH_JSON_FIELDS(ViewRanges)

nlohmann::json DatasetConfigToJson(const DatasetConfig& c, const ObjectSet& objects) {
  // the dataset's own settings, the whole heap configuration, the object set by content (not
  // by path: copies of a set give the same dataset) and the code version
  return {{"format_version", kDatasetFormatVersion},
          {"generator", "mechsearch dataset"},
          {"heaps", c.heaps},
          {"views", c.views},
          {"min_objects", c.min_objects},
          {"max_objects", c.max_objects},
          {"seed", c.seed},
          {"test_every", c.test_every},
          {"object_set", {{"count", objects.size()}, {"content_hash", objects.ContentHash()}}},
          {"camera", c.camera},
          {"config", {{"heap", c.heap}}},
          {"code_version", c.code_version}};
}

}  // namespace mechsearch
