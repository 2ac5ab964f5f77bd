#include "mechsearch/peer/peer_comparison.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "mechsearch/base/statistics.h"
#include "mechsearch/base/text.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// deepest contact among objects and bin in a MuJoCo heap's current state, m
double MujocoPenetration(const World& world) {
  const mjData* d = world.data();
  double deepest = 0.0;
  for (int c = 0; c < d->ncon; ++c) deepest = std::max(deepest, -d->contact[c].dist);
  return deepest;
}

int InBin(const std::vector<HeapObject>& objects) {
  return static_cast<int>(
      std::count_if(objects.begin(), objects.end(), [](const HeapObject& o) { return o.in_bin; }));
}

// mujoco: the generator's wall time without sampling/loading and the target render
PeerHeapSide MujocoSide(HeapGenerator& mujoco, uint64_t seed, Renderer& renderer, bool& capped) {
  PeerHeapSide side;
  try {
    const auto t0 = Clock::now();
    HeapScene scene = mujoco.Generate(seed, renderer);
    const double wall = Seconds(t0, Clock::now());
    const Heap& h = scene.heap;
    side.ms = 1e3 * (wall - h.timings.render - h.timings.load);
    side.attempt = h.attempt;
    side.penetration_mm = 1e3 * MujocoPenetration(*scene.world);
    side.in_bin = InBin(h.objects);
    side.time_to_rest_s = h.timings.steps * mujoco.config().physics.timestep;
    capped = h.settle_caps > 0;
  } catch (const std::runtime_error& e) {
    side.error = e.what();
  }
  return side;
}

// bullet: shapes, world, drops and settle (objects already in memory)
PeerHeapSide BulletSide(BulletHeapGenerator& bullet, uint64_t seed, bool& capped) {
  PeerHeapSide side;
  const BulletHeap b = bullet.Generate(seed);
  if (b.blew_up) {
    side.error = b.notes.empty() ? "blow-up" : b.notes.back();
    return side;
  }
  side.ms = 1e3 * (b.build_s + b.settle_s);
  side.attempt = b.attempt;
  side.penetration_mm = 1e3 * b.max_penetration;
  side.in_bin = InBin(b.objects);
  side.time_to_rest_s = b.simulated_time;
  capped = b.settle_capped;
  return side;
}

// one engine's figures from its sides of the heaps
EngineFigures Summarize(const std::string& engine, const std::vector<PeerHeapSide>& sides,
                        const std::vector<char>& capped, int num_objects) {
  EngineFigures f;
  f.engine = engine;
  std::vector<double> ms, penetration, in_bin, rest;
  for (size_t k = 0; k < sides.size(); ++k) {
    const PeerHeapSide& s = sides[k];
    if (!s.error.empty()) {
      ++f.failed;
      continue;
    }
    ms.push_back(s.ms), penetration.push_back(s.penetration_mm);
    in_bin.push_back(s.in_bin), rest.push_back(s.time_to_rest_s);
    f.heaps_all_in_bin += s.in_bin == num_objects;
    f.heaps_settle_capped += capped[k];
    f.heaps_retried += s.attempt > 0;
  }
  f.heaps = static_cast<int>(ms.size());
  const double total_ms = std::accumulate(ms.begin(), ms.end(), 0.0);
  f.heaps_per_s = total_ms > 0 ? 1e3 * f.heaps / total_ms : 0.0;
  if (ms.empty()) return f;
  f.median_ms = Median(ms);
  f.p95_ms = Quantile(ms, 0.95);
  f.median_max_penetration_mm = Median(penetration);
  f.max_penetration_mm = *std::max_element(penetration.begin(), penetration.end());
  f.mean_objects_in_bin = std::accumulate(in_bin.begin(), in_bin.end(), 0.0) / f.heaps;
  f.median_time_to_rest_s = Median(rest);
  return f;
}

nlohmann::json EngineJson(const EngineFigures& f) {
  return {{"engine", f.engine},
          {"heaps", f.heaps},
          {"failed", f.failed},
          {"heaps_per_s", f.heaps_per_s},
          {"median_ms", f.median_ms},
          {"p95_ms", f.p95_ms},
          {"median_max_penetration_mm", f.median_max_penetration_mm},
          {"max_penetration_mm", f.max_penetration_mm},
          {"mean_objects_in_bin", f.mean_objects_in_bin},
          {"heaps_all_in_bin", f.heaps_all_in_bin},
          {"median_time_to_rest_s", f.median_time_to_rest_s},
          {"heaps_settle_capped", f.heaps_settle_capped},
          {"heaps_retried", f.heaps_retried}};
}

nlohmann::json SideJson(const PeerHeapSide& s) {
  if (!s.error.empty()) return {{"error", s.error}};
  return {{"ms", s.ms},
          {"attempt", s.attempt},
          {"penetration_mm", s.penetration_mm},
          {"in_bin", s.in_bin},
          {"time_to_rest_s", s.time_to_rest_s}};
}

}  // namespace

PeerResult RunPeerComparison(const ObjectSet& objects, const HeapConfig& heap,
                             const PeerConfig& config,
                             const std::function<void(int, int)>& progress) {
  PeerResult r;
  r.config = config;
  r.heap = heap;
  HeapGenerator mujoco(objects, heap);
  BulletHeapGenerator bullet(objects, heap, config.bullet);
  Renderer renderer;
  std::vector<PeerHeapSide> mj, bt;
  std::vector<char> mj_capped, bt_capped;
  for (int i = 0; i < config.heaps; ++i) {
    PeerHeap row;
    row.seed = config.seed + static_cast<uint64_t>(i);
    // both engines read their objects from disk first, outside the timed physics
    bullet.Models(PlanHeapDrop(objects, heap, row.seed, 0));
    bool capped = false;
    row.mujoco = MujocoSide(mujoco, row.seed, renderer, capped);
    mj.push_back(row.mujoco), mj_capped.push_back(capped);
    capped = false;
    row.bullet = BulletSide(bullet, row.seed, capped);
    bt.push_back(row.bullet), bt_capped.push_back(capped);
    r.heaps.push_back(std::move(row));
    if (progress) progress(i + 1, config.heaps);
  }
  r.mujoco = Summarize("mujoco", mj, mj_capped, heap.num_objects);
  r.bullet = Summarize("bullet", bt, bt_capped, heap.num_objects);
  r.mujoco_over_bullet =
      r.bullet.heaps_per_s > 0 ? r.mujoco.heaps_per_s / r.bullet.heaps_per_s : 0.0;
  return r;
}

nlohmann::json PeerJson(const PeerResult& r) {
  nlohmann::json per_heap = nlohmann::json::array();
  for (const PeerHeap& h : r.heaps) {
    per_heap.push_back(
        {{"seed", h.seed}, {"mujoco", SideJson(h.mujoco)}, {"bullet", SideJson(h.bullet)}});
  }
  return {{"num_objects", r.heap.num_objects},
          {"heaps", r.config.heaps},
          {"first_seed", r.config.seed},
          {"bullet_version", BulletVersion()},
          {"bullet_margin_m", r.config.bullet.margin},
          {"timestep_s", r.heap.physics.timestep},
          {"timed", PeerResult::kTimed},
          {"engines", {EngineJson(r.mujoco), EngineJson(r.bullet)}},
          {"mujoco_over_bullet_heaps_per_s", r.mujoco_over_bullet},
          {"per_heap", per_heap}};
}

std::string PeerText(const PeerResult& r) {
  std::string out;
  AppendFormat(out, "heaps of %d objects, seeds %llu..%llu, one thread, both engines in this run\n",
               r.heap.num_objects, static_cast<unsigned long long>(r.config.seed),
               static_cast<unsigned long long>(r.config.seed) + r.config.heaps - 1);
  out +=
      "timed: MuJoCo build+compile+drop+settle (no sampling/loading, no target render); "
      "Bullet shapes+world+drop+settle\n";
  AppendFormat(out,
               "bullet %s, margin %.4g m (hulls shrunk by it), timestep %.4g s, friction %.2g "
               "per contact\n",
               BulletVersion().c_str(), r.config.bullet.margin, r.heap.physics.timestep,
               r.heap.physics.friction);
  AppendFormat(out, "%-7s %5s %7s %8s %8s %9s %9s %8s %8s %8s %7s %7s\n", "engine", "heaps",
               "heaps/s", "med_ms", "p95_ms", "pen_med", "pen_max", "in_bin", "all_in", "rest_s",
               "capped", "retried");
  for (const EngineFigures* f : {&r.mujoco, &r.bullet}) {
    AppendFormat(out, "%-7s %5d %7.2f %8.1f %8.1f %8.2fmm %8.2fmm %8.2f %8d %8.2f %7d %7d\n",
                 f->engine.c_str(), f->heaps, f->heaps_per_s, f->median_ms, f->p95_ms,
                 f->median_max_penetration_mm, f->max_penetration_mm, f->mean_objects_in_bin,
                 f->heaps_all_in_bin, f->median_time_to_rest_s, f->heaps_settle_capped,
                 f->heaps_retried);
    if (f->failed) {
      AppendFormat(out, "        %d heaps failed every attempt\n", f->failed);
    }
  }
  AppendFormat(out, "mujoco/bullet heaps/s: %.2fx (target >= 1.5x)\n", r.mujoco_over_bullet);
  return out;
}

}  // namespace mechsearch
