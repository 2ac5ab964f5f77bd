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
#include "mechsearch/evaluation/heap_stats.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_statistics.h"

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
      {"defaults", [](HeapConfig&) {}},
      {"all of 0.1 (its drops, stepped fall, no damping)",
       [](HeapConfig& c) {
         c.min_drop_time = 0.1, c.max_drop_time = 0.15, c.quiet_factor = 10;
         c.closed_form_fall = false, c.physics.object_damping = 0;
       }},
      // the drop protocol
      // 0.1's timing counts from a release at the drop height: its fall is stepped
      {"drops of 0.1 (next after 0.1-0.15 s, at 10x rest)",
       [](HeapConfig& c) {
         c.min_drop_time = 0.1, c.max_drop_time = 0.15, c.quiet_factor = 10;
         c.closed_form_fall = false;
       }},
      {"next drop only at 1x rest (max 1 s)",
       [](HeapConfig& c) { c.quiet_factor = 1, c.max_drop_time = 1.0; }},
      {"fall stepped, not closed-form", [](HeapConfig& c) { c.closed_form_fall = false; }},
      // losses and friction
      {"object damping 0", [](HeapConfig& c) { c.physics.object_damping = 0; }},
      {"object damping x2", [](HeapConfig& c) { c.physics.object_damping *= 2; }},
      {"friction 0.5", [](HeapConfig& c) { c.physics.friction = 0.5; }},
      {"friction 1.0", [](HeapConfig& c) { c.physics.friction = 1.0; }},
      {"condim 4 (torsional friction)", [](HeapConfig& c) { c.physics.condim = 4; }},
      {"floor condim 6 (rolling friction 2 mm on the floor)",
       [](HeapConfig& c) { c.physics.floor_condim = 6, c.physics.rolling_friction = 0.002; }},
      {"condim 6 everywhere (rolling friction 2 mm)",
       [](HeapConfig& c) {
         c.physics.condim = 6, c.physics.floor_condim = 6, c.physics.rolling_friction = 0.002;
       }},
      // the solver
      {"timestep 2 ms", [](HeapConfig& c) { c.physics.timestep = 0.002; }},
      {"timestep 8 ms", [](HeapConfig& c) { c.physics.timestep = 0.008; }},
      {"iterations 10", [](HeapConfig& c) { c.physics.iterations = 10; }},
      {"iterations 50", [](HeapConfig& c) { c.physics.iterations = 50; }},
      {"elliptic cone", [](HeapConfig& c) { c.physics.cone = "elliptic"; }},
      {"dense jacobian", [](HeapConfig& c) { c.physics.jacobian = "dense"; }},
      {"noslip 10", [](HeapConfig& c) { c.physics.noslip_iterations = 10; }},
      {"noslip 3", [](HeapConfig& c) { c.physics.noslip_iterations = 3; }},
      {"solver tolerance 1e-6", [](HeapConfig& c) { c.physics.tolerance = 1e-6; }},
      {"CG solver", [](HeapConfig& c) { c.physics.solver = "CG"; }},
      {"impratio 1", [](HeapConfig& c) { c.physics.impratio = 1.0; }},
      {"multiccd off", [](HeapConfig& c) { c.physics.multiccd = false; }},
      {"rest thresholds x2 (0.01 m/s, 0.2 rad/s)",
       [](HeapConfig& c) { c.rest_linear = 0.01, c.rest_angular = 0.2; }},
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
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    const ObjectSet set = OpenObjectSet(a->objects);
    const std::vector<int> sizes = ParseSizes(a->sizes);
    const HeapConfig base = LoadCommandConfig(a->config).heap;
    Renderer renderer;
    nlohmann::json out = {
        {"num_objects", sizes.size() == 1 ? nlohmann::json(sizes[0]) : nlohmann::json(sizes)},
        {"heaps", a->heaps},
        {"seed", a->seed},
        {"settings", nlohmann::json::array()}};
    const char* header = "%-52s %7s %7s %6s %6s %6s %6s %5s %6s %6s %5s %5s %6s %6s\n";
    std::printf(header, "setting", "heaps/s", "ms", "steps", "pen mm", "pen mm", "blow/k", "caps",
                "target", "target", "<half", "on", "drift", "walls");
    std::printf(header, "", "", "med", "med", "med", "max", "", "", "vis", "hidden", "med", "other",
                "mm med", "");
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
      std::vector<HeapMeasure> measures;
      int blowups = 0, failed = 0, capped = 0, removed = 0;
      const auto start = Clock::now();
      for (int h = 0; h < a->heaps; ++h) {
        const auto t0 = Clock::now();
        try {
          const uint64_t heap_seed = DeriveSeed(a->seed, static_cast<uint64_t>(h));
          HeapScene scene = generator_of(DrawSize(sizes, heap_seed)).Generate(heap_seed, renderer);
          ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          steps.push_back(scene.heap.timings.steps);
          blowups += scene.heap.attempt;
          capped += scene.heap.settle_caps;
          for (const HeapObject& o : scene.heap.objects) removed += !o.in_bin;
          measures.push_back(MeasureHeap(scene));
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
      std::vector<double> seconds;
      for (double t : ms) seconds.push_back(t / 1000.0);
      const HeapSizeStats pile = SummarizeHeaps(sizes.front(), measures, seconds, failed);
      std::printf(
          "%-52s %7.2f %7.0f %6.0f %6.2f %6.2f %6.0f %5d %6.2f %5.0f%% %5.0f %5.0f %6.0f %5.0f%%\n",
          s.name.c_str(), a->heaps / wall, Median(ms), Median(steps), Median(penetration),
          penetration.empty() ? 0.0 : *std::max_element(penetration.begin(), penetration.end()),
          per_k, capped, pile.target_visible.median, 100 * pile.target_hidden,
          pile.under_half_visible.median, pile.on_object.median, 1000 * pile.drift.median,
          100 * pile.wall_share);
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
           {"objects_removed", removed},
           {"target_visible_median", pile.target_visible.median},
           {"target_hidden_share", pile.target_hidden},
           {"under_half_visible_median", pile.under_half_visible.median},
           {"on_object_median", pile.on_object.median},
           {"drift_median_m", pile.drift.median},
           {"drift_p90_m", pile.drift.p90},
           {"wall_share", pile.wall_share}});
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, out.dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
