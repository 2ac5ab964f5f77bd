// mechsearch physics-sweep: the speed/stability trade-off of each physics setting, measured
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/random.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;

// one variant of the defaults
struct Setting {
  std::string name;
  std::function<void(HeapConfig&)> apply;
};

std::vector<Setting> Settings() {
  return {
      {"defaults (dt 4 ms, Newton 20 it, pyramidal, impratio 10, multiccd)", [](HeapConfig&) {}},
      {"timestep 2 ms", [](HeapConfig& c) { c.physics.timestep = 0.002; }},
      {"timestep 8 ms", [](HeapConfig& c) { c.physics.timestep = 0.008; }},
      {"iterations 10", [](HeapConfig& c) { c.physics.iterations = 10; }},
      {"iterations 50", [](HeapConfig& c) { c.physics.iterations = 50; }},
      {"elliptic cone", [](HeapConfig& c) { c.physics.cone = "elliptic"; }},
      {"impratio 1", [](HeapConfig& c) { c.physics.impratio = 1.0; }},
      {"multiccd off", [](HeapConfig& c) { c.physics.multiccd = false; }},
      {"condim 4 (torsional friction)", [](HeapConfig& c) { c.physics.condim = 4; }},
      {"rest thresholds x2 (0.01 m/s, 0.2 rad/s)",
       [](HeapConfig& c) { c.rest_linear = 0.01, c.rest_angular = 0.2; }},
      {"rest thresholds /2 (2.5 mm/s, 0.05 rad/s)",
       [](HeapConfig& c) { c.rest_linear = 0.0025, c.rest_angular = 0.05; }},
  };
}

}  // namespace

void RegisterPhysicsSweepCommand(CLI::App& app) {
  struct Args {
    std::string sizes = "15";
    int heaps = 100;
    uint64_t seed = 5000;
    std::string objects, json, only, config;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("physics-sweep",
                                     "Generate the same heaps under each physics setting (one "
                                     "core) and report heaps/s, resting penetration, blow-ups "
                                     "per 1000 heaps and settle-cap hits side by side");
  AddSizesOption(cmd, a->sizes, "with several, each heap's seed draws its size from them");
  cmd->add_option("--heaps", a->heaps, "Heaps per setting")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Base seed (the same heaps for every setting)")
      ->capture_default_str();
  cmd->add_option("--only", a->only, "Run only the settings whose name contains this text");
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a] {
    const ObjectSet set = OpenObjectSet(a->objects);
    const std::vector<int> sizes = ParseSizes(a->sizes);
    const HeapConfig base = LoadCommandConfig(a->config).heap;
    Renderer renderer;
    nlohmann::json out = {
        {"num_objects", sizes.size() == 1 ? nlohmann::json(sizes[0]) : nlohmann::json(sizes)},
        {"heaps", a->heaps},
        {"seed", a->seed},
        {"settings", nlohmann::json::array()}};
    std::printf("%-58s %8s %9s %9s %10s %10s %9s %9s\n", "setting", "heaps/s", "ms med", "steps",
                "pen med mm", "pen max mm", "blowups/k", "cap hits");
    for (const Setting& s : Settings()) {
      if (!a->only.empty() && s.name.find(a->only) == std::string::npos) continue;
      // each setting over the configuration given, one generator per size
      HeapConfig config = base;
      s.apply(config);
      std::map<int, HeapGenerator> generators;
      auto generator_of = [&](int n) -> HeapGenerator& {
        auto it = generators.find(n);
        if (it != generators.end()) return it->second;
        HeapConfig c = config;
        c.num_objects = n;
        return generators.try_emplace(n, set, c).first->second;
      };
      std::vector<double> ms, steps, penetration;
      int blowups = 0, failed = 0, capped = 0, removed = 0;
      const auto start = Clock::now();
      for (int h = 0; h < a->heaps; ++h) {
        const auto t0 = Clock::now();
        try {
          const uint64_t heap_seed = DeriveSeed(a->seed, static_cast<uint64_t>(h));
          HeapScene scene = generator_of(DrawSize(sizes, heap_seed)).Generate(heap_seed, renderer);
          ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          steps.push_back(scene.heap.timings.steps);
          for (const std::string& note : scene.heap.notes) {
            blowups += note.find("blow-up") != std::string::npos;
            capped += note.find("settle cap") != std::string::npos;
          }
          for (const HeapObject& o : scene.heap.objects) removed += !o.in_bin;
          // deepest resting contact of the settled heap
          double deepest = 0;
          const mjData* d = scene.world->data();
          for (int c = 0; c < d->ncon; ++c) deepest = std::max(deepest, -d->contact[c].dist);
          penetration.push_back(1e3 * deepest);
        } catch (const std::runtime_error&) {
          ++failed;
          blowups += config.max_attempts;
        }
      }
      const double wall = std::chrono::duration<double>(Clock::now() - start).count();
      const double per_k = 1000.0 * blowups / a->heaps;
      std::printf(
          "%-58s %8.2f %9.1f %9.0f %10.2f %10.2f %9.0f %9d\n", s.name.c_str(), a->heaps / wall,
          Median(ms), Median(steps), Median(penetration),
          penetration.empty() ? 0.0 : *std::max_element(penetration.begin(), penetration.end()),
          per_k, capped);
      std::fflush(stdout);
      out["settings"].push_back(
          {{"setting", s.name},
           {"heaps_per_s", a->heaps / wall},
           {"median_ms", Median(ms)},
           {"median_steps", Median(steps)},
           {"median_penetration_mm", Median(penetration)},
           {"max_penetration_mm",
            penetration.empty() ? 0.0 : *std::max_element(penetration.begin(), penetration.end())},
           {"blowups_per_1000_heaps", per_k},
           {"failed_heaps", failed},
           {"settle_cap_hits", capped},
           {"objects_removed", removed}});
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, out.dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
