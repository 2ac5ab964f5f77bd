// Rendering a dataset: random views of each generated heap, the images and annotations of
// each scene, and the worker threads of a run (one GL context each).
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dataset_internal.h"
#include "mechsearch/base/folder_lock.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

long PeakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// PNG bytes (3-channel input is RGB)
std::string PngBytes(const cv::Mat& image) {
  cv::Mat out = image;
  if (image.channels() == 3) cv::cvtColor(image, out, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", out, bytes)) throw std::runtime_error("PNG encoding failed");
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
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
  GeneratorPool(const ObjectSet& objects, const HeapConfig& config)
      : objects_(objects), config_(config) {}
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

// the heap's own draws: object count first, then every camera
struct SceneDraws {
  int num_objects = 0;
  std::vector<Camera> cameras;
};

SceneDraws DrawObjectCountAndCameras(const DatasetConfig& cfg, uint64_t heap_seed) {
  SceneDraws draws;
  Rng rng(DatasetViewSeed(heap_seed));
  draws.num_objects =
      cfg.min_objects +
      static_cast<int>(rng.Index(static_cast<uint64_t>(cfg.max_objects - cfg.min_objects + 1)));
  for (int v = 0; v < cfg.views; ++v) draws.cameras.push_back(SampleView(cfg.camera, rng));
  return draws;
}

// a torn folder from an earlier run is redone from scratch
void ClearSceneFolder(const fs::path& scene_dir) {
  std::error_code ec;
  fs::remove_all(scene_dir, ec);
  if (ec) throw std::runtime_error(scene_dir.string() + ": cannot clear: " + ec.message());
  for (const char* sub : dataset::kImageFolders) dataset::MakeDirs(scene_dir / sub);
}

// the marker of a scene whose physics failed every attempt: an empty scene, counted
void WriteFailedScene(const fs::path& scene_dir, int scene_id, const char* what, json& marker,
                      SceneResult& result) {
  result.failed = true;
  result.notes.push_back("scene " + dataset::Id6(scene_id) + ": " + what);
  marker["failed"] = what;
  marker["images"] = 0;
  marker["annotations"] = 0;
  marker["files"] = json::object();
  dataset::SyncFilesystem(scene_dir);
  WriteFileAtomic(scene_dir / dataset::kMarker, marker.dump(1) + "\n");
}

// the annotations of a scene, filled view by view
struct SceneAnnotations {
  json scene_camera = json::object(), scene_gt = json::object(), scene_gt_info = json::object();
  json coco_images = json::array(), coco_annotations = json::array();
};

// the image files of one view
void WriteViewImages(dataset::SceneWriter& writer, const std::string& im, const Frame& frame) {
  writer.Write("rgb/" + im + ".png", PngBytes(frame.rgb));
  writer.Write("depth/" + im + ".png", PngBytes(DepthToMillimetres(frame.depth)));
  writer.Write("depth_m/" + im + ".npy", NpyBytes(frame.depth));
  writer.Write("modal/" + im + ".png", PngBytes(frame.modal));
}

// one ground-truth entry per object in the bin, in object order: its masks, its BOP
// entries and, when any of it is visible, its COCO annotation
void AnnotateObjects(const HeapScene& heap, int v, int64_t image_id, const Frame& frame,
                     const std::vector<cv::Mat>& amodal,
                     const dataset::CameraExtrinsics& extrinsics, dataset::SceneWriter& writer,
                     SceneAnnotations& annotations, SceneResult& result) {
  const std::vector<HeapObject>& objects = heap.heap.objects;
  json gts = json::array(), infos = json::array();
  const cv::Mat valid_depth = frame.depth > 0;
  int gt = 0;
  for (size_t k = 0; k < objects.size(); ++k) {
    const HeapObject& o = objects[k];
    if (!o.in_bin) continue;
    const int inst = static_cast<int>(k) + 1;
    const cv::Mat& full = amodal[k];
    const dataset::ObjectMasks masks = dataset::MeasureMasks(frame.modal, inst, full, valid_depth);
    writer.Write("mask/" + dataset::MaskName(v, gt), PngBytes(full));
    writer.Write("mask_visib/" + dataset::MaskName(v, gt), PngBytes(masks.visib));

    gts.push_back(dataset::BopGtEntry(o, inst, extrinsics));
    infos.push_back(dataset::BopGtInfoEntry(masks));
    if (masks.px_visib > 0) {
      annotations.coco_annotations.push_back(
          dataset::CocoAnnotationEntry(image_id, gt, inst, o, heap.models[k].family, masks));
      ++result.annotations;
    }
    ++gt;
  }
  annotations.scene_gt[std::to_string(v)] = gts;
  annotations.scene_gt_info[std::to_string(v)] = infos;
}

// renders view v and writes its images, masks and annotations
void RenderView(const DatasetConfig& cfg, int scene_id, int v, const Camera& cam, HeapScene& heap,
                Renderer& renderer, dataset::SceneWriter& writer, SceneAnnotations& annotations,
                SceneResult& result) {
  World& world = *heap.world;
  auto r0 = Clock::now();
  Frame frame =
      renderer.Render(world.model(), world.data(), cam, kRenderDepth | kRenderModal | kRenderRgb);
  std::vector<cv::Mat> amodal = renderer.RenderAmodal(world.model(), world.data(), cam);
  auto r1 = Clock::now();
  result.render_s += Seconds(r0, r1);

  // images
  const std::string im = dataset::Id6(v);
  WriteViewImages(writer, im, frame);

  // camera: intrinsics and world-to-camera (mm)
  const dataset::CameraExtrinsics extrinsics = dataset::WorldToCamera(cam);
  annotations.scene_camera[std::to_string(v)] = dataset::BopCameraEntry(cam, extrinsics);
  const int64_t image_id = dataset::CocoImageId(scene_id, cfg.views, v);
  annotations.coco_images.push_back(
      dataset::CocoImageEntry(image_id, dataset::SceneRel(scene_id), im, cam, scene_id, v));

  AnnotateObjects(heap, v, image_id, frame, amodal, extrinsics, writer, annotations, result);
  ++result.images;
  result.write_s += Seconds(r1, Clock::now());
}

// per-scene annotations, then the marker once everything is on disk
void WriteSceneFiles(const DatasetConfig& cfg, const fs::path& scene_dir, int scene_id,
                     uint64_t heap_seed, const HeapScene& heap, const SceneAnnotations& annotations,
                     dataset::SceneWriter& writer, json& marker, const SceneResult& result) {
  writer.WriteJson("heap.json", dataset::HeapJson(scene_id, heap_seed, heap));
  writer.WriteByImage("scene_camera.json", annotations.scene_camera, cfg.views);
  writer.WriteByImage("scene_gt.json", annotations.scene_gt, cfg.views);
  writer.WriteByImage("scene_gt_info.json", annotations.scene_gt_info, cfg.views);
  writer.Write("coco.json",
               dataset::SceneCocoText(annotations.coco_images, annotations.coco_annotations));
  marker["images"] = result.images;
  marker["annotations"] = result.annotations;
  marker["files"] = writer.files();
  dataset::SyncFilesystem(scene_dir);
  WriteFileAtomic(scene_dir / dataset::kMarker, marker.dump(1) + "\n");
}

SceneResult RenderScene(const DatasetConfig& cfg, const fs::path& dir, int scene_id,
                        GeneratorPool& pool, Renderer& renderer) {
  SceneResult result;
  const auto t0 = Clock::now();
  const uint64_t heap_seed = DatasetHeapSeed(cfg.seed, scene_id);
  const SceneDraws draws = DrawObjectCountAndCameras(cfg, heap_seed);

  const fs::path scene_dir = dir / dataset::SceneRel(scene_id);
  ClearSceneFolder(scene_dir);
  json marker = {{"format_version", kDatasetFormatVersion},
                 {"scene_id", scene_id},
                 {"heap_seed", heap_seed},
                 {"num_objects", draws.num_objects}};

  // drop and settle the heap
  HeapScene heap;
  try {
    heap = pool.Get(draws.num_objects).Generate(heap_seed, renderer);
  } catch (const std::runtime_error& e) {
    WriteFailedScene(scene_dir, scene_id, e.what(), marker, result);
    result.generate_s = Seconds(t0, Clock::now());
    return result;
  }
  for (const std::string& n : heap.heap.notes)
    result.notes.push_back("scene " + dataset::Id6(scene_id) + ": " + n);
  const auto t1 = Clock::now();
  result.generate_s = Seconds(t0, t1);

  // every view, then the scene's files
  dataset::SceneWriter writer(scene_dir);
  SceneAnnotations annotations;
  for (int v = 0; v < cfg.views; ++v) {
    RenderView(cfg, scene_id, v, draws.cameras[static_cast<size_t>(v)], heap, renderer, writer,
               annotations, result);
  }
  const auto w0 = Clock::now();
  WriteSceneFiles(cfg, scene_dir, scene_id, heap_seed, heap, annotations, writer, marker, result);
  result.write_s += Seconds(w0, Clock::now());
  return result;
}

// ---------------------------------------------------------------- a run

// checks the settings; the generator's camera (target choice) sets the offscreen buffer:
// make it the views' size
DatasetConfig CheckedRunConfig(const ObjectSet& objects, const DatasetConfig& config_in,
                               const DatasetRunOptions& options) {
  DatasetConfig config = config_in;
  if (config.heaps < 0 || config.views < 1)
    throw std::invalid_argument("dataset: heaps must be >= 0 and views >= 1");
  if (config.min_objects < 1 || config.min_objects > config.max_objects ||
      static_cast<size_t>(config.max_objects) > objects.size()) {
    throw std::invalid_argument("dataset: objects per heap must satisfy 1 <= min <= max <= " +
                                std::to_string(objects.size()));
  }
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count) {
    throw std::invalid_argument("dataset: shard must be i/n with 0 <= i < n");
  }
  config.heap.camera.width = config.camera.width;
  config.heap.camera.height = config.camera.height;
  config.heap.camera.cx = (config.camera.width - 1) / 2.0;
  config.heap.camera.cy = (config.camera.height - 1) / 2.0;
  return config;
}

// this shard's heaps still to do (--resume skips those with a marker)
std::vector<int> HeapsToDo(const DatasetConfig& config, const fs::path& dir,
                           const DatasetRunOptions& options, DatasetRunStats& stats) {
  std::vector<int> todo;
  for (int i = options.shard_index; i < config.heaps; i += options.shard_count) {
    ++stats.heaps_in_shard;
    if (options.resume && !dataset::ReadMarker(dir, i).is_null()) {
      ++stats.heaps_skipped;
    } else {
      todo.push_back(i);
    }
  }
  return todo;
}

// renders the scenes of todo on options.jobs workers, each owning a renderer (one GL
// context per thread) and its generators; reports progress from the calling thread
std::vector<SceneResult> RenderScenes(const ObjectSet& objects, const DatasetConfig& config,
                                      const fs::path& dir, const std::vector<int>& todo,
                                      const DatasetRunOptions& options, Clock::time_point t0,
                                      DatasetRunStats& stats) {
  std::vector<SceneResult> results(todo.size());
  std::atomic<int> heaps_done{0}, images_done{0};
  std::mutex mutex;
  // each worker: a renderer, the generators, the renderer's name recorded once
  struct Worker {
    Renderer renderer;
    GeneratorPool generators;
    Worker(const ObjectSet& o, const HeapConfig& c) : generators(o, c) {}
  };
  auto make_worker = [&](int) {
    auto w = std::make_unique<Worker>(objects, config.heap);
    std::lock_guard<std::mutex> lock(mutex);
    if (stats.renderer.empty())
      stats.renderer =
          w->renderer.context().renderer() + " (" + w->renderer.context().platform() + ")";
    return w;
  };
  auto report = [&] {
    if (options.progress) {
      options.progress({heaps_done.load(), static_cast<int>(todo.size()), images_done.load(),
                        Seconds(t0, Clock::now())});
    }
  };
  WorkerPoolOptions pool;
  pool.workers = std::max(1, std::min<int>(options.jobs, static_cast<int>(todo.size())));
  pool.progress = [&](int, int) { report(); };
  pool.progress_period_s = 0.2;
  ParallelFor(static_cast<int>(todo.size()), pool, make_worker,
              [&](std::unique_ptr<Worker>& w, int i) {
                const size_t t = static_cast<size_t>(i);
                results[t] = RenderScene(config, dir, todo[t], w->generators, w->renderer);
                images_done += results[t].images;
                ++heaps_done;
              });
  report();
  return results;
}

// the scenes' counts and costs, in heap order
void AddSceneResults(const std::vector<SceneResult>& results, DatasetRunStats& stats) {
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
}

}  // namespace

// ---------------------------------------------------------------- public

Camera SampleView(const ViewRanges& v, Rng& rng) {
  Camera cam;
  cam.width = v.width;
  cam.height = v.height;
  cam.fx = cam.fy = rng.Uniform(v.focal_min, v.focal_max);
  cam.cx = (v.width - 1) / 2.0 + rng.Uniform(-v.principal_offset, v.principal_offset);
  cam.cy = (v.height - 1) / 2.0 + rng.Uniform(-v.principal_offset, v.principal_offset);
  const Eigen::Vector3d target(rng.Uniform(-v.target_range, v.target_range),
                               rng.Uniform(-v.target_range, v.target_range), 0.0);
  const double height = rng.Uniform(v.height_min, v.height_max);
  const double tilt = rng.Uniform(0.0, v.max_tilt_deg) * std::numbers::pi / 180.0;
  const double azimuth = rng.Uniform(0.0, 2.0 * std::numbers::pi);
  const double rotation =
      rng.Uniform(-v.max_rotation_deg, v.max_rotation_deg) * std::numbers::pi / 180.0;
  // eye `height` above the floor, tilted toward `azimuth`; image "up" turned by `rotation`
  const Eigen::Vector3d eye =
      target + Eigen::Vector3d(height * std::tan(tilt) * std::cos(azimuth),
                               height * std::tan(tilt) * std::sin(azimuth), height);
  cam.world_from_camera = LookAt(eye, target, {-std::sin(rotation), std::cos(rotation), 0.0});
  return cam;
}

uint64_t DatasetHeapSeed(uint64_t seed, int heap) {
  return DeriveSeed(seed, static_cast<uint64_t>(heap));
}
uint64_t DatasetViewSeed(uint64_t heap_seed) { return DeriveSeed(heap_seed, 1); }

DatasetRunStats RenderDataset(const ObjectSet& objects, const DatasetConfig& config_in,
                              const fs::path& dir, const DatasetRunOptions& options) {
  const auto t0 = Clock::now();
  const DatasetConfig config = CheckedRunConfig(objects, config_in, options);
  // one writer for the dataset folder, for the whole run
  const FolderLock writer = FolderLock::Acquire(dir, "dataset generate");
  dataset::PrepareDatasetDir(dir, DatasetConfigToJson(config, objects));

  DatasetRunStats stats;
  const std::vector<int> todo = HeapsToDo(config, dir, options, stats);
  AddSceneResults(RenderScenes(objects, config, dir, todo, options, t0, stats), stats);

  // the global files, once every shard's scenes are in
  dataset::DiskOutput out(dir);
  const AssembleResult a = dataset::Assemble(dir, out, false);
  stats.assembled = a.written;
  stats.scenes_missing = a.missing;
  stats.wall_s = Seconds(t0, Clock::now());
  stats.peak_rss_kb = PeakRssKb();
  return stats;
}

nlohmann::json DatasetRunStatsJson(const DatasetConfig& config, const DatasetRunOptions& options,
                                   const DatasetRunStats& s) {
  const double rate = s.wall_s > 0 ? s.images / s.wall_s : 0.0;
  return {
      {"heaps", config.heaps},
      {"views", config.views},
      {"shard", std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count)},
      {"jobs", options.jobs},
      {"heaps_in_shard", s.heaps_in_shard},
      {"heaps_rendered", s.heaps_rendered},
      {"heaps_skipped", s.heaps_skipped},
      {"heaps_failed", s.heaps_failed},
      {"images", s.images},
      {"annotations", s.annotations},
      {"wall_s", s.wall_s},
      {"images_per_s", rate},
      {"generate_s", s.generate_s},
      {"render_s", s.render_s},
      {"write_s", s.write_s},
      {"peak_rss_kb", s.peak_rss_kb},
      {"global_files_written", s.assembled},
      {"scenes_missing", s.scenes_missing},
      {"notes", s.notes}};
}

}  // namespace mechsearch
