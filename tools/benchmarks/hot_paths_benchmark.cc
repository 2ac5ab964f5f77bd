// Microbenchmarks of the hot paths (Google Benchmark; not tests): one physics step of a
// 15-object heap, one depth + mask render, the observation's deprojection, mask
// extraction, each planner on the largest visible object, and each search policy's ordering
// (its decision without the planners). Uses the built-in object set.
#include <benchmark/benchmark.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <memory>
#include <optional>

#include "mechsearch/models/procedural.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

// one settled 15-object heap with its renderer and observation, made on first use (the
// renderer's GL context lives on the benchmark thread)
struct Fixture {
  ObjectSet objects = ObjectSet::Open(BuiltinObjectSetDir());
  Renderer renderer;
  std::optional<HeapSim> sim;
  SimSnapshot settled;
  Observation obs;
  int label = 0;  // the largest visible object

  Fixture() {
    HeapConfig config;
    config.num_objects = 15;
    HeapGenerator generator(objects, config);
    sim.emplace(generator.Generate(7, renderer));
    settled = sim->Save();
    obs = OracleObservation(*sim, renderer);
    int best = 0;
    for (int l : obs.Labels()) {
      const int area = cv::countNonZero(obs.labels == l);
      if (area > best) best = area, label = l;
    }
  }
  static Fixture& Get() {
    static Fixture f;
    return f;
  }
};

void BM_PhysicsStep15Objects(benchmark::State& state) {
  Fixture& f = Fixture::Get();
  f.sim->Restore(f.settled);
  int steps = 0;
  for (auto _ : state) {
    f.sim->Step();
    // stay near the settled state
    if (++steps % 500 == 0) f.sim->Restore(f.settled);
  }
  state.counters["contacts"] = f.sim->data()->ncon;
}
BENCHMARK(BM_PhysicsStep15Objects)->Unit(benchmark::kMicrosecond);

void BM_RenderDepthAndMasks(benchmark::State& state) {
  Fixture& f = Fixture::Get();
  for (auto _ : state) {
    Frame frame = f.renderer.Render(f.sim->model(), f.sim->data(), f.sim->scene().spec.camera,
                                    kRenderDepth | kRenderModal);
    benchmark::DoNotOptimize(frame.depth.data);
  }
}
BENCHMARK(BM_RenderDepthAndMasks)->Unit(benchmark::kMillisecond);

void BM_DeprojectAndNormals(benchmark::State& state) {
  Fixture& f = Fixture::Get();
  for (auto _ : state) {
    Observation o = MakeObservation(f.obs.depth, f.obs.rgb, f.obs.labels, f.obs.camera, f.obs.bin,
                                    f.obs.target_label);
    benchmark::DoNotOptimize(o.normals.data);
  }
}
BENCHMARK(BM_DeprojectAndNormals)->Unit(benchmark::kMillisecond);

void BM_MaskExtraction(benchmark::State& state) {
  Fixture& f = Fixture::Get();
  for (auto _ : state) {
    cv::Mat mask = f.obs.Mask(f.label);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_MaskExtraction)->Unit(benchmark::kMicrosecond);

void BM_Planner(benchmark::State& state) {
  Fixture& f = Fixture::Get();
  const std::unique_ptr<ActionPlanner> planner =
      MakePlanner(static_cast<Primitive>(state.range(0)));
  const cv::Mat mask = f.obs.Mask(f.label);
  uint64_t seed = 0;
  for (auto _ : state) {
    Action a = planner->Plan(f.obs, mask, ++seed);
    benchmark::DoNotOptimize(a.quality);
  }
  state.SetLabel(PrimitiveName(planner->primitive()));
}
BENCHMARK(BM_Planner)
    ->Arg(static_cast<int>(Primitive::kSuction))
    ->Arg(static_cast<int>(Primitive::kParallelJaw))
    ->Arg(static_cast<int>(Primitive::kPush))
    ->Unit(benchmark::kMillisecond);

// a policy's order of the visible objects, with the target visible (the heap's own target if
// it shows, else the visible object of median area stands for it)
void BM_Prioritize(benchmark::State& state, const std::string& name) {
  Fixture& f = Fixture::Get();
  Observation obs = f.obs;
  if (obs.target_label <= 0) {
    std::vector<std::pair<int, int>> by_area;
    const std::vector<int> area = obs.LabelAreas();
    for (int l : obs.Labels()) by_area.push_back({area[static_cast<size_t>(l)], l});
    std::sort(by_area.begin(), by_area.end());
    obs.target_label = by_area[by_area.size() / 2].second;
  }
  const std::unique_ptr<SearchPolicy> policy = MakeSearchPolicy(name);
  Rng rng(1);
  for (auto _ : state) {
    std::vector<int> order = policy->Prioritize(obs, rng);
    benchmark::DoNotOptimize(order.data());
  }
}
BENCHMARK_CAPTURE(BM_Prioritize, largest_first, std::string("largest-first"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Prioritize, largest_first_memory, std::string("largest-first-memory"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Prioritize, occluders_first, std::string("occluders-first"))
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mechsearch

BENCHMARK_MAIN();
