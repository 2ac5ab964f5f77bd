// mechsearch objects generate | import | list | summary
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/child_process.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/evaluation/grasp_tables.h"
#include "mechsearch/models/grasp_table.h"
#include "mechsearch/models/import_batch.h"
#include "mechsearch/models/isolated_import.h"
#include "mechsearch/models/mesh_import.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct ImportArgs {
  std::vector<std::string> paths;
  std::string out;
  std::string units = "m";
  double scale = 1.0;
  std::string fit_size;  // "L" or "MIN-MAX", metres; empty: as scaled
  int variants = 1;
  double density = 500.0;
  int max_hulls = 16;
  int jobs = 0;
  std::string cache;
  bool no_cache = false;
  double timeout_s = 60.0;
  std::string memory = "4G";
  std::vector<std::string> test_faults;  // FILE=KIND, hidden: see ImportIsolation::fault
};

// every mesh file under the given paths (folders are searched recursively)
std::vector<std::filesystem::path> ExpandPaths(const std::vector<std::string>& paths) {
  static const std::vector<std::string> kExt = {".obj", ".stl", ".ply", ".off",  ".gltf",
                                                ".glb", ".dae", ".3ds", ".ms3d", ".blend"};
  std::vector<std::filesystem::path> out;
  for (const std::string& p : paths) {
    if (std::filesystem::is_directory(p)) {
      std::vector<std::filesystem::path> found;
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        std::string ext = e.path().extension().string();
        for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (e.is_regular_file() && std::find(kExt.begin(), kExt.end(), ext) != kExt.end())
          found.push_back(e.path());
      }
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else {
      out.emplace_back(p);  // a missing file is reported by the importer
    }
  }
  return out;
}

// the longest side of each variant: K sizes spread evenly over [MIN, MAX] (cell centres)
std::vector<double> VariantSizes(const std::string& fit_size, int variants) {
  if (fit_size.empty()) {
    if (variants > 1) throw std::runtime_error("--variants needs --fit-size (the sizes to vary)");
    return {0.0};
  }
  double lo = 0.0, hi = 0.0;
  const size_t dash = fit_size.find('-', 1);
  try {
    size_t used = 0;
    lo = std::stod(fit_size.substr(0, dash), &used);
    if (used != (dash == std::string::npos ? fit_size.size() : dash))
      throw std::invalid_argument("");
    hi = dash == std::string::npos ? lo : std::stod(fit_size.substr(dash + 1), &used);
    if (dash != std::string::npos && used != fit_size.size() - dash - 1) {
      throw std::invalid_argument("");
    }
  } catch (const std::logic_error&) {
    throw std::runtime_error("--fit-size wants L or MIN-MAX in metres, e.g. 0.08-0.2: " + fit_size);
  }
  if (!(lo > 0.0) || !(hi >= lo) || !std::isfinite(hi)) {
    throw std::runtime_error("--fit-size wants 0 < MIN <= MAX: " + fit_size);
  }
  std::vector<double> sizes;
  for (int k = 0; k < variants; ++k) sizes.push_back(lo + (hi - lo) * (k + 0.5) / variants);
  return sizes;
}

int RunImport(const ImportArgs& a) {
  ImportOptions opt;
  opt.units = a.units == "mm"   ? LengthUnit::kMillimetre
              : a.units == "cm" ? LengthUnit::kCentimetre
                                : LengthUnit::kMetre;
  opt.scale = a.scale;
  opt.density = a.density;
  opt.max_hulls = a.max_hulls;
  if (!a.no_cache) {
    opt.cache_dir = a.cache.empty() ? BuiltinObjectSetDir(1).parent_path() / "import-cache"
                                    : std::filesystem::path(a.cache);
  }
  // each file runs in a child process under these limits
  ImportIsolation isolation;
  isolation.worker = DefaultImportWorker();
  isolation.timeout_s = a.timeout_s;
  isolation.memory_bytes = ParseByteSize(a.memory);
  std::map<std::string, std::string> faults;
  for (const std::string& f : a.test_faults) {
    const size_t eq = f.rfind('=');
    if (eq == std::string::npos) throw std::runtime_error("--test-fault wants FILE=KIND: " + f);
    faults[f.substr(0, eq)] = f.substr(eq + 1);
  }
  const std::vector<std::filesystem::path> files = ExpandPaths(a.paths);
  if (files.empty()) throw std::runtime_error("no mesh files found in the given paths");
  // one job per (file, variant): each variant its own size, name and colour
  const std::vector<double> sizes = VariantSizes(a.fit_size, a.variants);
  ImportBatchConfig batch;
  for (const std::filesystem::path& f : files) {
    for (size_t k = 0; k < sizes.size(); ++k)
      batch.jobs.push_back({f, sizes[k], sizes.size() > 1 ? "_v" + std::to_string(k) : ""});
  }
  batch.options = opt;
  batch.isolation = isolation;
  batch.faults = faults;
  batch.out = a.out;
  batch.workers = ResolveJobs(a.jobs);
  // a line per file
  batch.on_report = [](const ImportJob& job, const ImportReport& r) {
    if (r.ok) {
      std::printf("ok    %s%s: %d hulls, hull/mesh volume %.3f, mass %.3f kg%s%s (%.2f s)\n",
                  job.file.string().c_str(), job.name_suffix.c_str(), r.hull_count,
                  r.hull_volume_ratio, r.mass, r.repaired ? ", repaired" : "",
                  r.cached ? ", cached" : "", r.seconds);
    } else {
      std::printf("FAIL  %s%s: %s\n", job.file.string().c_str(), job.name_suffix.c_str(),
                  r.error.c_str());
    }
    std::fflush(stdout);
  };
  const ImportBatchResult result = RunImportBatch(batch);
  if (!result.stopped.empty()) {
    // the set keeps the objects its index lists; the same command again imports the rest
    throw std::runtime_error("import stopped: " + result.stopped + " (" +
                             std::to_string(result.imported) +
                             " objects in the index; run the same import again once there is "
                             "space)");
  }
  const std::string what = sizes.size() == 1
                               ? "files"
                               : "objects (" + std::to_string(files.size()) + " files x " +
                                     std::to_string(sizes.size()) + " variants)";
  std::printf("imported %d of %zu %s into %s, %d failed (%.1f s)\n", result.imported,
              batch.jobs.size(), what.c_str(), a.out.c_str(), result.failed, result.wall_s);
  return result.failed == 0 ? 0 : 1;
}

// objects generate: the procedural set
void RegisterObjectsGenerate(CLI::App* objects) {
  auto gen = std::make_shared<std::tuple<int, uint64_t, std::string, int>>(1600, 0, "", 0);
  CLI::App* g = objects->add_subcommand(
      "generate", "Generate the procedural object set (21 household shape families)");
  g->add_option("--count", std::get<0>(*gen), "Number of objects")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  g->add_option("--seed", std::get<1>(*gen), "Random seed (same seed, same objects)")
      ->capture_default_str();
  g->add_option("--out", std::get<2>(*gen), "Output folder")->required();
  g->add_option("--jobs", std::get<3>(*gen), "Worker threads (0 = all cores)")
      ->capture_default_str();
  g->callback([gen] {
    auto [count, seed, out, jobs] = *gen;
    const auto start = Clock::now();
    GenerateObjectSet(out, count, seed, ResolveJobs(jobs), [&](int done, int total) {
      PrintProgress("objects", done, total,
                    std::chrono::duration<double>(Clock::now() - start).count());
    });
    ObjectSet set = ObjectSet::Open(out);
    std::map<std::string, int> families;
    for (const ObjectSummary& s : set.summaries()) ++families[s.family];
    std::printf("generated %zu objects into %s in %.1f s:", set.size(), out.c_str(),
                std::chrono::duration<double>(Clock::now() - start).count());
    for (const auto& [name, n] : families) std::printf(" %s %d", name.c_str(), n);
    std::printf("\n");
  });
}

// objects import: meshes into a set, each file in its own process
void RegisterObjectsImport(CLI::App* objects) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* im = objects->add_subcommand(
      "import",
      "Import meshes (OBJ, STL, PLY, OFF, glTF/GLB, Collada, 3DS, MS3D, Blender): repair, "
      "decompose, add mass. Each file "
      "runs in its own process: one that crashes the reader, hangs or runs out of memory "
      "fails alone. The set's index is rewritten after every object; exit status 1 when any "
      "file failed");
  im->add_option("paths", args->paths, "Mesh files or folders (searched recursively)")->required();
  im->add_option("--out", args->out, "Object set folder to write into")->required();
  im->add_option("--units", args->units, "Length unit of the files")
      ->check(CLI::IsMember({"mm", "cm", "m"}))
      ->capture_default_str();
  im->add_option("--scale", args->scale, "Extra scale factor after the unit conversion")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  im->add_option("--fit-size", args->fit_size,
                 "Scale each object so its longest side is L, or with --variants K, K sizes "
                 "spread evenly over MIN-MAX (m), e.g. 0.08-0.25 for household sizes");
  im->add_option("--variants", args->variants,
                 "Objects per file, each with its own size (--fit-size) and colour, named "
                 "STEM_v0, STEM_v1, ...")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  im->add_option("--density", args->density, "Density, kg/m^3")
      ->check(CLI::Range(1.0, 30000.0))
      ->capture_default_str();
  im->add_option("--max-hulls", args->max_hulls, "Convex parts per object at most")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  im->add_option("--jobs", args->jobs, "Worker threads (0 = all cores)")->capture_default_str();
  im->add_option("--cache", args->cache, "Cache folder (default: the user cache)");
  im->add_flag("--no-cache", args->no_cache, "Do not read or write the cache");
  im->add_option("--timeout", args->timeout_s,
                 "Seconds one file may take; a file that runs longer is killed and fails")
      ->check(CLI::Range(0.1, 86400.0))
      ->capture_default_str();
  im->add_option("--memory", args->memory,
                 "Memory (address space) one file may use, e.g. 4G or 512M; past it the "
                 "file fails")
      ->check([](const std::string& text) {
        try {
          ParseByteSize(text);
          return std::string();
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
      })
      ->capture_default_str();
  im->add_option("--test-fault", args->test_faults,
                 "FILE=segv|abort|hang|oom: make the worker of FILE misbehave (for tests)")
      ->group("");
  im->callback([args] {
    int code = RunImport(*args);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

// objects list: a set's objects
void RegisterObjectsList(CLI::App* objects) {
  auto list_dir = std::make_shared<std::string>();
  CLI::App* ls = objects->add_subcommand("list", "List the objects of a set");
  ls->add_option("dir", *list_dir, "Object set folder (default: the built-in set)");
  ls->callback([list_dir] {
    ObjectSet set = OpenObjectSet(*list_dir);
    std::printf("%-24s %-12s %8s %9s %5s %10s\n", "name", "family", "mass_kg", "longest_m", "hulls",
                "hull/mesh");
    for (const ObjectSummary& s : set.summaries()) {
      std::printf("%-24s %-12s %8.3f %9.3f %5d %10.3f\n", s.name.c_str(), s.family.c_str(), s.mass,
                  s.longest_side, s.hull_count, s.hull_volume_ratio);
    }
    std::printf("%zu objects in %s\n", set.size(), set.dir().c_str());
  });
}

// objects grasps: the grasp tables and their shares
void RegisterObjectsGrasps(CLI::App* objects) {
  struct GraspArgs {
    std::string dir, json;
    int jobs = 0;
    uint64_t seed = 0;
  };
  auto ga = std::make_shared<GraspArgs>();
  CLI::App* gr = objects->add_subcommand(
      "grasps",
      "Compute (or read from DIR/grasps/) each object's grasp table: antipodal jaw grasps and "
      "suction grasps on its mesh, each with its robust quality against gravity, as the "
      "seed's full-state planners index them");
  gr->add_option("dir", ga->dir, "Object set folder (default: the built-in set)");
  gr->add_option("--jobs", ga->jobs, "Worker threads (0 = all cores)")->capture_default_str();
  gr->add_option("--seed", ga->seed, "The tables' random stream")->capture_default_str();
  gr->add_option("--json", ga->json, "Write the figures to this JSON file");
  gr->callback([ga] {
    const ObjectSet set = OpenObjectSet(ga->dir);
    GraspTablesConfig config;
    config.options.seed = ga->seed;
    config.workers = ResolveJobs(ga->jobs);
    const auto start = Clock::now();
    config.progress = [start](int done, int total) {
      PrintProgress("grasp tables", done, total,
                    std::chrono::duration<double>(Clock::now() - start).count());
    };
    const GraspTablesResult result = RunGraspTables(set, config);
    std::printf("%s/grasps: %s", set.dir().c_str(), GraspTablesText(result).c_str());
    if (!ga->json.empty()) WriteFileAtomic(ga->json, GraspTablesJson(result).dump(2) + "\n");
  });
}

// objects summary: per family, sizes, masses and what the jaw can grasp
void RegisterObjectsSummary(CLI::App* objects) {
  struct SummaryArgs {
    std::string dir, config, json;
  };
  auto sum = std::make_shared<SummaryArgs>();
  CLI::App* su = objects->add_subcommand(
      "summary",
      "Per shape family: objects, share, median size and mass, and the share narrow enough "
      "for the parallel jaw (a width under its opening)");
  su->add_option("dir", sum->dir, "Object set folder (default: the built-in set)");
  AddConfigOption(su, sum->config);
  su->add_option("--json", sum->json, "Write the figures to this JSON file");
  su->callback([sum] {
    const ObjectSet set = OpenObjectSet(sum->dir);
    const double opening = LoadCommandConfig(sum->config).heap.tools.jaw_opening;
    // each object's family, size, narrowest width and mass
    struct Family {
      std::vector<double> longest, narrowest, mass;
      int graspable = 0;
    };
    std::map<std::string, Family> families;
    Family all;
    for (size_t i = 0; i < set.size(); ++i) {
      const ObjectModel o = set.Load(i);
      const double longest = o.LongestSide(), narrowest = o.NarrowestWidth();
      for (Family* f : {&families[o.family], &all}) {
        f->longest.push_back(longest);
        f->narrowest.push_back(narrowest);
        f->mass.push_back(o.mass);
        f->graspable += narrowest < opening;
      }
    }
    nlohmann::json out = {{"objects", set.size()},
                          {"content_hash", set.ContentHash()},
                          {"jaw_opening_m", opening},
                          {"families", nlohmann::json::object()}};
    std::printf("%-14s %7s %7s %12s %14s %9s %14s\n", "family", "objects", "share", "longest mm",
                "narrowest mm", "mass g", "jaw-graspable");
    auto row = [&](const std::string& name, const Family& f) {
      const double n = static_cast<double>(f.longest.size());
      std::printf("%-14s %7.0f %6.1f%% %12.0f %14.0f %9.0f %13.0f%%\n", name.c_str(), n,
                  100 * n / set.size(), 1000 * Median(f.longest), 1000 * Median(f.narrowest),
                  1000 * Median(f.mass), 100 * f.graspable / n);
      return nlohmann::json{
          {"objects", f.longest.size()},           {"share", n / set.size()},
          {"median_longest_m", Median(f.longest)}, {"median_narrowest_m", Median(f.narrowest)},
          {"median_mass_kg", Median(f.mass)},      {"jaw_graspable_share", f.graspable / n}};
    };
    for (const auto& [name, f] : families) out["families"][name] = row(name, f);
    out["all"] = row("all", all);
    std::printf("jaw-graspable: narrowest width under the %.0f mm jaw opening\n", 1000 * opening);
    if (!sum->json.empty()) WriteFileAtomic(sum->json, out.dump(2) + "\n");
  });
}

}  // namespace

void RegisterObjectsCommand(CLI::App& app) {
  CLI::App* objects = app.add_subcommand("objects", "Make, import and list object sets");
  objects->require_subcommand(1);
  RegisterObjectsGenerate(objects);
  RegisterObjectsImport(objects);
  RegisterObjectsList(objects);
  RegisterObjectsGrasps(objects);
  RegisterObjectsSummary(objects);
}

}  // namespace mechsearch::cli
