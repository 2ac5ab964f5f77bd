// mechsearch dataset generate | verify | merge: synthetic RGB-D datasets
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/dataset/dataset.h"

namespace mechsearch::cli {
namespace {

void PrintAssembly(const AssembleResult& a, const std::string& dir) {
  if (a.written) {
    std::printf(
        "global files written: %d scenes (%d failed heaps), %d images, %d annotations -> %s\n",
        a.scenes, a.failed, a.images, a.annotations, dir.c_str());
  } else {
    std::printf(
        "%d of %d scenes not complete yet: global files not written (run the other shards, then "
        "`mechsearch dataset merge %s`)\n",
        a.missing, a.scenes, dir.c_str());
  }
}

// "3 scenes are in no folder: heaps 2, 6, 10" (at most 20 named)
std::string DescribeMissingHeaps(const std::vector<int>& heaps) {
  std::string text = std::to_string(heaps.size()) + " scenes are in no folder: heaps";
  for (size_t i = 0; i < heaps.size() && i < 20; ++i)
    text += (i ? ", " : " ") + std::to_string(heaps[i]);
  if (heaps.size() > 20) text += ", ...";
  return text + " (heap i belongs to shard i % n)";
}

}  // namespace

void AddDatasetOptions(CLI::App* cmd, DatasetArgs& a) {
  cmd->add_option("--heaps", a.heaps, "Heaps (scenes)")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  cmd->add_option("--views", a.views, "Random camera views (images) per heap")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  AddSizesOption(cmd, a.num_objects,
                 "each heap's size is drawn uniformly from a range MIN-MAX (or is N)");
  cmd->add_option("--seed", a.seed, "Dataset seed (same seed and settings, same bytes)")
      ->capture_default_str();
  AddObjectsOption(cmd, a.objects);
  AddConfigOption(cmd, a.config);
  cmd->add_option("--test-every", a.test_every,
                  "Heap i is a test heap when i % K == K-1 (0: no test split)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
}

DatasetConfig MakeDatasetConfig(const DatasetArgs& a) {
  DatasetConfig config;
  config.heap = LoadCommandConfig(a.config).heap;
  config.heaps = a.heaps;
  config.views = a.views;
  config.seed = a.seed;
  config.test_every = a.test_every;
  // a range: the sizes between the first and last, each drawn uniformly
  const std::vector<int> sizes = ParseSizes(a.num_objects);
  for (size_t i = 1; i < sizes.size(); ++i) {
    if (sizes[i] != sizes[i - 1] + 1) {
      throw CLI::ValidationError(
          "--num-objects", "dataset draws each heap's size from a range: give MIN-MAX or N, got '" +
                               a.num_objects + "'");
    }
  }
  config.min_objects = sizes.front();
  config.max_objects = sizes.back();
  return config;
}

namespace {

// dataset generate: render a dataset or a shard of one
void RegisterDatasetGenerate(CLI::App* dataset) {
  struct Args {
    DatasetArgs d;
    std::string out;
    int jobs = 0;
    std::string shard = "0/1";
    bool resume = false;
    std::string json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      dataset->add_subcommand("generate", "Render a dataset (or a shard of one) into --out");
  AddDatasetOptions(cmd, a->d);
  cmd->add_option("--out", a->out, "Dataset folder")->required();
  AddJobsOption(cmd, a->jobs);
  cmd->add_option("--shard", a->shard, "Render only heaps i with i % n == this i, as i/n")
      ->capture_default_str();
  cmd->add_flag("--resume", a->resume, "Keep scenes completed by an earlier run; redo torn ones");
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->d.num_objects);
    const DatasetConfig config = MakeDatasetConfig(a->d);
    DatasetRunOptions options;
    ParseShard(a->shard, options.shard_index, options.shard_count);
    options.jobs = ResolveJobs(a->jobs);
    options.resume = a->resume;
    // the bar, at most twice a second
    auto last = std::make_shared<double>(-1.0);
    auto printed = std::make_shared<bool>(false);
    options.progress = [a, last, printed](const DatasetProgress& p) {
      const int total = p.heaps_total * a->d.views;
      if (p.elapsed_s - *last < 0.5 && p.images_done < total) return;
      *last = p.elapsed_s;
      *printed = true;
      PrintProgress("dataset", p.images_done, total, p.elapsed_s);
    };
    ObjectSet set = OpenObjectSet(a->d.objects);
    DatasetRunStats s;
    try {
      s = RenderDataset(set, config, a->out, options);
    } catch (...) {
      if (*printed) std::fprintf(stderr, "\n");  // end the bar before the error line
      throw;
    }
    if (!s.renderer.empty()) std::fprintf(stderr, "renderer: %s\n", s.renderer.c_str());
    for (const std::string& note : s.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    const double rate = s.wall_s > 0 ? s.images / s.wall_s : 0.0;
    std::printf(
        "dataset shard %d/%d: %d heaps (%d rendered, %d skipped, %d failed), %d images, %d "
        "annotations in %.1f s: "
        "%.2f images/s on %d workers; generate %.1f s, render %.1f s, write %.1f s (summed over "
        "workers); "
        "peak RSS %.0f MB\n",
        options.shard_index, options.shard_count, s.heaps_in_shard, s.heaps_rendered,
        s.heaps_skipped, s.heaps_failed, s.images, s.annotations, s.wall_s, rate, options.jobs,
        s.generate_s, s.render_s, s.write_s, s.peak_rss_kb / 1024.0);
    AssembleResult assembled;
    assembled.written = s.assembled;
    assembled.missing = s.scenes_missing;
    assembled.scenes = config.heaps;
    if (s.assembled) {
      std::printf("global files written -> %s\n", a->out.c_str());
    } else {
      PrintAssembly(assembled, a->out);
    }
    if (!a->json.empty()) {
      WriteFileAtomic(a->json, DatasetRunStatsJson(config, options, s).dump(2) + "\n");
    }
  });
}

// dataset verify: files, masks, depth units and poses checked
void RegisterDatasetVerify(CLI::App* dataset) {
  struct Args {
    std::string dir;
    int jobs = 0;
    int max_lines = 200;
  };
  auto a = std::make_shared<Args>();
  CLI::App* verify = dataset->add_subcommand(
      "verify", "Check a dataset: files, masks against COCO RLE, depth units, poses against masks");
  verify->add_option("dir", a->dir, "Dataset folder")->required();
  AddJobsOption(verify, a->jobs);
  verify->add_option("--max-lines", a->max_lines, "Print at most this many problems")
      ->capture_default_str();
  verify->callback([a] {
    const VerifyReport r = VerifyDataset(a->dir, ResolveJobs(a->jobs));
    for (size_t i = 0; i < r.problems.size() && static_cast<int>(i) < a->max_lines; ++i)
      std::printf("%s\n", r.problems[i].c_str());
    if (static_cast<int>(r.problems.size()) > a->max_lines) {
      std::printf("... and %zu more\n", r.problems.size() - static_cast<size_t>(a->max_lines));
    }
    std::printf("verify %s: %d scenes, %d images, %d annotations checked: %s\n", a->dir.c_str(),
                r.scenes, r.images, r.annotations,
                r.ok() ? "OK" : (std::to_string(r.problems.size()) + " problems").c_str());
    if (!r.ok()) throw CLI::RuntimeError(1);
  });
}

// dataset merge: shards joined and the global files rebuilt
void RegisterDatasetMerge(CLI::App* dataset) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out;
    bool require_complete = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* merge = dataset->add_subcommand("merge",
                                            "Merge dataset folders (shards) and rebuild the global "
                                            "files; with one folder, just rebuild them");
  merge->add_option("dirs", a->dirs, "Dataset folders")->required();
  merge->add_option("--out", a->out, "Merged folder (default: the first folder)");
  merge->add_flag("--require-complete", a->require_complete,
                  "Fail (exit 1, naming the missing heaps and their shards) unless every scene is "
                  "complete; the complete scenes are still copied");
  merge->callback([a] {
    const std::string out = a->out.empty() ? a->dirs.front() : a->out;
    std::vector<std::filesystem::path> sources(a->dirs.begin(), a->dirs.end());
    const AssembleResult r = MergeDatasets(sources, out);
    PrintAssembly(r, out);
    if (a->require_complete && r.missing > 0) {
      std::fprintf(stderr, "dataset merge: %s\n", DescribeMissingHeaps(r.missing_heaps).c_str());
      throw CLI::RuntimeError(1);
    }
  });
}

}  // namespace

void RegisterDatasetCommand(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand("dataset",
                                         "Synthetic RGB-D datasets of heaps (BOP-style scenes, "
                                         "COCO annotations); see docs/dataset_format.md");
  dataset->require_subcommand(1);
  RegisterDatasetGenerate(dataset);
  RegisterDatasetVerify(dataset);
  RegisterDatasetMerge(dataset);
}

}  // namespace mechsearch::cli
