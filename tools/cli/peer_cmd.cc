// mechsearch peer: MuJoCo and Bullet drop the same heaps; speed and settle quality side by side
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/statistics.h"
#include "mechsearch/peer/bullet_heap.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch::cli {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// one engine's figures over all heaps
struct EngineFigures {
  std::string name;
  std::vector<double> ms;           // physics wall time per heap
  std::vector<double> penetration;  // deepest resting contact per heap, mm
  std::vector<double> in_bin;       // objects left inside the bin per heap
  std::vector<double> rest_s;       // simulated time to rest per heap
  int all_stayed = 0, capped = 0, retried = 0, failed = 0;

  double HeapsPerSecond() const {
    double total = 0;
    for (double v : ms) total += v;
    return total > 0 ? 1e3 * static_cast<double>(ms.size()) / total : 0.0;
  }
  double Max(const std::vector<double>& v) const {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  }
  double Mean(const std::vector<double>& v) const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }
  nlohmann::json Json() const {
    return {{"engine", name},
            {"heaps", ms.size()},
            {"failed", failed},
            {"heaps_per_s", HeapsPerSecond()},
            {"median_ms", ms.empty() ? 0.0 : Median(ms)},
            {"p95_ms", ms.empty() ? 0.0 : Quantile(ms, 0.95)},
            {"median_max_penetration_mm", penetration.empty() ? 0.0 : Median(penetration)},
            {"max_penetration_mm", Max(penetration)},
            {"mean_objects_in_bin", Mean(in_bin)},
            {"heaps_all_in_bin", all_stayed},
            {"median_time_to_rest_s", rest_s.empty() ? 0.0 : Median(rest_s)},
            {"heaps_settle_capped", capped},
            {"heaps_retried", retried}};
  }
};

// deepest contact among objects and bin in a MuJoCo heap's current state, m
double MujocoPenetration(const World& world) {
  const mjData* d = world.data();
  double deepest = 0.0;
  for (int c = 0; c < d->ncon; ++c) deepest = std::max(deepest, -d->contact[c].dist);
  return deepest;
}

}  // namespace

void RegisterPeerCommand(CLI::App& app) {
  struct Args {
    std::string sizes = "15";
    int heaps = 50;
    uint64_t seed = 1000;
    double margin = BulletOptions().margin;
    std::string objects, config;
    std::string json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("peer", "Drop the same heaps with MuJoCo and Bullet " + BulletVersion() +
                                     " and compare heaps/s and settle quality, one core");
  AddSizesOption(cmd, a->sizes, "one size: every heap has it");
  cmd->add_option("--heaps", a->heaps, "Heaps (seeds seed, seed+1, ...)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "First heap seed")->capture_default_str();
  cmd->add_option("--bullet-margin", a->margin, "Bullet collision margin, m")
      ->check(CLI::Range(0.0, 0.04))
      ->capture_default_str();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    ObjectSet set = OpenObjectSet(a->objects);
    HeapConfig config = LoadCommandConfig(a->config).heap;
    config.num_objects = SingleSize(a->sizes, "peer");
    HeapGenerator mujoco(set, config);
    BulletOptions options;
    options.margin = a->margin;
    BulletHeapGenerator bullet(set, config, options);
    Renderer renderer;
    EngineFigures mj, bt;
    mj.name = "mujoco";
    bt.name = "bullet";
    nlohmann::json per_heap = nlohmann::json::array();
    const auto start = Clock::now();
    for (int i = 0; i < a->heaps; ++i) {
      const uint64_t seed = a->seed + static_cast<uint64_t>(i);
      nlohmann::json row = {{"seed", seed}};
      // both engines read their objects from disk first, outside the timed physics
      bullet.Models(PlanHeapDrop(set, config, seed, 0));
      // mujoco: the generator's wall time without sampling/loading and the target render
      try {
        const auto t0 = Clock::now();
        HeapScene scene = mujoco.Generate(seed, renderer);
        const double wall = Seconds(t0, Clock::now());
        const Heap& h = scene.heap;
        const int kept = static_cast<int>(std::count_if(
            h.objects.begin(), h.objects.end(), [](const HeapObject& o) { return o.in_bin; }));
        mj.ms.push_back(1e3 * (wall - h.timings.render - h.timings.load));
        mj.penetration.push_back(1e3 * MujocoPenetration(*scene.world));
        mj.in_bin.push_back(kept);
        mj.rest_s.push_back(h.timings.steps * config.physics.timestep);
        mj.all_stayed += kept == config.num_objects;
        mj.capped += h.settle_caps > 0;
        mj.retried += h.attempt > 0;
        row["mujoco"] = {{"ms", mj.ms.back()},
                         {"attempt", h.attempt},
                         {"penetration_mm", mj.penetration.back()},
                         {"in_bin", kept},
                         {"time_to_rest_s", mj.rest_s.back()}};
      } catch (const std::runtime_error& e) {
        ++mj.failed;
        row["mujoco"] = {{"error", e.what()}};
      }
      // bullet: shapes, world, drops and settle (objects already in memory)
      const BulletHeap b = bullet.Generate(seed);
      if (b.blew_up) {
        ++bt.failed;
        row["bullet"] = {{"error", b.notes.empty() ? "blow-up" : b.notes.back()}};
      } else {
        const int kept = static_cast<int>(std::count_if(
            b.objects.begin(), b.objects.end(), [](const HeapObject& o) { return o.in_bin; }));
        bt.ms.push_back(1e3 * (b.build_s + b.settle_s));
        bt.penetration.push_back(1e3 * b.max_penetration);
        bt.in_bin.push_back(kept);
        bt.rest_s.push_back(b.simulated_time);
        bt.all_stayed += kept == config.num_objects;
        bt.capped += b.settle_capped;
        bt.retried += b.attempt > 0;
        row["bullet"] = {{"ms", bt.ms.back()},
                         {"attempt", b.attempt},
                         {"penetration_mm", bt.penetration.back()},
                         {"in_bin", kept},
                         {"time_to_rest_s", b.simulated_time}};
      }
      per_heap.push_back(row);
      PrintProgress("peer", i + 1, a->heaps, Seconds(start, Clock::now()));
    }

    std::printf("heaps of %d objects, seeds %llu..%llu, one thread, both engines in this run\n",
                config.num_objects, static_cast<unsigned long long>(a->seed),
                static_cast<unsigned long long>(a->seed) + a->heaps - 1);
    std::printf(
        "timed: MuJoCo build+compile+drop+settle (no sampling/loading, no target render); "
        "Bullet shapes+world+drop+settle\n");
    std::printf(
        "bullet %s, margin %.4g m (hulls shrunk by it), timestep %.4g s, friction %.2g per "
        "contact\n",
        BulletVersion().c_str(), a->margin, config.physics.timestep, config.physics.friction);
    std::printf("%-7s %5s %7s %8s %8s %9s %9s %8s %8s %8s %7s %7s\n", "engine", "heaps", "heaps/s",
                "med_ms", "p95_ms", "pen_med", "pen_max", "in_bin", "all_in", "rest_s", "capped",
                "retried");
    for (const EngineFigures* f : {&mj, &bt}) {
      const nlohmann::json j = f->Json();
      std::printf("%-7s %5zu %7.2f %8.1f %8.1f %8.2fmm %8.2fmm %8.2f %8d %8.2f %7d %7d\n",
                  f->name.c_str(), f->ms.size(), f->HeapsPerSecond(), j["median_ms"].get<double>(),
                  j["p95_ms"].get<double>(), j["median_max_penetration_mm"].get<double>(),
                  j["max_penetration_mm"].get<double>(), f->Mean(f->in_bin), f->all_stayed,
                  j["median_time_to_rest_s"].get<double>(), f->capped, f->retried);
      if (f->failed) std::printf("        %d heaps failed every attempt\n", f->failed);
    }
    const double ratio = bt.HeapsPerSecond() > 0 ? mj.HeapsPerSecond() / bt.HeapsPerSecond() : 0.0;
    std::printf("mujoco/bullet heaps/s: %.2fx (target >= 1.5x)\n", ratio);
    if (!a->json.empty()) {
      nlohmann::json out = {{"num_objects", config.num_objects},
                            {"heaps", a->heaps},
                            {"first_seed", a->seed},
                            {"bullet_version", BulletVersion()},
                            {"bullet_margin_m", a->margin},
                            {"timestep_s", config.physics.timestep},
                            {"timed",
                             "mujoco: wall of Generate minus sampling/loading and target render; "
                             "bullet: shapes, world, drops and settle"},
                            {"engines", {mj.Json(), bt.Json()}},
                            {"mujoco_over_bullet_heaps_per_s", ratio},
                            {"per_heap", per_heap}};
      WriteFileAtomic(a->json, out.dump(2) + "\n");
    }
  });
}

}  // namespace mechsearch::cli
