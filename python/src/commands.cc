#include "commands.h"

#include <pybind11/stl.h>

#include <vector>

#include "json_bridge.h"
#include "mechsearch/evaluation/grasp_tables.h"
#include "mechsearch/evaluation/heap_stats.h"
#include "mechsearch/evaluation/perception_figures.h"
#include "mechsearch/evaluation/physics_sweep.h"
#include "mechsearch/profile/scaling.h"

namespace mechsearch::python {
namespace {

using py::literals::operator""_a;

// the figures of `run`, computed without the GIL, as a dict
template <class Run>
py::object Figures(Run run) {
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = run();
  }
  return ToPython(j);
}

// heap-stats and objects grasps
void BindSetCommands(py::module_& m) {
  const HeapStatsOptions heap_stats;
  const GraspTableOptions tables;
  // mechsearch heap-stats
  m.def(
      "heap_stats",
      [](const ObjectSet& objects, std::vector<int> sizes, int heaps, uint64_t seed, int jobs,
         const py::object& config) {
        const SimulationConfig c = ConfigOf(config);
        HeapStatsOptions options;
        options.sizes = std::move(sizes);
        options.heaps = heaps;
        options.seed = seed;
        options.workers = jobs;
        return Figures([&] { return HeapStatsJson(RunHeapStats(objects, c.heap, options)); });
      },
      "objects"_a, "sizes"_a = heap_stats.sizes, "heaps"_a = heap_stats.heaps, "seed"_a = 0,
      "jobs"_a = 1, "config"_a = py::none(),
      "`mechsearch heap-stats`: occlusion, support, drift and walls of the study's heaps per "
      "size, as its --json writes them");
  // mechsearch objects grasps
  m.def(
      "grasp_tables",
      [](const ObjectSet& objects, uint64_t seed, int jobs) {
        GraspTablesConfig c;
        c.options.seed = seed;
        c.workers = jobs;
        return Figures([&] { return GraspTablesJson(RunGraspTables(objects, c)); });
      },
      "objects"_a, "seed"_a = tables.seed, "jobs"_a = 1,
      "`mechsearch objects grasps`: every object's grasp table (from the set's cache when it "
      "is there) and the shares above the seed's thresholds, overall and per family");
}

// eval perception
void BindPerceptionCommand(py::module_& m) {
  const PerceptionEvalConfig perception;
  // mechsearch eval perception
  m.def(
      "perception_eval",
      [](const ObjectSet& objects, std::vector<int> sizes, int heaps, uint64_t seed, int jobs,
         int k, int k_tilted, double noise, std::vector<double> noise_sweep, int search_views,
         const py::object& config) {
        const SimulationConfig c = ConfigOf(config);
        PerceptionEvalConfig e;
        e.heap = c.heap;
        e.recognition = c.trial.perception.recognition;
        e.segmentation = c.trial.perception.segmentation;
        e.sizes = std::move(sizes);
        e.heaps = heaps, e.first_seed = seed, e.jobs = jobs;
        e.k_views = k, e.k_tilted = k_tilted;
        e.noise_sigma = noise, e.noise_sweep = std::move(noise_sweep);
        e.search_views = search_views;
        return Figures([&] { return PerceptionEvalJson(RunPerceptionEval(objects, e)); });
      },
      "objects"_a, "sizes"_a = perception.sizes, "heaps"_a = 20, "seed"_a = 0, "jobs"_a = 1,
      "k"_a = perception.k_views, "k_tilted"_a = perception.k_tilted, "noise"_a = 0.0,
      "noise_sweep"_a = std::vector<double>{}, "search_views"_a = perception.search_views,
      "config"_a = py::none(),
      "`mechsearch eval perception`: mask AP/AR of our segmenter and the clustering baseline, "
      "target recognition, per-frame times");
}

// physics-sweep and scaling: what heaps cost
void BindCostCommands(py::module_& m) {
  const PhysicsSweepConfig sweep;
  const ScalingConfig scaling;
  // mechsearch physics-sweep
  m.def(
      "physics_sweep",
      [](const ObjectSet& objects, std::vector<int> sizes, int heaps, uint64_t seed,
         const std::string& only, const py::object& config) {
        const SimulationConfig c = ConfigOf(config);
        PhysicsSweepConfig s;
        s.sizes = std::move(sizes);
        s.heaps = heaps, s.seed = seed, s.only = only;
        return Figures([&] { return PhysicsSweepJson(RunPhysicsSweep(objects, c.heap, s)); });
      },
      "objects"_a, "sizes"_a = sweep.sizes, "heaps"_a = sweep.heaps, "seed"_a = sweep.seed,
      "only"_a = "", "config"_a = py::none(),
      "`mechsearch physics-sweep`: the same heaps under each physics setting, one core");
  // mechsearch scaling
  m.def(
      "scaling",
      [](const ObjectSet& objects, std::vector<int> sizes, int heaps, int frames, uint64_t seed,
         const py::object& config) {
        const SimulationConfig c = ConfigOf(config);
        ScalingConfig s;
        s.sizes = std::move(sizes);
        s.heaps = heaps, s.frames = frames, s.seed = seed;
        return Figures([&] { return ScalingJson(RunScaling(objects, c.heap, s)); });
      },
      "objects"_a, "sizes"_a = scaling.sizes, "heaps"_a = scaling.heaps,
      "frames"_a = scaling.frames, "seed"_a = scaling.seed, "config"_a = py::none(),
      "`mechsearch scaling`: heap generation cost by phase and size, and the render rate");
}

}  // namespace

void BindCommands(py::module_& m) {
  // each binder keeps its command's defaults for the keyword arguments
  BindSetCommands(m);
  BindPerceptionCommand(m);
  BindCostCommands(m);
}

}  // namespace mechsearch::python
