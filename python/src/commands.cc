#include "commands.h"

#include <pybind11/stl.h>

#include <vector>

#include "json_bridge.h"
#include "mechsearch/dataset/dataset.h"
#include "mechsearch/evaluation/grasp_eval.h"
#include "mechsearch/evaluation/grasp_tables.h"
#include "mechsearch/evaluation/heap_stats.h"
#include "mechsearch/evaluation/perception_figures.h"
#include "mechsearch/evaluation/physics_sweep.h"
#include "mechsearch/evaluation/rollout.h"
#include "mechsearch/profile/profile.h"
#include "mechsearch/profile/scaling.h"
#ifdef MECHSEARCH_HAVE_BULLET
#include "mechsearch/peer/peer_comparison.h"
#endif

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

// eval grasps and rollout: what the planners and a policy do on heaps
void BindEvaluationCommands(py::module_& m) {
  const GraspEvalConfig grasps;
  const RolloutConfig rollout;
  // mechsearch eval grasps (one size)
  m.def(
      "grasp_eval",
      [](const ObjectSet& objects, int num_objects, int heaps, uint64_t seed,
         const std::vector<std::string>& primitives, int objects_per_heap, int jobs,
         const py::object& config) {
        GraspEvalConfig e = GraspEvalConfigFrom(ConfigOf(config));
        e.heap.num_objects = num_objects;
        e.heaps = heaps, e.seed = seed, e.objects_per_heap = objects_per_heap, e.workers = jobs;
        e.primitives.clear();
        for (const std::string& p : primitives) e.primitives.push_back(ParsePrimitive(p));
        return Figures([&] { return GraspEvalToJson(RunGraspEval(objects, e), e); });
      },
      "objects"_a, "num_objects"_a = 15, "heaps"_a = grasps.heaps, "seed"_a = grasps.seed,
      "primitives"_a = std::vector<std::string>{"suction", "jaw", "push"},
      "objects_per_heap"_a = grasps.objects_per_heap, "jobs"_a = 1, "config"_a = py::none(),
      "`mechsearch eval grasps`: actions planned on random objects of random heaps, each executed "
      "from the same saved heap; success by quality decile and ROC AUC per primitive (the "
      "simulator is the configuration's trial.simulator)");
  // mechsearch rollout
  m.def(
      "rollout",
      [](const ObjectSet& objects, const std::string& out, const std::string& policy,
         int num_objects, int heap, uint64_t seed, const std::string& video, int video_every,
         const py::object& config) {
        const SimulationConfig c = ConfigOf(config);
        RolloutConfig r;
        r.policy = policy, r.num_objects = num_objects, r.heap = heap, r.seed = seed;
        r.out = out, r.video = video, r.video_every = video_every;
        return Figures([&] { return TrialToJson(RunRollout(objects, c, r)); });
      },
      "objects"_a, "out"_a, "policy"_a = rollout.policy, "num_objects"_a = rollout.num_objects,
      "heap"_a = rollout.heap, "seed"_a = rollout.seed, "video"_a = "",
      "video_every"_a = rollout.video_every, "config"_a = py::none(),
      "`mechsearch rollout`: the study's trial of one policy on one heap, its pictures and "
      "trial.json written to `out`; returns the trial record");
}

// profile: where a heap's and a rollout's time goes
void BindProfileCommand(py::module_& m) {
  const ProfileConfig profile;
  // mechsearch profile
  m.def(
      "profile",
      [](const ObjectSet& objects, int num_objects, int heaps, uint64_t seed,
         const std::string& policy, const py::object& config) {
        const SimulationConfig c = ConfigOf(config);
        ProfileConfig p;
        p.heap = c.heap, p.trial = c.trial;
        p.num_objects = num_objects, p.heaps = heaps, p.seed = seed, p.policy = policy;
        return Figures([&] { return ProfileToJson(RunProfile(objects, p), p); });
      },
      "objects"_a, "num_objects"_a = profile.num_objects, "heaps"_a = profile.heaps,
      "seed"_a = profile.seed, "policy"_a = profile.policy, "config"_a = py::none(),
      "`mechsearch profile`: the cost of heap generation and of a policy's rollouts by phase, "
      "one worker (it sets MuJoCo's timer callback for the call)");
}

// dataset generate | verify | merge
void BindDatasetCommands(py::module_& m) {
  const DatasetConfig dataset;
  // mechsearch dataset generate
  m.def(
      "dataset_generate",
      [](const ObjectSet& objects, const std::string& out, int heaps, int views, int min_objects,
         int max_objects, uint64_t seed, int test_every, int jobs, int shard_index, int shard_count,
         bool resume, const py::object& config) {
        DatasetConfig d;
        d.heap = ConfigOf(config).heap;
        d.heaps = heaps, d.views = views, d.seed = seed, d.test_every = test_every;
        d.min_objects = min_objects, d.max_objects = max_objects;
        DatasetRunOptions o;
        o.jobs = jobs, o.shard_index = shard_index, o.shard_count = shard_count;
        o.resume = resume;
        return Figures(
            [&] { return DatasetRunStatsJson(d, o, RenderDataset(objects, d, out, o)); });
      },
      "objects"_a, "out"_a, "heaps"_a = dataset.heaps, "views"_a = dataset.views,
      "min_objects"_a = dataset.min_objects, "max_objects"_a = dataset.max_objects,
      "seed"_a = dataset.seed, "test_every"_a = dataset.test_every, "jobs"_a = 1,
      "shard_index"_a = 0, "shard_count"_a = 1, "resume"_a = false, "config"_a = py::none(),
      "`mechsearch dataset generate`: render a dataset (or a shard of one) into `out`; the "
      "figures its --json writes");
  // mechsearch dataset verify
  m.def(
      "dataset_verify",
      [](const std::string& dir, int jobs) {
        return Figures([&] { return VerifyReportJson(VerifyDataset(dir, jobs)); });
      },
      "dir"_a, "jobs"_a = 1,
      "`mechsearch dataset verify`: files, masks against COCO RLE, depth units and poses "
      "checked; {'ok', 'problems', counts}");
  // mechsearch dataset merge
  m.def(
      "dataset_merge",
      [](const std::vector<std::string>& sources, const std::string& out) {
        const std::vector<std::filesystem::path> dirs(sources.begin(), sources.end());
        return Figures([&] { return AssembleResultJson(MergeDatasets(dirs, out)); });
      },
      "sources"_a, "out"_a,
      "`mechsearch dataset merge`: the complete scenes of every source copied into `out` and "
      "the global files rebuilt when none is missing");
}

#ifdef MECHSEARCH_HAVE_BULLET
// peer: the same heaps dropped in MuJoCo and Bullet
void BindPeerCommand(py::module_& m) {
  const PeerConfig peer;
  // mechsearch peer
  m.def(
      "peer",
      [](const ObjectSet& objects, int num_objects, int heaps, uint64_t seed,
         const py::object& config) {
        HeapConfig heap = ConfigOf(config).heap;
        heap.num_objects = num_objects;
        PeerConfig p;
        p.heaps = heaps, p.seed = seed;
        return Figures([&] { return PeerJson(RunPeerComparison(objects, heap, p)); });
      },
      "objects"_a, "num_objects"_a = 15, "heaps"_a = peer.heaps, "seed"_a = peer.seed,
      "config"_a = py::none(),
      "`mechsearch peer`: the same heaps dropped with MuJoCo and with Bullet, their cost, "
      "penetration and objects kept (built only where Bullet was found)");
}
#endif

}  // namespace

void BindCommands(py::module_& m) {
  // each binder keeps its command's defaults for the keyword arguments
  BindSetCommands(m);
  BindPerceptionCommand(m);
  BindCostCommands(m);
  BindEvaluationCommands(m);
  BindProfileCommand(m);
  BindDatasetCommands(m);
#ifdef MECHSEARCH_HAVE_BULLET
  BindPeerCommand(m);
#endif
}

}  // namespace mechsearch::python
