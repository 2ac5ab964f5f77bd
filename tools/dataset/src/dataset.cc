#include "mechsearch/dataset/dataset.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

long PeakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// six-digit ids, as BOP names its folders and files
std::string Id6(long id) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06ld", id);
  return buf;
}
std::string SceneRel(int scene) { return "scenes/" + Id6(scene); }
std::string MaskName(int image, int gt) { return Id6(image) + "_" + Id6(gt) + ".png"; }

// coco ids: images numbered from 1 in (heap, view) order; annotations below their image
int64_t CocoImageId(int scene, int views, int view) { return static_cast<int64_t>(scene) * views + view + 1; }
int64_t CocoAnnotationId(int64_t image_id, int gt) { return image_id * 1000 + gt + 1; }

constexpr const char* kMarker = "complete.json";
constexpr const char* kImageFolders[] = {"rgb", "depth", "depth_m", "modal", "mask", "mask_visib"};

// incremental 64-bit FNV-1a, the same digits as ContentHash
class Fnv {
 public:
  void Add(std::string_view bytes) {
    for (unsigned char c : bytes) {
      h_ ^= c;
      h_ *= 1099511628211ull;
    }
  }
  std::string Hex() const {
    char buf[17];
    std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  uint64_t h_ = 1469598103934665603ull;
};

// ---------------------------------------------------------------- files

// temp file + rename without fsync: the scene's marker comes after one filesystem sync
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

// flushes everything written to the filesystem holding dir (one journal commit)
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

// a big file written in pieces, renamed into place on Commit (removed otherwise)
class AtomicStream {
 public:
  explicit AtomicStream(fs::path path) : path_(std::move(path)) {
    tmp_ = path_;
    tmp_ += ".tmp." + std::to_string(::getpid());
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (!f_) throw std::runtime_error(path_.string() + ": cannot write: " + std::strerror(errno));
  }
  ~AtomicStream() {
    if (f_) std::fclose(f_);
    if (!committed_) {
      std::error_code ec;
      fs::remove(tmp_, ec);
    }
  }
  AtomicStream(const AtomicStream&) = delete;
  AtomicStream& operator=(const AtomicStream&) = delete;

  void Append(std::string_view bytes) {
    if (std::fwrite(bytes.data(), 1, bytes.size(), f_) != bytes.size()) {
      throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
    }
  }
  void Commit() {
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

 private:
  fs::path path_, tmp_;
  std::FILE* f_ = nullptr;
  bool committed_ = false;
};

// PNG bytes (3-channel input is RGB)
std::string PngBytes(const cv::Mat& image) {
  cv::Mat out = image;
  if (image.channels() == 3) cv::cvtColor(image, out, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", out, bytes)) throw std::runtime_error("PNG encoding failed");
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}


// the ContentHash of a file, read in pieces
std::string HashFile(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path.string() + ": cannot open: " + std::strerror(errno));
  Fnv fnv;
  std::vector<char> buf(1 << 20);
  for (size_t n; (n = std::fread(buf.data(), 1, buf.size(), f)) > 0;) fnv.Add(std::string_view(buf.data(), n));
  std::fclose(f);
  return fnv.Hex();
}

json ReadJson(const fs::path& path) {
  const std::string text = ReadFile(path);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

// the marker of a complete scene, or null when the scene is missing or torn
json ReadMarker(const fs::path& dir, int scene) {
  const fs::path marker = dir / SceneRel(scene) / kMarker;
  std::error_code ec;
  if (!fs::is_regular_file(marker, ec)) return nullptr;
  try {
    json m = json::parse(ReadFile(marker));
    if (m.value("format_version", 0) == kDatasetFormatVersion && m.value("scene_id", -1) == scene) return m;
  } catch (const std::exception&) {
  }
  return nullptr;
}

// writes the files of one scene and keeps their sizes and hashes for the marker
class SceneWriter {
 public:
  explicit SceneWriter(fs::path dir) : dir_(std::move(dir)) {}
  void Write(const std::string& rel, std::string_view bytes) {
    WriteNoSync(dir_ / rel, bytes);
    files_[rel] = {{"bytes", bytes.size()}, {"fnv1a64", ContentHash(bytes)}};
  }
  void WriteJson(const std::string& rel, const json& j) { Write(rel, j.dump(1) + "\n"); }
  // a BOP file: image ids "0".."n-1" in numeric order, one a line, list entries on their own lines
  void WriteByImage(const std::string& rel, const json& j, int images) {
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
  const json& files() const { return files_; }

 private:
  fs::path dir_;
  json files_ = json::object();
};

// ---------------------------------------------------------------- geometry

json Row9(const Eigen::Matrix3d& m) {
  json out = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.push_back(m(r, c));
  }
  return out;
}
json Vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
Eigen::Matrix3d KMatrix(const Camera& c) {
  Eigen::Matrix3d k;
  k << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return k;
}
Eigen::Matrix3d Matrix3FromJson(const json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(static_cast<size_t>(3 * r + c)).get<double>();
  }
  return m;
}
Eigen::Vector3d Vector3FromJson(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

// radius of the origin-centred sphere holding the render mesh and the hulls, m
double RenderRadius(const ObjectModel& model) {
  double r = model.BoundingRadius();
  for (const Eigen::Vector3d& v : model.visual.vertices) r = std::max(r, v.norm());
  return r;
}

json RleJson(const Rle& rle) { return {{"size", {rle.height, rle.width}}, {"counts", RleToString(rle)}}; }
json BopBox(const std::vector<int>& box) {
  if (box[2] == 0) return json::array({-1, -1, -1, -1});
  return json::array({box[0], box[1], box[2], box[3]});
}

// ---------------------------------------------------------------- one scene

struct SceneResult {
  int images = 0;
  int annotations = 0;
  bool failed = false;
  double generate_s = 0, render_s = 0, write_s = 0;
  std::vector<std::string> notes;
};

// one heap generator per object count (a generator's count is fixed)
class GeneratorPool {
 public:
  GeneratorPool(const ObjectSet& objects, const HeapConfig& config) : objects_(objects), config_(config) {}
  HeapGenerator& Get(int num_objects) {
    auto it = generators_.find(num_objects);
    if (it == generators_.end()) {
      HeapConfig c = config_;
      c.num_objects = num_objects;
      it = generators_.emplace(num_objects, std::make_unique<HeapGenerator>(objects_, c)).first;
    }
    return *it->second;
  }

 private:
  const ObjectSet& objects_;
  HeapConfig config_;
  std::map<int, std::unique_ptr<HeapGenerator>> generators_;
};

SceneResult RenderScene(const DatasetConfig& cfg, const fs::path& dir, int scene_id, GeneratorPool& pool,
                        Renderer& renderer) {
  SceneResult result;
  const auto t0 = Clock::now();
  const uint64_t heap_seed = DatasetHeapSeed(cfg.seed, scene_id);
  // the heap's own draws: object count first, then every camera
  Rng rng(DatasetViewSeed(heap_seed));
  const int num_objects = cfg.min_objects + static_cast<int>(rng.Index(static_cast<uint64_t>(cfg.max_objects - cfg.min_objects + 1)));
  std::vector<Camera> cameras;
  for (int v = 0; v < cfg.views; ++v) cameras.push_back(SampleView(cfg.camera, rng));

  // a torn folder from an earlier run is redone from scratch
  const fs::path scene_dir = dir / SceneRel(scene_id);
  std::error_code ec;
  fs::remove_all(scene_dir, ec);
  if (ec) throw std::runtime_error(scene_dir.string() + ": cannot clear: " + ec.message());
  for (const char* sub : kImageFolders) MakeDirs(scene_dir / sub);
  json marker = {{"format_version", kDatasetFormatVersion}, {"scene_id", scene_id}, {"heap_seed", heap_seed},
                 {"num_objects", num_objects}};

  HeapScene heap;
  try {
    heap = pool.Get(num_objects).Generate(heap_seed, renderer);
  } catch (const std::runtime_error& e) {
    // a heap whose physics failed every attempt: an empty scene, counted
    result.failed = true;
    result.notes.push_back("scene " + Id6(scene_id) + ": " + e.what());
    marker["failed"] = e.what();
    marker["images"] = 0;
    marker["annotations"] = 0;
    marker["files"] = json::object();
    SyncFilesystem(scene_dir);
    WriteFileAtomic(scene_dir / kMarker, marker.dump(1) + "\n");
    result.generate_s = Seconds(t0, Clock::now());
    return result;
  }
  for (const std::string& n : heap.heap.notes) result.notes.push_back("scene " + Id6(scene_id) + ": " + n);
  const auto t1 = Clock::now();
  result.generate_s = Seconds(t0, t1);

  World& world = *heap.world;
  const std::vector<HeapObject>& objects = heap.heap.objects;
  SceneWriter writer(scene_dir);
  json scene_camera = json::object(), scene_gt = json::object(), scene_gt_info = json::object();
  json coco_images = json::array(), coco_annotations = json::array();
  const std::string rel = SceneRel(scene_id);

  for (int v = 0; v < cfg.views; ++v) {
    const Camera& cam = cameras[static_cast<size_t>(v)];
    auto r0 = Clock::now();
    Frame frame = renderer.Render(world.model(), world.data(), cam, kRenderDepth | kRenderModal | kRenderRgb);
    std::vector<cv::Mat> amodal = renderer.RenderAmodal(world.model(), world.data(), cam);
    auto r1 = Clock::now();
    result.render_s += Seconds(r0, r1);

    // images
    const std::string im = Id6(v);
    writer.Write("rgb/" + im + ".png", PngBytes(frame.rgb));
    writer.Write("depth/" + im + ".png", PngBytes(DepthToMillimetres(frame.depth)));
    writer.Write("depth_m/" + im + ".npy", NpyBytes(frame.depth));
    writer.Write("modal/" + im + ".png", PngBytes(frame.modal));

    // camera: intrinsics and world-to-camera (mm)
    const Eigen::Matrix3d r_w2c = cam.world_from_camera.linear().transpose();
    const Eigen::Vector3d t_w2c = -r_w2c * cam.world_from_camera.translation();
    scene_camera[std::to_string(v)] = {{"cam_K", Row9(KMatrix(cam))},
                                       {"cam_R_w2c", Row9(r_w2c)},
                                       {"cam_t_w2c", Vec3(1000.0 * t_w2c)},
                                       {"depth_scale", 1.0},
                                       {"width", cam.width},
                                       {"height", cam.height}};
    const int64_t image_id = CocoImageId(scene_id, cfg.views, v);
    coco_images.push_back({{"id", image_id},
                           {"file_name", rel + "/rgb/" + im + ".png"},
                           {"depth_file", rel + "/depth/" + im + ".png"},
                           {"depth_m_file", rel + "/depth_m/" + im + ".npy"},
                           {"modal_file", rel + "/modal/" + im + ".png"},
                           {"width", cam.width},
                           {"height", cam.height},
                           {"scene_id", scene_id},
                           {"im_id", v},
                           {"cam_K", Row9(KMatrix(cam))}});

    // one ground-truth entry per object in the bin, in object order
    json gts = json::array(), infos = json::array();
    const cv::Mat valid_depth = frame.depth > 0;
    int gt = 0;
    for (size_t k = 0; k < objects.size(); ++k) {
      const HeapObject& o = objects[k];
      if (!o.in_bin) continue;
      const int inst = static_cast<int>(k) + 1;
      const cv::Mat visib = frame.modal == inst;
      const cv::Mat& full = amodal[k];
      const Rle visib_rle = EncodeRle(visib), full_rle = EncodeRle(full);
      const int64_t px_visib = RleArea(visib_rle), px_all = RleArea(full_rle);
      const int px_valid = cv::countNonZero(full & valid_depth);
      const std::vector<int> box_visib = RleBox(visib_rle), box_all = RleBox(full_rle);
      const double visib_fract = px_all > 0 ? static_cast<double>(px_visib) / static_cast<double>(px_all) : 0.0;
      writer.Write("mask/" + MaskName(v, gt), PngBytes(full));
      writer.Write("mask_visib/" + MaskName(v, gt), PngBytes(visib));

      const Eigen::Matrix3d r_m2c = r_w2c * o.orientation.toRotationMatrix();
      const Eigen::Vector3d t_m2c = r_w2c * o.position + t_w2c;
      gts.push_back({{"obj_id", o.set_index + 1}, {"inst_id", inst}, {"cam_R_m2c", Row9(r_m2c)}, {"cam_t_m2c", Vec3(1000.0 * t_m2c)}});
      infos.push_back({{"bbox_obj", BopBox(box_all)},
                       {"bbox_visib", BopBox(box_visib)},
                       {"px_count_all", px_all},
                       {"px_count_valid", px_valid},
                       {"px_count_visib", px_visib},
                       {"visib_fract", visib_fract}});
      if (px_visib > 0) {
        coco_annotations.push_back({{"id", CocoAnnotationId(image_id, gt)},
                                    {"image_id", image_id},
                                    {"category_id", 1},
                                    {"iscrowd", 0},
                                    {"segmentation", RleJson(visib_rle)},
                                    {"area", px_visib},
                                    {"bbox", {box_visib[0], box_visib[1], box_visib[2], box_visib[3]}},
                                    {"amodal_segmentation", RleJson(full_rle)},
                                    {"amodal_area", px_all},
                                    {"amodal_bbox", {box_all[0], box_all[1], box_all[2], box_all[3]}},
                                    {"visible_fraction", visib_fract},
                                    {"gt_index", gt},
                                    {"inst_id", inst},
                                    {"obj_id", o.set_index + 1},
                                    {"object_name", o.name},
                                    {"family", heap.models[k].family}});
        ++result.annotations;
      }
      ++gt;
    }
    scene_gt[std::to_string(v)] = gts;
    scene_gt_info[std::to_string(v)] = infos;
    ++result.images;
    result.write_s += Seconds(r1, Clock::now());
  }

  // per-scene annotations, then the marker once everything is on disk
  const auto w0 = Clock::now();
  json heap_json = {{"scene_id", scene_id}, {"heap_seed", heap_seed}, {"attempt", heap.heap.attempt},
                    {"num_objects", objects.size()},
                    {"target_inst_id", heap.heap.target + 1},
                    {"notes", heap.heap.notes}};
  json objs = json::array();
  for (size_t k = 0; k < objects.size(); ++k) {
    const HeapObject& o = objects[k];
    objs.push_back({{"inst_id", k + 1},
                    {"obj_id", o.set_index + 1},
                    {"name", o.name},
                    {"family", heap.models[k].family},
                    {"in_bin", o.in_bin},
                    {"position_m", Vec3(o.position)},
                    {"quaternion_wxyz", {o.orientation.w(), o.orientation.x(), o.orientation.y(), o.orientation.z()}},
                    {"radius_m", RenderRadius(heap.models[k])}});
  }
  heap_json["objects"] = objs;
  writer.WriteJson("heap.json", heap_json);
  writer.WriteByImage("scene_camera.json", scene_camera, cfg.views);
  writer.WriteByImage("scene_gt.json", scene_gt, cfg.views);
  writer.WriteByImage("scene_gt_info.json", scene_gt_info, cfg.views);
  // one entry a line, so assembly and people can read it
  std::string coco = "{\"images\": [\n";
  for (size_t i = 0; i < coco_images.size(); ++i) coco += (i ? ",\n" : "") + coco_images[i].dump();
  coco += "\n],\n\"annotations\": [\n";
  for (size_t i = 0; i < coco_annotations.size(); ++i) coco += (i ? ",\n" : "") + coco_annotations[i].dump();
  coco += "\n]}\n";
  writer.Write("coco.json", coco);
  marker["images"] = result.images;
  marker["annotations"] = result.annotations;
  marker["files"] = writer.files();
  SyncFilesystem(scene_dir);
  WriteFileAtomic(scene_dir / kMarker, marker.dump(1) + "\n");
  result.write_s += Seconds(w0, Clock::now());
  return result;
}

// ---------------------------------------------------------------- assembly

// where assembled files go: to disk, or into hashes to compare against disk
class AssemblyOutput {
 public:
  virtual ~AssemblyOutput() = default;
  virtual void Begin(const std::string& rel) = 0;
  virtual void Append(std::string_view bytes) = 0;
  virtual void End() = 0;
};

class DiskOutput : public AssemblyOutput {
 public:
  explicit DiskOutput(fs::path dir) : dir_(std::move(dir)) {}
  void Begin(const std::string& rel) override {
    MakeDirs((dir_ / rel).parent_path());
    stream_ = std::make_unique<AtomicStream>(dir_ / rel);
  }
  void Append(std::string_view bytes) override { stream_->Append(bytes); }
  void End() override {
    stream_->Commit();
    stream_.reset();
  }

 private:
  fs::path dir_;
  std::unique_ptr<AtomicStream> stream_;
};

class HashOutput : public AssemblyOutput {
 public:
  void Begin(const std::string& rel) override {
    rel_ = rel;
    fnv_ = Fnv();
  }
  void Append(std::string_view bytes) override { fnv_.Add(bytes); }
  void End() override { hashes[rel_] = fnv_.Hex(); }
  std::map<std::string, std::string> hashes;

 private:
  std::string rel_;
  Fnv fnv_;
};

struct DatasetInfo {
  json config;
  int heaps = 0, views = 0, test_every = 0;
  uint64_t seed = 0;
};

DatasetInfo ReadDatasetInfo(const fs::path& dir) {
  const fs::path file = dir / "dataset.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw std::runtime_error(dir.string() + ": not a mechsearch dataset (no dataset.json)");
  DatasetInfo info;
  info.config = ReadJson(file);
  try {
    if (info.config.at("format_version").get<int>() != kDatasetFormatVersion) {
      throw std::runtime_error("format version " + info.config.at("format_version").dump() + ", expected " +
                               std::to_string(kDatasetFormatVersion));
    }
    info.heaps = info.config.at("heaps").get<int>();
    info.views = info.config.at("views").get<int>();
    info.test_every = info.config.at("test_every").get<int>();
    info.seed = info.config.at("seed").get<uint64_t>();
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return info;
}

bool InTest(int test_every, int heap) { return test_every > 0 && heap % test_every == test_every - 1; }

// the global files from the scene files, in heap order
AssembleResult Assemble(const fs::path& dir, AssemblyOutput& out, bool force) {
  const DatasetInfo info = ReadDatasetInfo(dir);
  AssembleResult result;
  result.scenes = info.heaps;
  std::vector<json> markers(static_cast<size_t>(info.heaps));
  for (int i = 0; i < info.heaps; ++i) {
    markers[static_cast<size_t>(i)] = ReadMarker(dir, i);
    const json& m = markers[static_cast<size_t>(i)];
    if (m.is_null()) {
      ++result.missing;
      continue;
    }
    ++result.complete;
    if (m.contains("failed")) ++result.failed;
    result.images += m.value("images", 0);
    result.annotations += m.value("annotations", 0);
  }
  if (result.missing > 0 && !force) return result;

  // BOP camera.json: the nominal camera (each image's own is in scene_camera.json)
  const json& cam = info.config.at("camera");
  const double f = 0.5 * (cam.at("focal_min").get<double>() + cam.at("focal_max").get<double>());
  const int w = cam.at("width").get<int>(), h = cam.at("height").get<int>();
  json camera = {{"cx", (w - 1) / 2.0}, {"cy", (h - 1) / 2.0}, {"depth_scale", 1.0}, {"fx", f}, {"fy", f},
                 {"height", h}, {"width", w},
                 {"note", "nominal; every image has its own cam_K in scenes/*/scene_camera.json"}};
  out.Begin("camera.json");
  out.Append(camera.dump(1) + "\n");
  out.End();

  for (const bool test : {false, true}) {
    const std::string split = test ? "test" : "train";
    std::vector<int> scenes;
    for (int i = 0; i < info.heaps; ++i) {
      const json& m = markers[static_cast<size_t>(i)];
      if (!m.is_null() && !m.contains("failed") && m.value("images", 0) > 0 && InTest(info.test_every, i) == test) {
        scenes.push_back(i);
      }
    }
    // splits: the rgb file of every image, relative to the dataset folder
    out.Begin("splits/" + split + ".txt");
    for (int i : scenes) {
      for (int v = 0; v < markers[static_cast<size_t>(i)].value("images", 0); ++v) {
        out.Append(SceneRel(i) + "/rgb/" + Id6(v) + ".png\n");
      }
    }
    out.End();

    // coco: images of every scene, then annotations of every scene (one entry a line)
    json header = {{"description", "mechsearch synthetic heaps, " + split + " split (docs/dataset_format.md)"},
                   {"format_version", kDatasetFormatVersion},
                   {"seed", info.seed},
                   {"split", split}};
    out.Begin("coco/instances_" + split + ".json");
    out.Append("{\"info\": " + header.dump() + ",\n\"licenses\": [],\n");
    out.Append("\"categories\": [{\"id\": 1, \"name\": \"object\", \"supercategory\": \"object\"}],\n");
    for (const char* key : {"images", "annotations"}) {
      out.Append(std::string("\"") + key + "\": [");
      bool first = true;
      for (int i : scenes) {
        const json part = ReadJson(dir / SceneRel(i) / "coco.json");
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
  result.written = true;
  return result;
}

// first key whose value differs between two objects, for error messages
std::string FirstConfigDifference(const json& a, const json& b, const std::string& prefix = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return prefix + key;
      std::string d = FirstConfigDifference(value, b.at(key), prefix + key + ".");
      if (!d.empty()) return d;
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) return prefix + key;
    }
    return "";
  }
  return a == b ? "" : (prefix.empty() ? std::string("value") : prefix.substr(0, prefix.size() - 1));
}

// creates dir and its dataset.json, or checks the one there agrees
void PrepareDatasetDir(const fs::path& dir, const json& config) {
  MakeDirs(dir / "scenes");
  const fs::path file = dir / "dataset.json";
  std::error_code ec;
  if (fs::exists(file, ec)) {
    const json existing = ReadJson(file);
    if (existing != config) {
      throw std::runtime_error(dir.string() + ": holds a dataset with other settings (" + FirstConfigDifference(existing, config) +
                               " differs); choose another folder or the same settings");
    }
    return;
  }
  WriteFileAtomic(file, config.dump(1) + "\n");
}

// ---------------------------------------------------------------- verify

class SceneChecker {
 public:
  SceneChecker(const fs::path& dir, int scene, int views) : dir_(dir), scene_(scene), views_(views),
      rel_(SceneRel(scene)) {}

  std::vector<std::string> problems;
  int images = 0, annotations = 0;

  void Run() {
    const json marker = ReadMarker(dir_, scene_);
    if (marker.is_null()) {
      Problem(rel_, "incomplete or missing (no valid complete.json): rerun with --resume");
      return;
    }
    if (marker.contains("failed")) return;  // an empty scene, counted at render time
    if (marker.value("images", -1) != views_) Problem(rel_ + "/complete.json", "holds " + marker.value("images", json()).dump() + " images, the dataset " + std::to_string(views_));
    // every recorded file present and intact
    for (const auto& [name, rec] : marker.at("files").items()) {
      const fs::path p = dir_ / rel_ / name;
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) {
        Problem(rel_ + "/" + name, "missing");
        continue;
      }
      const std::string bytes = ReadFile(p);
      if (bytes.size() != rec.at("bytes").get<size_t>() || ContentHash(bytes) != rec.at("fnv1a64").get<std::string>()) {
        Problem(rel_ + "/" + name, "content differs from the completion record (corrupt or edited)");
      }
    }
    try {
      CheckImages();
    } catch (const std::exception& e) {
      Problem(rel_, std::string("cannot be checked: ") + e.what());
    }
  }

 private:
  void Problem(const std::string& where, const std::string& what) { problems.push_back(where + ": " + what); }

  cv::Mat Load(const std::string& rel, int type) {
    const fs::path p = dir_ / rel_ / rel;
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
    if (m.empty()) throw std::runtime_error(rel_ + "/" + rel + ": cannot read image");
    if (m.type() != type) throw std::runtime_error(rel_ + "/" + rel + ": unexpected pixel type");
    return m;
  }

  void CheckImages() {
    const fs::path sd = dir_ / rel_;
    const json cams = ReadJson(sd / "scene_camera.json");
    const json gts = ReadJson(sd / "scene_gt.json");
    const json infos = ReadJson(sd / "scene_gt_info.json");
    const json heap = ReadJson(sd / "heap.json");
    const json coco = ReadJson(sd / "coco.json");
    // coco annotations by (image id, gt index)
    std::map<std::pair<int64_t, int>, const json*> anns;
    for (const json& a : coco.at("annotations")) {
      anns[{a.at("image_id").get<int64_t>(), a.at("gt_index").get<int>()}] = &a;
    }
    std::map<int64_t, const json*> coco_images;
    for (const json& im : coco.at("images")) coco_images[im.at("id").get<int64_t>()] = &im;
    const json& objects = heap.at("objects");

    for (int v = 0; v < views_; ++v) {
      const std::string key = std::to_string(v), im = Id6(v);
      const int64_t image_id = CocoImageId(scene_, views_, v);
      ++images;
      if (!cams.contains(key) || !gts.contains(key) || !infos.contains(key)) {
        Problem(rel_, "image " + key + " missing from scene_camera/scene_gt/scene_gt_info");
        continue;
      }
      if (!coco_images.count(image_id)) Problem(rel_ + "/coco.json", "no image entry " + std::to_string(image_id));
      const json& c = cams.at(key);
      const Eigen::Matrix3d K = Matrix3FromJson(c.at("cam_K"));
      const Eigen::Matrix3d r_w2c = Matrix3FromJson(c.at("cam_R_w2c"));
      const Eigen::Vector3d t_w2c = Vector3FromJson(c.at("cam_t_w2c")) / 1000.0;
      const cv::Mat depth_mm = Load("depth/" + im + ".png", CV_16UC1);
      const cv::Mat modal = Load("modal/" + im + ".png", CV_16UC1);
      cv::Mat depth_m;
      try {
        depth_m = ReadNpy(sd / "depth_m" / (im + ".npy"));
      } catch (const std::exception& e) {
        Problem(rel_ + "/depth_m/" + im + ".npy", e.what());
        continue;
      }
      const cv::Mat rgb = Load("rgb/" + im + ".png", CV_8UC3);
      if (depth_m.size() != depth_mm.size() || modal.size() != depth_mm.size() || rgb.size() != depth_mm.size() ||
          depth_mm.cols != c.value("width", 0) || depth_mm.rows != c.value("height", 0)) {
        Problem(rel_ + "/" + im, "image sizes disagree with each other or with scene_camera.json");
        continue;
      }
      CheckDepth(im, depth_mm, depth_m);

      // masks of each ground-truth entry
      const json& gl = gts.at(key);
      const json& il = infos.at(key);
      if (gl.size() != il.size()) Problem(rel_ + "/scene_gt_info.json", "image " + key + ": entry count differs from scene_gt.json");
      std::vector<bool> inst_seen(objects.size() + 1, false);
      for (size_t g = 0; g < gl.size() && g < il.size(); ++g) {
        const int gi = static_cast<int>(g);
        const json& gt = gl[g];
        const json& info = il[g];
        const int inst = gt.at("inst_id").get<int>();
        const std::string mname = MaskName(v, gi);
        if (inst < 1 || inst > static_cast<int>(objects.size())) {
          Problem(rel_ + "/scene_gt.json", "image " + key + " entry " + std::to_string(g) + ": inst_id out of range");
          continue;
        }
        inst_seen[static_cast<size_t>(inst)] = true;
        const cv::Mat visib = Load("mask_visib/" + mname, CV_8UC1);
        const cv::Mat full = Load("mask/" + mname, CV_8UC1);
        const cv::Mat from_modal = modal == inst;
        const int off_modal = cv::countNonZero((visib != 0) != from_modal);
        if (off_modal) Problem(rel_ + "/mask_visib/" + mname, std::to_string(off_modal) + " pixels disagree with modal/" + im + ".png id " + std::to_string(inst));
        const int outside = cv::countNonZero((visib != 0) & (full == 0));
        if (outside) Problem(rel_ + "/mask_visib/" + mname, std::to_string(outside) + " visible pixels outside the amodal mask");
        const int px_visib = cv::countNonZero(visib), px_all = cv::countNonZero(full);
        if (px_visib != info.at("px_count_visib").get<int>() || px_all != info.at("px_count_all").get<int>()) {
          Problem(rel_ + "/scene_gt_info.json", "image " + key + " entry " + std::to_string(g) + ": pixel counts disagree with the masks");
        }
        // coco: the visible mask and the amodal mask, decoded
        auto it = anns.find({image_id, gi});
        if (px_visib > 0 && it == anns.end()) {
          Problem(rel_ + "/coco.json", "no annotation for image " + std::to_string(image_id) + " entry " + std::to_string(g));
        } else if (it != anns.end()) {
          ++annotations;
          CheckCoco(*it->second, visib, full, "mask_visib/" + mname, "mask/" + mname, inst);
        }
        CheckPose(gt, objects.at(static_cast<size_t>(inst - 1)), K, r_w2c, t_w2c, full, depth_m, from_modal, key, gi);
      }
      // every object in the bin has an entry; no mask id without one
      for (size_t k = 0; k < objects.size(); ++k) {
        if (objects[k].at("in_bin").get<bool>() != inst_seen[k + 1]) {
          Problem(rel_ + "/scene_gt.json", "image " + key + ": object " + std::to_string(k + 1) + " in_bin and listed disagree");
        }
      }
      double max_id = 0;
      cv::minMaxLoc(modal, nullptr, &max_id);
      if (max_id > static_cast<double>(objects.size())) Problem(rel_ + "/modal/" + im + ".png", "id " + std::to_string(static_cast<int>(max_id)) + " beyond the heap's objects");
    }
    for (const auto& [key, a] : anns) {
      if (key.first < CocoImageId(scene_, views_, 0) || key.first > CocoImageId(scene_, views_, views_ - 1)) {
        Problem(rel_ + "/coco.json", "annotation " + a->at("id").dump() + " names an image outside its scene");
      }
    }
  }

  // png millimetres against float metres: same holes, within rounding, plausible range
  void CheckDepth(const std::string& im, const cv::Mat& depth_mm, const cv::Mat& depth_m) {
    int holes = 0, off = 0, valid = 0;
    double sum = 0;
    for (int r = 0; r < depth_mm.rows; ++r) {
      const uint16_t* a = depth_mm.ptr<uint16_t>(r);
      const float* b = depth_m.ptr<float>(r);
      for (int c = 0; c < depth_mm.cols; ++c) {
        const double m = static_cast<double>(b[c]);
        if ((a[c] == 0) != (m <= 0.0 || !std::isfinite(m) || m > 65.535)) {
          ++holes;
          continue;
        }
        if (a[c] == 0) continue;
        ++valid;
        sum += m;
        if (std::abs(a[c] * 1e-3 - m) > 0.5e-3 + 1e-6) ++off;
      }
    }
    if (holes) Problem(rel_ + "/depth/" + im + ".png", std::to_string(holes) + " pixels where the PNG and the .npy disagree on no return");
    if (off) Problem(rel_ + "/depth/" + im + ".png", std::to_string(off) + " pixels differ from depth_m/" + im + ".npy by more than 0.5 mm (units?)");
    const double mean = valid ? sum / valid : 0.0;
    if (!valid || mean < 0.1 || mean > 5.0) {
      Problem(rel_ + "/depth_m/" + im + ".npy", "mean depth " + std::to_string(mean) + " m is not a bin 0.7-0.9 m away (units?)");
    }
  }

  void CheckCoco(const json& a, const cv::Mat& visib, const cv::Mat& full, const std::string& visib_rel,
                 const std::string& full_rel, int inst) {
    const std::string where = rel_ + "/coco.json annotation " + a.at("id").dump();
    if (a.at("inst_id").get<int>() != inst) Problem(where, "inst_id disagrees with scene_gt.json");
    for (const bool amodal_mask : {false, true}) {
      const json& seg = a.at(amodal_mask ? "amodal_segmentation" : "segmentation");
      const cv::Mat& mask = amodal_mask ? full : visib;
      Rle rle;
      try {
        rle = RleFromString(seg.at("counts").get<std::string>(), seg.at("size").at(0).get<int>(), seg.at("size").at(1).get<int>());
        const cv::Mat decoded = DecodeRle(rle);
        if (decoded.size() != mask.size()) {
          Problem(where, "RLE size differs from the image");
          continue;
        }
        const int diff = cv::countNonZero(decoded != (mask != 0));
        if (diff) Problem(rel_ + "/" + (amodal_mask ? full_rel : visib_rel), std::to_string(diff) + " pixels disagree with the COCO RLE of annotation " + a.at("id").dump());
      } catch (const std::invalid_argument& e) {
        Problem(where, std::string("bad RLE: ") + e.what());
        continue;
      }
      const int64_t area = RleArea(rle);
      const std::vector<int> box = RleBox(rle);
      const json& jbox = a.at(amodal_mask ? "amodal_bbox" : "bbox");
      if (area != a.at(amodal_mask ? "amodal_area" : "area").get<int64_t>() || jbox != json(box)) {
        Problem(where, std::string(amodal_mask ? "amodal " : "") + "area or bbox disagrees with its RLE");
      }
    }
  }

  // the pose must land on the mask: the amodal mask lies within the projected bounding
  // sphere about the pose, and the visible pixels, deprojected with cam_K and depth, lie
  // within the object's radius of it (the point cloud lands on the geometry)
  void CheckPose(const json& gt, const json& object, const Eigen::Matrix3d& K, const Eigen::Matrix3d& r_w2c,
                 const Eigen::Vector3d& t_w2c, const cv::Mat& full, const cv::Mat& depth_m, const cv::Mat& visib,
                 const std::string& key, int g) {
    const std::string where = rel_ + "/scene_gt.json image " + key + " entry " + std::to_string(g);
    const Eigen::Vector3d t = Vector3FromJson(gt.at("cam_t_m2c")) / 1000.0;
    const Eigen::Matrix3d r = Matrix3FromJson(gt.at("cam_R_m2c"));
    // extrinsics and the world pose agree
    const Eigen::Vector3d world = Vector3FromJson(object.at("position_m"));
    if ((r_w2c * world + t_w2c - t).norm() > 1e-6) Problem(where, "cam_t_m2c disagrees with cam_R_w2c, cam_t_w2c and heap.json");
    const auto& q = object.at("quaternion_wxyz");
    const Eigen::Quaterniond qw(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(), q.at(3).get<double>());
    if ((r_w2c * qw.toRotationMatrix() - r).norm() > 1e-6) Problem(where, "cam_R_m2c disagrees with cam_R_w2c and heap.json");
    if (std::abs(r.determinant() - 1.0) > 1e-6) Problem(where, "cam_R_m2c is not a rotation");

    if (t.z() <= 0) return;
    const Eigen::Vector3d p = K * t;
    const double u = p.x() / p.z(), v = p.y() / p.z();
    // every amodal pixel lies within the image of the object's bounding sphere about the
    // projected centre (true for objects cut by the border too); 1.3 covers off-axis stretch
    const double radius_m = object.at("radius_m").get<double>();
    const double limit = 1.3 * K(0, 0) * radius_m / std::max(t.z() - radius_m, 1e-3) + 2.0;
    double reach2 = -1;
    for (int row = 0; row < full.rows; ++row) {
      const unsigned char* mrow = full.ptr<unsigned char>(row);
      for (int col = 0; col < full.cols; ++col) {
        if (mrow[col]) reach2 = std::max(reach2, (col - u) * (col - u) + (row - v) * (row - v));
      }
    }
    if (reach2 > limit * limit) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "amodal mask reaches %.0f px from the pose's projection (%.1f, %.1f), more than the object's radius allows (%.0f px)",
                    std::sqrt(reach2), u, v, limit);
      Problem(where, buf);
    }
    // the point cloud of the visible pixels lands on the object
    const double radius = object.at("radius_m").get<double>() + 0.003;
    int far = 0, total = 0;
    for (int row = 0; row < visib.rows; ++row) {
      const unsigned char* mrow = visib.ptr<unsigned char>(row);
      const float* drow = depth_m.ptr<float>(row);
      for (int col = 0; col < visib.cols; ++col) {
        if (!mrow[col] || drow[col] <= 0) continue;
        const double z = static_cast<double>(drow[col]);
        const Eigen::Vector3d pt((col - K(0, 2)) * z / K(0, 0), (row - K(1, 2)) * z / K(1, 1), z);
        ++total;
        if ((pt - t).norm() > radius) ++far;
      }
    }
    if (total > 0 && far > total / 100) {
      Problem(where, std::to_string(far) + " of " + std::to_string(total) + " visible pixels deproject farther than the object's radius from its pose");
    }
  }

  const fs::path& dir_;
  int scene_, views_;
  std::string rel_;
};

}  // namespace

// ---------------------------------------------------------------- public

Camera SampleView(const ViewRanges& v, Rng& rng) {
  Camera cam;
  cam.width = v.width;
  cam.height = v.height;
  cam.fx = cam.fy = rng.Uniform(v.focal_min, v.focal_max);
  cam.cx = (v.width - 1) / 2.0 + rng.Uniform(-v.principal_offset, v.principal_offset);
  cam.cy = (v.height - 1) / 2.0 + rng.Uniform(-v.principal_offset, v.principal_offset);
  const Eigen::Vector3d target(rng.Uniform(-v.target_range, v.target_range), rng.Uniform(-v.target_range, v.target_range), 0.0);
  const double height = rng.Uniform(v.height_min, v.height_max);
  const double tilt = rng.Uniform(0.0, v.max_tilt_deg) * std::numbers::pi / 180.0;
  const double azimuth = rng.Uniform(0.0, 2.0 * std::numbers::pi);
  const double rotation = rng.Uniform(-v.max_rotation_deg, v.max_rotation_deg) * std::numbers::pi / 180.0;
  // eye `height` above the floor, tilted toward `azimuth`; image "up" turned by `rotation`
  const Eigen::Vector3d eye = target + Eigen::Vector3d(height * std::tan(tilt) * std::cos(azimuth),
                                                       height * std::tan(tilt) * std::sin(azimuth), height);
  cam.world_from_camera = LookAt(eye, target, {-std::sin(rotation), std::cos(rotation), 0.0});
  return cam;
}

uint64_t DatasetHeapSeed(uint64_t seed, int heap) { return DeriveSeed(seed, static_cast<uint64_t>(heap)); }
uint64_t DatasetViewSeed(uint64_t heap_seed) { return DeriveSeed(heap_seed, 1); }
bool IsTestHeap(const DatasetConfig& config, int heap) { return InTest(config.test_every, heap); }

json DatasetConfigToJson(const DatasetConfig& c, const ObjectSet& objects) {
  // the object set by content, not by path: copies of a set give the same dataset
  std::string names;
  for (const ObjectSummary& s : objects.summaries()) names += s.name + "\n";
  const ViewRanges& v = c.camera;
  const HeapConfig& h = c.heap;
  return {{"format_version", kDatasetFormatVersion},
          {"generator", "mechsearch dataset"},
          {"heaps", c.heaps},
          {"views", c.views},
          {"min_objects", c.min_objects},
          {"max_objects", c.max_objects},
          {"seed", c.seed},
          {"test_every", c.test_every},
          {"object_set", {{"count", objects.size()}, {"names_fnv1a64", ContentHash(names)}}},
          {"camera", {{"width", v.width}, {"height", v.height}, {"focal_min", v.focal_min}, {"focal_max", v.focal_max},
                      {"principal_offset", v.principal_offset}, {"target_range", v.target_range},
                      {"height_min", v.height_min}, {"height_max", v.height_max}, {"max_tilt_deg", v.max_tilt_deg},
                      {"max_rotation_deg", v.max_rotation_deg}}},
          {"heap", {{"drop_height", h.drop_height}, {"center_range", h.center_range}, {"offset_range", h.offset_range},
                    {"rest_linear", h.rest_linear}, {"rest_angular", h.rest_angular}, {"max_settle_time", h.max_settle_time},
                    {"timestep", h.physics.timestep}, {"friction", h.physics.friction}, {"max_attempts", h.max_attempts}}}};
}

DatasetRunStats RenderDataset(const ObjectSet& objects, const DatasetConfig& config_in, const fs::path& dir,
                              const DatasetRunOptions& options) {
  const auto t0 = Clock::now();
  DatasetConfig config = config_in;
  if (config.heaps < 0 || config.views < 1) throw std::invalid_argument("dataset: heaps must be >= 0 and views >= 1");
  if (config.min_objects < 1 || config.min_objects > config.max_objects ||
      static_cast<size_t>(config.max_objects) > objects.size()) {
    throw std::invalid_argument("dataset: objects per heap must satisfy 1 <= min <= max <= " + std::to_string(objects.size()));
  }
  if (options.shard_count < 1 || options.shard_index < 0 || options.shard_index >= options.shard_count) {
    throw std::invalid_argument("dataset: shard must be i/n with 0 <= i < n");
  }
  // the generator's camera (target choice) sets the offscreen buffer: make it the views' size
  config.heap.camera.width = config.camera.width;
  config.heap.camera.height = config.camera.height;
  config.heap.camera.cx = (config.camera.width - 1) / 2.0;
  config.heap.camera.cy = (config.camera.height - 1) / 2.0;
  PrepareDatasetDir(dir, DatasetConfigToJson(config, objects));

  // this shard's heaps still to do
  DatasetRunStats stats;
  std::vector<int> todo;
  for (int i = options.shard_index; i < config.heaps; i += options.shard_count) {
    ++stats.heaps_in_shard;
    if (options.resume && !ReadMarker(dir, i).is_null()) {
      ++stats.heaps_skipped;
    } else {
      todo.push_back(i);
    }
  }

  // workers: each owns a renderer (one GL context per thread) and its generators
  std::vector<SceneResult> results(todo.size());
  std::atomic<size_t> next{0};
  std::atomic<int> heaps_done{0}, images_done{0}, running{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::string error;
  auto work = [&] {
    try {
      Renderer renderer;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stats.renderer.empty()) stats.renderer = renderer.context().renderer() + " (" + renderer.context().platform() + ")";
      }
      GeneratorPool pool(objects, config.heap);
      for (size_t t = next++; t < todo.size() && !stop; t = next++) {
        results[t] = RenderScene(config, dir, todo[t], pool, renderer);
        images_done += results[t].images;
        ++heaps_done;
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (error.empty()) error = e.what();
      stop = true;
    }
    --running;
  };
  const int workers = std::max(1, std::min<int>(options.jobs, static_cast<int>(todo.size())));
  std::vector<std::thread> threads;
  running = todo.empty() ? 0 : workers;
  for (int w = 0; w < workers && !todo.empty(); ++w) threads.emplace_back(work);
  auto report = [&] {
    if (options.progress) {
      options.progress({heaps_done.load(), static_cast<int>(todo.size()), images_done.load(), Seconds(t0, Clock::now())});
    }
  };
  while (running.load() > 0) {
    report();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (std::thread& th : threads) th.join();
  if (!error.empty()) throw std::runtime_error(error);
  report();

  for (const SceneResult& r : results) {
    stats.heaps_rendered += !r.failed;
    stats.heaps_failed += r.failed;
    stats.images += r.images;
    stats.annotations += r.annotations;
    stats.generate_s += r.generate_s;
    stats.render_s += r.render_s;
    stats.write_s += r.write_s;
    stats.notes.insert(stats.notes.end(), r.notes.begin(), r.notes.end());
  }
  // the global files, once every shard's scenes are in
  DiskOutput out(dir);
  const AssembleResult a = Assemble(dir, out, false);
  stats.assembled = a.written;
  stats.scenes_missing = a.missing;
  stats.wall_s = Seconds(t0, Clock::now());
  stats.peak_rss_kb = PeakRssKb();
  return stats;
}

AssembleResult AssembleDataset(const fs::path& dir) {
  DiskOutput out(dir);
  return Assemble(dir, out, false);
}

AssembleResult MergeDatasets(const std::vector<fs::path>& sources, const fs::path& out) {
  if (sources.empty()) throw std::invalid_argument("merge: no source folders");
  std::vector<DatasetInfo> infos;
  for (const fs::path& s : sources) infos.push_back(ReadDatasetInfo(s));
  for (size_t i = 1; i < infos.size(); ++i) {
    if (infos[i].config != infos[0].config) {
      throw std::runtime_error(sources[i].string() + ": dataset settings differ from " + sources[0].string() + " (" +
                               FirstConfigDifference(infos[0].config, infos[i].config) + ")");
    }
  }
  PrepareDatasetDir(out, infos[0].config);
  std::error_code ec;
  for (size_t s = 0; s < sources.size(); ++s) {
    if (fs::equivalent(sources[s], out, ec)) continue;
    for (int i = 0; i < infos[s].heaps; ++i) {
      const json src = ReadMarker(sources[s], i);
      if (src.is_null()) continue;
      const json have = ReadMarker(out, i);
      if (!have.is_null()) {
        if (have != src) {
          throw std::runtime_error(SceneRel(i) + ": differs between " + sources[s].string() + " and " + out.string() +
                                   " (other renderer or settings?)");
        }
        continue;
      }
      // copy every recorded file, then the marker last
      const fs::path from = sources[s] / SceneRel(i), to = out / SceneRel(i);
      fs::remove_all(to, ec);
      for (const char* sub : kImageFolders) MakeDirs(to / sub);
      for (const auto& [name, rec] : src.at("files").items()) {
        const std::string bytes = ReadFile(from / name);
        if (ContentHash(bytes) != rec.at("fnv1a64").get<std::string>()) {
          throw std::runtime_error((from / name).string() + ": content differs from its completion record; not merged");
        }
        WriteNoSync(to / name, bytes);
      }
      SyncFilesystem(to);
      WriteFileAtomic(to / kMarker, ReadFile(from / kMarker));
    }
  }
  return AssembleDataset(out);
}

VerifyReport VerifyDataset(const fs::path& dir, int jobs) {
  VerifyReport report;
  DatasetInfo info;
  try {
    info = ReadDatasetInfo(dir);
  } catch (const std::exception& e) {
    report.problems.push_back(e.what());
    return report;
  }
  report.scenes = info.heaps;

  // scenes in parallel, problems reported in scene order
  std::vector<std::vector<std::string>> problems(static_cast<size_t>(info.heaps));
  std::atomic<int> next{0}, images{0}, annotations{0};
  auto work = [&] {
    for (int i = next++; i < info.heaps; i = next++) {
      SceneChecker checker(dir, i, info.views);
      try {
        checker.Run();
      } catch (const std::exception& e) {
        checker.problems.push_back(SceneRel(i) + ": " + e.what());
      }
      problems[static_cast<size_t>(i)] = std::move(checker.problems);
      images += checker.images;
      annotations += checker.annotations;
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < std::max(1, jobs); ++w) threads.emplace_back(work);
  for (std::thread& t : threads) t.join();
  for (auto& p : problems) report.problems.insert(report.problems.end(), p.begin(), p.end());
  report.images = images;
  report.annotations = annotations;

  // the global files must be exactly what the scene files assemble to
  HashOutput expected;
  AssembleResult a;
  try {
    a = Assemble(dir, expected, true);
  } catch (const std::exception& e) {
    report.problems.push_back(std::string("global files cannot be assembled: ") + e.what());
    return report;
  }
  for (const auto& [rel, hash] : expected.hashes) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / rel, ec)) {
      report.problems.push_back(rel + ": missing (run `mechsearch dataset merge " + dir.string() + "` once every scene is complete)");
    } else if (HashFile(dir / rel) != hash) {
      report.problems.push_back(rel + ": does not match the scene files (stale or edited; `mechsearch dataset merge " + dir.string() + "` rebuilds it)");
    }
  }
  return report;
}

// ---------------------------------------------------------------- coco rle

Rle EncodeRle(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  Rle rle;
  rle.height = mask.rows;
  rle.width = mask.cols;
  if (mask.empty()) return rle;
  // column-major order: scan the transpose row by row
  cv::Mat t;
  cv::transpose(mask, t);
  bool prev = false;
  uint32_t run = 0;
  for (int r = 0; r < t.rows; ++r) {
    const unsigned char* row = t.ptr<unsigned char>(r);
    for (int c = 0; c < t.cols; ++c) {
      const bool on = row[c] != 0;
      if (on != prev) {
        rle.counts.push_back(run);
        run = 0;
        prev = on;
      }
      ++run;
    }
  }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat DecodeRle(const Rle& rle) {
  uint64_t total = 0;
  for (uint32_t c : rle.counts) total += c;
  if (rle.height < 0 || rle.width < 0 || total != static_cast<uint64_t>(rle.height) * static_cast<uint64_t>(rle.width)) {
    throw std::invalid_argument("RLE counts sum to " + std::to_string(total) + ", not " + std::to_string(rle.height) + " x " +
                                std::to_string(rle.width));
  }
  cv::Mat t(rle.width, rle.height, CV_8UC1);
  unsigned char* p = t.data;
  bool on = false;
  for (uint32_t c : rle.counts) {
    std::memset(p, on ? 255 : 0, c);
    p += c;
    on = !on;
  }
  cv::Mat out;
  cv::transpose(t, out);
  return out;
}

std::string RleToString(const Rle& rle) {
  std::string s;
  for (size_t i = 0; i < rle.counts.size(); ++i) {
    int64_t x = rle.counts[i];
    if (i > 2) x -= static_cast<int64_t>(rle.counts[i - 2]);
    bool more = true;
    while (more) {
      int64_t c = x & 0x1f;
      x >>= 5;  // arithmetic shift: negative deltas end at -1
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

Rle RleFromString(const std::string& s, int height, int width) {
  Rle rle;
  rle.height = height;
  rle.width = width;
  size_t p = 0;
  while (p < s.size()) {
    int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= s.size()) throw std::invalid_argument("RLE string ends inside a number");
      const int c = static_cast<unsigned char>(s[p]) - 48;
      if (c < 0 || c > 63 || k > 12) throw std::invalid_argument("RLE string has a bad character at " + std::to_string(p));
      x |= static_cast<int64_t>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= static_cast<int64_t>(~uint64_t{0} << (5 * k));
    }
    if (rle.counts.size() > 2) x += static_cast<int64_t>(rle.counts[rle.counts.size() - 2]);
    if (x < 0 || x > static_cast<int64_t>(UINT32_MAX)) throw std::invalid_argument("RLE count out of range");
    rle.counts.push_back(static_cast<uint32_t>(x));
  }
  return rle;
}

int64_t RleArea(const Rle& rle) {
  int64_t area = 0;
  for (size_t i = 1; i < rle.counts.size(); i += 2) area += rle.counts[i];
  return area;
}

std::vector<int> RleBox(const Rle& rle) {
  const int64_t h = rle.height;
  if (h <= 0) return {0, 0, 0, 0};
  int64_t pos = 0, cmin = INT64_MAX, cmax = -1, rmin = INT64_MAX, rmax = -1;
  for (size_t i = 0; i < rle.counts.size(); ++i) {
    const int64_t n = rle.counts[i];
    if (i % 2 == 1 && n > 0) {
      // a run of ones from pos to pos + n - 1, down the columns
      const int64_t c0 = pos / h, r0 = pos % h, e = pos + n - 1, c1 = e / h, r1 = e % h;
      cmin = std::min(cmin, c0);
      cmax = std::max(cmax, c1);
      if (c0 == c1) {
        rmin = std::min(rmin, r0);
        rmax = std::max(rmax, r1);
      } else {
        rmin = 0;
        rmax = h - 1;
      }
    }
    pos += n;
  }
  if (cmax < 0) return {0, 0, 0, 0};
  return {static_cast<int>(cmin), static_cast<int>(rmin), static_cast<int>(cmax - cmin + 1), static_cast<int>(rmax - rmin + 1)};
}

}  // namespace mechsearch
