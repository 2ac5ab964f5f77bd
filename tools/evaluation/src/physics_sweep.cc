#include "mechsearch/evaluation/physics_sweep.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "mechsearch/base/random.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/base/text.h"
#include "mechsearch/evaluation/heap_stats.h"
#include "mechsearch/sim/heap_statistics.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kRowFormat =
    "%-52s %7.2f %7.0f %6.0f %6.2f %6.2f %6.0f %5d %6.2f %5.0f%% %5.0f %5.0f %6.0f %5.0f%%\n";

// one setting's heaps, generated on the calling thread
PhysicsSettingFigures RunSetting(const ObjectSet& objects, const HeapConfig& config,
                                 const PhysicsSweepConfig& sweep, Renderer& renderer) {
  // one generator per size
  std::map<int, HeapGenerator> generators;
  auto generator_of = [&](int n) -> HeapGenerator& {
    auto it = generators.find(n);
    if (it != generators.end()) return it->second;
    HeapConfig c = config;
    c.num_objects = n;
    return generators.try_emplace(n, objects, c).first->second;
  };
  std::vector<double> ms, steps, penetration;
  std::vector<HeapMeasure> measures;
  int blowups = 0, failed = 0, capped = 0, removed = 0;
  const auto start = Clock::now();
  for (int h = 0; h < sweep.heaps; ++h) {
    const auto t0 = Clock::now();
    try {
      const uint64_t heap_seed = DeriveSeed(sweep.seed, static_cast<uint64_t>(h));
      HeapScene scene =
          generator_of(DrawHeapSize(sweep.sizes, heap_seed)).Generate(heap_seed, renderer);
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
      // every attempt blew up
      ++failed;
      blowups += config.max_attempts;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> seconds;
  for (double t : ms) seconds.push_back(t / 1000.0);
  const HeapSizeStats pile = SummarizeHeaps(sweep.sizes.front(), measures, seconds, failed);
  PhysicsSettingFigures f;
  f.heaps_per_s = sweep.heaps / wall;
  f.median_ms = Median(ms);
  f.median_steps = Median(steps);
  f.median_penetration_mm = Median(penetration);
  f.max_penetration_mm =
      penetration.empty() ? 0.0 : *std::max_element(penetration.begin(), penetration.end());
  f.blowups_per_1000_heaps = 1000.0 * blowups / sweep.heaps;
  f.failed_heaps = failed;
  f.settle_cap_hits = capped;
  f.objects_removed = removed;
  f.target_visible_median = pile.target_visible.median;
  f.target_hidden_share = pile.target_hidden;
  f.under_half_visible_median = pile.under_half_visible.median;
  f.on_object_median = pile.on_object.median;
  f.drift_median_m = pile.drift.median;
  f.drift_p90_m = pile.drift.p90;
  f.wall_share = pile.wall_share;
  return f;
}

}  // namespace

std::vector<PhysicsSetting> PhysicsSweepSettings() {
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
      // the engine's own options since 2.2
      {"native CCD off (libccd's MPR)", [](HeapConfig& c) { c.physics.nativeccd = false; }},
      {"constraint islands off", [](HeapConfig& c) { c.physics.islands = false; }},
      {"sleeping on", [](HeapConfig& c) { c.physics.sleep = true; }},
      {"rest thresholds x2 (0.01 m/s, 0.2 rad/s)",
       [](HeapConfig& c) { c.rest_linear = 0.01, c.rest_angular = 0.2; }},
  };
}

int DrawHeapSize(const std::vector<int>& sizes, uint64_t seed) {
  if (sizes.empty()) throw std::invalid_argument("no heap sizes to draw from");
  if (sizes.size() == 1) return sizes[0];
  Rng rng(DeriveSeed(seed, 0x5153));
  return sizes[static_cast<size_t>(rng.Index(sizes.size()))];
}

PhysicsSweepResult RunPhysicsSweep(
    const ObjectSet& objects, const HeapConfig& base, const PhysicsSweepConfig& config,
    const std::function<void(const PhysicsSettingFigures&)>& on_setting) {
  if (config.sizes.empty()) throw std::invalid_argument("physics sweep: no heap sizes");
  if (config.heaps < 1) throw std::invalid_argument("physics sweep: heaps must be at least 1");
  PhysicsSweepResult result;
  result.config = config;
  Renderer renderer;
  for (const PhysicsSetting& s : PhysicsSweepSettings()) {
    if (!config.only.empty() && s.name.find(config.only) == std::string::npos) continue;
    // each setting over the configuration given
    HeapConfig setting = base;
    s.apply(setting);
    PhysicsSettingFigures f = RunSetting(objects, setting, config, renderer);
    f.setting = s.name;
    if (on_setting) on_setting(f);
    result.settings.push_back(std::move(f));
  }
  return result;
}

nlohmann::json PhysicsSweepJson(const PhysicsSweepResult& r) {
  const std::vector<int>& sizes = r.config.sizes;
  nlohmann::json out = {
      {"num_objects", sizes.size() == 1 ? nlohmann::json(sizes[0]) : nlohmann::json(sizes)},
      {"heaps", r.config.heaps},
      {"seed", r.config.seed},
      {"settings", nlohmann::json::array()}};
  for (const PhysicsSettingFigures& f : r.settings) {
    out["settings"].push_back({{"setting", f.setting},
                               {"heaps_per_s", f.heaps_per_s},
                               {"median_ms", f.median_ms},
                               {"median_steps", f.median_steps},
                               {"median_penetration_mm", f.median_penetration_mm},
                               {"max_penetration_mm", f.max_penetration_mm},
                               {"blowups_per_1000_heaps", f.blowups_per_1000_heaps},
                               {"failed_heaps", f.failed_heaps},
                               {"settle_cap_hits", f.settle_cap_hits},
                               {"objects_removed", f.objects_removed},
                               {"target_visible_median", f.target_visible_median},
                               {"target_hidden_share", f.target_hidden_share},
                               {"under_half_visible_median", f.under_half_visible_median},
                               {"on_object_median", f.on_object_median},
                               {"drift_median_m", f.drift_median_m},
                               {"drift_p90_m", f.drift_p90_m},
                               {"wall_share", f.wall_share}});
  }
  return out;
}

std::string PhysicsSweepHeader() {
  const char* header = "%-52s %7s %7s %6s %6s %6s %6s %5s %6s %6s %5s %5s %6s %6s\n";
  std::string out;
  AppendFormat(out, header, "setting", "heaps/s", "ms", "steps", "pen mm", "pen mm", "blow/k",
               "caps", "target", "target", "<half", "on", "drift", "walls");
  AppendFormat(out, header, "", "", "med", "med", "med", "max", "", "", "vis", "hidden", "med",
               "other", "mm med", "");
  return out;
}

std::string PhysicsSweepRow(const PhysicsSettingFigures& f) {
  std::string out;
  AppendFormat(out, kRowFormat, f.setting.c_str(), f.heaps_per_s, f.median_ms, f.median_steps,
               f.median_penetration_mm, f.max_penetration_mm, f.blowups_per_1000_heaps,
               f.settle_cap_hits, f.target_visible_median, 100 * f.target_hidden_share,
               f.under_half_visible_median, f.on_object_median, 1000 * f.drift_median_m,
               100 * f.wall_share);
  return out;
}

}  // namespace mechsearch
