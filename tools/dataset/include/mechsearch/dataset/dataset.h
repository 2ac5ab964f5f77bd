// Synthetic RGB-D datasets of settled heaps (WISDOM-Sim style): BOP-style scene folders
// with depth, colour and masks, COCO instance annotations, splits and a verifier.
// docs/dataset_format.md describes every file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "mechsearch/base/random.h"
#include "mechsearch/base/version.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/camera.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

// bumped whenever a file of the format changes meaning
inline constexpr int kDatasetFormatVersion = 1;

// ranges of the random cameras; defaults follow the authors' dataset generator
// (sd-maskrcnn: f 535-560 px, optical centre +-2.5 px, look-at point within +-5 cm of the
// bin centre, 0.7-0.9 m away, up to 10 degrees off vertical, any image rotation).
struct ViewRanges {
  int width = 512;
  int height = 384;
  double focal_min = 535.0;  // px; fx = fy (MuJoCo renders square pixels)
  double focal_max = 560.0;
  double principal_offset = 2.5;  // px: cx, cy within +-offset of the image centre
  double target_range = 0.05;     // m: look-at point within +-range of the bin centre in x, y
  double height_min = 0.7;        // m: camera above the bin floor
  double height_max = 0.9;
  double max_tilt_deg = 10.0;       // optical axis up to this far from straight down
  double max_rotation_deg = 180.0;  // image rotation about the optical axis within +-
};
MECHSEARCH_DECLARE_JSON(ViewRanges);

// one random camera from the ranges
Camera SampleView(const ViewRanges& ranges, Rng& rng);

// everything that decides the bytes of a dataset (written to DIR/dataset.json)
struct DatasetConfig {
  int heaps = 10;
  int views = 5;        // images per heap
  int min_objects = 8;  // objects per heap, uniform in [min, max]
  int max_objects = 12;
  uint64_t seed = 0;
  int test_every = 10;  // heap i is a test heap when i % test_every == test_every - 1 (0: none)
  ViewRanges camera;
  HeapConfig heap;  // drop protocol; num_objects is drawn per heap
  std::string code_version =
      CodeVersion();  // recorded in dataset.json: a dataset never mixes code versions
};

// the seed of heap i, and the seed of its own draws (object count, cameras)
uint64_t DatasetHeapSeed(uint64_t seed, int heap);
uint64_t DatasetViewSeed(uint64_t heap_seed);

// dataset.json: the config, the object set's identity and the format version
nlohmann::json DatasetConfigToJson(const DatasetConfig& config, const ObjectSet& objects);

// counters reported while a run goes
struct DatasetProgress {
  int heaps_done = 0;
  int heaps_total = 0;  // heaps of this shard still to do when the run started
  int images_done = 0;
  double elapsed_s = 0;
};

// how a run is split and reported; none of it changes the bytes written
struct DatasetRunOptions {
  int jobs = 1;         // worker threads, each with its own generator and GL context
  int shard_index = 0;  // heap i belongs to shard i % shard_count
  int shard_count = 1;
  bool resume = false;  // keep scenes whose completion marker exists
  std::function<void(const DatasetProgress&)> progress;  // called on the calling thread
};

// what a run did and what it cost
struct DatasetRunStats {
  int heaps_in_shard = 0;
  int heaps_rendered = 0;
  int heaps_skipped = 0;  // complete from an earlier run (--resume)
  int heaps_failed = 0;   // physics blew up in every attempt: an empty scene, counted
  int images = 0;         // images rendered by this run
  int annotations = 0;    // COCO annotations written by this run
  double wall_s = 0;
  double generate_s = 0;           // heap drop and settle, summed over workers
  double render_s = 0;             // all renders, summed over workers
  double write_s = 0;              // encoding and writing, summed over workers
  long peak_rss_kb = 0;            // getrusage ru_maxrss at the end
  std::string renderer;            // GL_RENDERER of the workers (llvmpipe: software)
  bool assembled = false;          // the global files were rebuilt (every scene complete)
  int scenes_missing = 0;          // scenes of the dataset not complete yet (other shards)
  std::vector<std::string> notes;  // failed heaps and physics notes, in heap order
};

// renders the heaps of one shard into dir (created), then, when every scene of the
// dataset is complete, assembles the global files. Throws std::runtime_error with one
// line naming the file on an I/O error (disk full, unwritable folder) or when dir holds a
// dataset of other settings; complete scenes stay valid.
DatasetRunStats RenderDataset(const ObjectSet& objects, const DatasetConfig& config,
                              const std::filesystem::path& dir, const DatasetRunOptions& options);

// the figures of a run, as `dataset generate --json` writes them
nlohmann::json DatasetRunStatsJson(const DatasetConfig& config, const DatasetRunOptions& options,
                                   const DatasetRunStats& stats);

// counts of an assembly
struct AssembleResult {
  int scenes = 0;    // heaps of the dataset
  int complete = 0;  // scenes with their marker (failed heaps included)
  int failed = 0;
  int missing = 0;                 // scenes without a marker
  std::vector<int> missing_heaps;  // their heap indices, ascending
  int images = 0;
  int annotations = 0;
  bool written = false;  // global files rebuilt (only when nothing is missing)
};

// rebuilds the global files (camera.json, coco/*.json, splits/*.txt) from the per-scene
// files, in heap order. Idempotent: the same scenes give the same bytes.
AssembleResult AssembleDataset(const std::filesystem::path& dir);

// the counts as JSON
nlohmann::json AssembleResultJson(const AssembleResult& result);

// copies the complete scenes of every source into out (created; may be one of the
// sources) and assembles. Every dataset.json must agree; a scene complete in two sources
// must be identical.
AssembleResult MergeDatasets(const std::vector<std::filesystem::path>& sources,
                             const std::filesystem::path& out);

// how far one dataset folder has come with one shard's scenes (heap i % count == index)
struct DatasetShardProgress {
  int heaps_expected = 0;  // the shard's heaps
  int heaps_complete = 0;  // of them, with their completion marker (failed heaps included)
  bool complete() const { return heaps_complete >= heaps_expected; }
};

// reads dataset.json and the scene markers of dir. Throws std::runtime_error naming the
// file when dir holds no dataset.
DatasetShardProgress ReadDatasetShardProgress(const std::filesystem::path& dir, int shard_index,
                                              int shard_count);

// the result of a dataset check: one line per problem
struct VerifyReport {
  int scenes = 0;
  int images = 0;
  int annotations = 0;
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
};

// checks a dataset: files present and intact, masks against the COCO RLE and the modal
// ids, depth PNG (mm) against float32 (m), poses against masks and depth.
VerifyReport VerifyDataset(const std::filesystem::path& dir, int jobs = 1);
// the report as JSON: its counts, "ok" and the problems
nlohmann::json VerifyReportJson(const VerifyReport& report);

// COCO run-length encoding: alternating run lengths of 0 and 1 over the mask in
// column-major order, starting with a (possibly empty) run of 0.
struct Rle {
  int height = 0;
  int width = 0;
  std::vector<uint32_t> counts;
};

// mask: CV_8UC1, nonzero = inside
Rle EncodeRle(const cv::Mat& mask);
// CV_8UC1, 255 inside; throws std::invalid_argument when the counts do not sum to h x w
cv::Mat DecodeRle(const Rle& rle);
// pycocotools' compressed counts string (LEB128-like, 6 bits a char, deltas from i > 2)
std::string RleToString(const Rle& rle);
// throws std::invalid_argument on a malformed string
Rle RleFromString(const std::string& counts, int height, int width);
// pixels inside, and the box [x, y, w, h] (pixel edges; zeros when empty)
int64_t RleArea(const Rle& rle);
std::vector<int> RleBox(const Rle& rle);

}  // namespace mechsearch
