// mechsearch._core: the C++ core in Python. The Python package (python/mechsearch) wraps it
// in SearchEnv and friendlier signatures; everything here releases the GIL while C++ works.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "actions.h"
#include "arrays.h"
#include "commands.h"
#include "episode.h"
#include "json_bridge.h"
#include "mechsearch/base/child_process.h"
#include "mechsearch/base/version.h"
#include "mechsearch/models/isolated_import.h"
#include "mechsearch/models/procedural.h"
#include "mechsearch/perception/depth.h"
#include "mechsearch/policies/occlusion.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"
#include "statistics.h"

namespace mechsearch::python {
namespace {

namespace fs = std::filesystem;
using py::literals::operator""_a;

// what a policy sees, as arrays (depth and labels share the C++ pixels, read-only)
py::dict ObservationDict(const Observation& obs) {
  py::dict d;
  d["depth"] = ImageArray(obs.depth);
  d["labels"] = ImageArray(obs.labels);
  if (!obs.rgb.empty()) d["rgb"] = ImageArray(obs.rgb);
  d["target_label"] = obs.target_label;
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = obs.camera.fx, k(1, 1) = obs.camera.fy, k(0, 2) = obs.camera.cx,
       k(1, 2) = obs.camera.cy;
  d["intrinsics"] = MatrixArray(k);
  d["camera_pose"] = MatrixArray(obs.camera.world_from_camera.matrix());
  // the trial's actions so far, oldest first
  py::list history;
  for (const PastAction& a : obs.history) {
    history.append(py::dict("primitive"_a = PrimitiveName(a.primitive), "label"_a = a.label,
                            "position"_a = List3(a.position), "success"_a = a.success));
  }
  d["history"] = history;
  return d;
}

// a camera from a policy observation's intrinsics (3 x 3) and camera pose (4 x 4)
Camera CameraOf(const py::handle& intrinsics, const py::handle& camera_pose, cv::Size size) {
  const auto k = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(intrinsics);
  const auto t =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(camera_pose);
  if (!k || k.ndim() != 2 || k.shape(0) != 3 || k.shape(1) != 3)
    throw std::invalid_argument("intrinsics: expected (3, 3)");
  if (!t || t.ndim() != 2 || t.shape(0) != 4 || t.shape(1) != 4)
    throw std::invalid_argument("camera_pose: expected (4, 4)");
  Camera camera;
  camera.width = size.width, camera.height = size.height;
  camera.fx = k.at(0, 0), camera.fy = k.at(1, 1);
  camera.cx = k.at(0, 2), camera.cy = k.at(1, 2);
  Eigen::Matrix4d pose;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) pose(i, j) = t.at(i, j);
  camera.world_from_camera.matrix() = pose;
  return camera;
}

// a Python callable as a search policy: obs dict (with a "seed" from the trial's policy
// stream) -> the labels in the order to try them. Holds a borrowed reference: the caller
// keeps the callable alive while the policy exists.
class PythonPolicy final : public SearchPolicy {
 public:
  PythonPolicy(PyObject* callable, bool pushes, std::string name)
      : callable_(callable), pushes_(pushes), name_(std::move(name)) {}
  bool pushes() const override { return pushes_; }
  std::vector<int> Prioritize(const Observation& obs, Rng& rng) const override {
    const uint64_t seed = rng.Next();
    py::gil_scoped_acquire gil;
    try {
      py::dict d = ObservationDict(obs);
      d["seed"] = seed;
      return py::handle(callable_)(d).cast<std::vector<int>>();
    } catch (const py::error_already_set& e) {
      // not a runtime_error: the study stops with it rather than filing a failed trial
      throw std::invalid_argument("policy '" + name_ + "' raised " + e.what());
    } catch (const py::cast_error&) {
      throw std::invalid_argument("policy '" + name_ + "' must return a list of labels");
    }
  }

 private:
  PyObject* callable_;
  bool pushes_;
  std::string name_;
};

py::dict HeapDict(const HeapSim& sim) {
  const Heap& h = sim.scene().heap;
  py::list objects;
  for (size_t k = 0; k < h.objects.size(); ++k) {
    const HeapObject& o = h.objects[k];
    const Eigen::Quaterniond q = sim.ObjectOrientation(static_cast<int>(k));
    objects.append(py::dict("name"_a = o.name, "label"_a = k + 1, "in_bin"_a = o.in_bin,
                            "position"_a = List3(sim.ObjectPosition(static_cast<int>(k))),
                            "orientation"_a = py::make_tuple(q.w(), q.x(), q.y(), q.z()),
                            "visible_fraction"_a = o.visible_fraction,
                            "modal_pixels"_a = o.modal_pixels,
                            "amodal_pixels"_a = o.amodal_pixels));
  }
  return py::dict("seed"_a = h.seed, "target"_a = h.target, "target_label"_a = h.target + 1,
                  "objects"_a = objects, "notes"_a = h.notes, "seconds"_a = h.timings.Total());
}

// depth, modal labels, RGB and (optionally) the amodal masks of a heap's current state
py::dict RenderDict(HeapSim& sim, Renderer& renderer, bool rgb, bool amodal) {
  py::dict d;
  Frame f;
  std::vector<cv::Mat> masks;
  {
    py::gil_scoped_release release;
    const Camera& cam = sim.scene().spec.camera;
    f = renderer.Render(sim.model(), sim.data(), cam,
                        kRenderDepth | kRenderModal | (rgb ? kRenderRgb : 0u));
    if (amodal) masks = renderer.RenderAmodal(sim.model(), sim.data(), cam);
  }
  d["depth"] = ImageArray(f.depth);
  d["modal"] = ImageArray(f.modal);
  if (rgb) d["rgb"] = ImageArray(f.rgb);
  if (amodal) {
    // one (K, H, W) uint8 stack, copied
    py::array_t<uint8_t> stack({static_cast<py::ssize_t>(masks.size()),
                                static_cast<py::ssize_t>(f.depth.rows),
                                static_cast<py::ssize_t>(f.depth.cols)});
    uint8_t* out = stack.mutable_data();
    for (const cv::Mat& m : masks) {
      std::memcpy(out, m.data, m.total());
      out += m.total();
    }
    d["amodal"] = stack;
  }
  return d;
}

// a generated heap with its simulation, for rendering and inspection. Move-only.
struct PyHeap {
  explicit PyHeap(HeapScene&& scene) : sim(std::move(scene)) {}
  HeapSim sim;
};

// mechsearch.bench: policies are names of built-in ones or (name, callable, pushes)
py::dict Bench(const ObjectSet& objects, const py::list& policies, const std::vector<int>& sizes,
               int heaps, uint64_t seed, int jobs, const py::object& config, const fs::path& out,
               bool resume, int shard_index, int shard_count, bool progress) {
  PolicyRegistry registry = PolicyRegistry::Builtin();
  BenchConfig c;
  std::vector<py::object> keep;  // the callables, alive until the study ends
  for (const py::handle& p : policies) {
    if (py::isinstance<py::str>(p)) {
      c.policies.push_back(registry.Find(p.cast<std::string>()).name);
      continue;
    }
    const py::tuple t = p.cast<py::tuple>();
    const std::string name = t[0].cast<std::string>();
    const bool pushes = t[2].cast<bool>();
    keep.push_back(py::reinterpret_borrow<py::object>(t[1]));
    PyObject* callable = keep.back().ptr();
    registry.Add({name, name, [callable, pushes, name] {
                    return std::make_unique<PythonPolicy>(callable, pushes, name);
                  }});
    c.policies.push_back(name);
  }
  c.sizes = sizes;
  c.heaps = heaps;
  c.seed = seed;
  c.workers = jobs;
  c.shard_index = shard_index;
  c.shard_count = shard_count;
  const SimulationConfig sc = ConfigOf(config);
  c.heap = sc.heap;
  c.trial = sc.trial;
  BenchResult r;
  {
    py::gil_scoped_release release;
    r = RunBench(
        objects, c, out, resume,
        [&](int done, int total) {
          if (progress) std::fprintf(stderr, "\rtrials %d/%d", done, total);
        },
        registry);
    if (progress) std::fprintf(stderr, "\n");
  }
  return py::dict("trials_total"_a = r.trials_total, "trials_run"_a = r.trials_run,
                  "trials_skipped"_a = r.trials_skipped, "heaps_failed"_a = r.heaps_failed,
                  "wall_s"_a = r.wall_s, "out"_a = out.string());
}

// the isolated importer's worker: $MECHSEARCH_IMPORT_WORKER, the installed one, or the
// build tree's
fs::path ImportWorker() {
  if (const char* env = std::getenv("MECHSEARCH_IMPORT_WORKER"); env && *env) return env;
  std::error_code ec;
  if (fs::exists(MECHSEARCH_INSTALLED_IMPORT_WORKER, ec)) return MECHSEARCH_INSTALLED_IMPORT_WORKER;
  return MECHSEARCH_BUILD_IMPORT_WORKER;
}

py::list ImportMeshes(const std::vector<fs::path>& files, const fs::path& out, double scale,
                      const std::string& units, double density, int max_hulls, double timeout_s,
                      const std::string& memory) {
  ImportOptions opt;
  opt.units = units == "mm"   ? LengthUnit::kMillimetre
              : units == "cm" ? LengthUnit::kCentimetre
              : units == "m"  ? LengthUnit::kMetre
                              : throw std::invalid_argument("units: '" + units + "' (mm, cm, m)");
  opt.scale = scale;
  opt.density = density;
  opt.max_hulls = max_hulls;
  ImportIsolation iso;
  iso.worker = ImportWorker();
  iso.timeout_s = timeout_s;
  iso.memory_bytes = ParseByteSize(memory);
  std::vector<ImportReport> reports;
  {
    py::gil_scoped_release release;
    RemoveStaleImportFolders();
    // the index keeps what the folder held, and gains each imported object
    std::vector<ObjectSummary> index;
    std::error_code ec;
    if (fs::exists(out / "objects.json", ec)) index = ObjectSet::Open(out).summaries();
    for (const fs::path& f : files) {
      ObjectSummary summary;
      reports.push_back(ImportMeshIsolated(f, opt, iso, out, summary));
      if (!reports.back().ok) continue;
      std::erase_if(index, [&](const ObjectSummary& s) { return s.name == summary.name; });
      index.push_back(summary);
    }
    fs::create_directories(out, ec);
    WriteIndex(out, index);
  }
  py::list l;
  for (const ImportReport& r : reports) {
    l.append(py::dict("file"_a = r.file, "ok"_a = r.ok, "error"_a = r.error, "cached"_a = r.cached,
                      "repaired"_a = r.repaired, "hull_count"_a = r.hull_count, "mass"_a = r.mass,
                      "seconds"_a = r.seconds));
  }
  return l;
}

// MuJoCo's warnings, kept for mujoco_warnings(): its handler is process-wide, so is this log
struct WarningLog {
  std::mutex mutex;
  std::vector<std::string> messages;
};
WarningLog& Warnings() {
  static WarningLog log;
  return log;
}
void MujocoWarning(const char* msg) {
  std::fprintf(stderr, "MuJoCo warning: %s\n", msg);
  std::lock_guard<std::mutex> lock(Warnings().mutex);
  Warnings().messages.emplace_back(msg);
}
// a MuJoCo error cannot be recovered from: say it and exit, as the CLI does
[[noreturn]] void MujocoError(const char* msg) {
  std::fprintf(stderr, "mechsearch: MuJoCo error: %s\n", msg);
  std::fflush(stderr);
  std::_Exit(1);
}

// configuration and seeds
void BindConfigAndSeeds(py::module_& m) {
  // configuration and seeds
  m.def(
      "default_config", [] { return ToPython(nlohmann::json(SimulationConfig{})); },
      "The whole default configuration (as `mechsearch config` prints it)");
  m.def(
      "resolve_config", [](const py::object& c) { return ToPython(nlohmann::json(ConfigOf(c))); },
      "A partial configuration over the defaults, checked; raises ValueError naming a bad key");
  m.def("heap_seed", &BenchHeapSeed, "seed"_a, "num_objects"_a, "index"_a,
        "The seed of heap `index` of size num_objects in a study of `seed`");
  m.def("trial_seed", &TrialSeed, "heap_seed"_a, "policy"_a,
        "The seed of a policy's trial on a heap, as the study draws it");
  m.def("policies", [] {
    py::list l;
    for (const SearchPolicyEntry& e : SearchPolicies())
      l.append(py::dict("name"_a = e.name, "title"_a = e.title, "pushes"_a = e.make()->pushes(),
                        "seed"_a = e.seed));
    return l;
  });
}

// object sets: open, generate, import
void BindObjectSets(py::module_& m) {
  // object sets
  py::class_<ObjectSet>(m, "ObjectSet")
      .def(py::init([](const fs::path& dir) { return ObjectSet::Open(dir); }), "dir"_a)
      .def_static(
          "builtin",
          [] {
            fs::path dir;
            {
              py::gil_scoped_release release;
              dir = BuiltinObjectSetDir();
            }
            return ObjectSet::Open(dir);
          },
          "The built-in set (1600 procedural objects), generated once into the user cache")
      .def_property_readonly("dir", &ObjectSet::dir)
      .def("__len__", &ObjectSet::size)
      .def_property_readonly("names",
                             [](const ObjectSet& s) {
                               std::vector<std::string> n;
                               for (const ObjectSummary& o : s.summaries()) n.push_back(o.name);
                               return n;
                             })
      .def_property_readonly(
          "summaries",
          [](const ObjectSet& s) {
            py::list l;
            for (const ObjectSummary& o : s.summaries())
              l.append(py::dict("name"_a = o.name, "family"_a = o.family, "source"_a = o.source,
                                "mass"_a = o.mass, "longest_side"_a = o.longest_side,
                                "hull_count"_a = o.hull_count));
            return l;
          })
      .def("content_hash", &ObjectSet::ContentHash, py::call_guard<py::gil_scoped_release>());
  m.def(
      "generate_objects",
      [](const fs::path& dir, int count, uint64_t seed, int workers) {
        if (count < 1 || count > 1000000) throw std::invalid_argument("count must be 1..1000000");
        {
          py::gil_scoped_release release;
          GenerateObjectSet(dir, count, seed, workers);
        }
        return ObjectSet::Open(dir);
      },
      "dir"_a, "count"_a, "seed"_a = 0, "workers"_a = 0);
  m.def("import_meshes", &ImportMeshes, "files"_a, "out"_a, "scale"_a = 1.0, "units"_a = "m",
        "density"_a = 500.0, "max_hulls"_a = 16, "timeout_s"_a = 60.0, "memory"_a = "4G");
}

// rendering and heaps
void BindHeaps(py::module_& m) {
  // rendering and heaps
  py::class_<Renderer>(m, "Renderer",
                       "An offscreen EGL renderer; use it on the thread that made it")
      .def(py::init<>(), py::call_guard<py::gil_scoped_release>());
  py::class_<PyHeap>(m, "Heap")
      .def_property_readonly("info", [](const PyHeap& h) { return HeapDict(h.sim); })
      .def(
          "render",
          [](PyHeap& h, Renderer& r, bool rgb, bool amodal) {
            return RenderDict(h.sim, r, rgb, amodal);
          },
          "renderer"_a, "rgb"_a = true, "amodal"_a = false);
  m.def(
      "generate_heap",
      [](const ObjectSet& objects, int num_objects, uint64_t seed, const py::object& config,
         Renderer& renderer) {
        SimulationConfig c = ConfigOf(config);
        if (num_objects < 1 || num_objects > kMaxHeapObjects)
          throw std::invalid_argument("num_objects must be 1.." + std::to_string(kMaxHeapObjects));
        c.heap.num_objects = num_objects;
        py::gil_scoped_release release;
        HeapGenerator g(objects, c.heap);
        return std::make_unique<PyHeap>(g.Generate(seed, renderer));
      },
      "objects"_a, "num_objects"_a, "seed"_a, "config"_a = py::none(), "renderer"_a);
}

// the planners on a given depth image and mask
void BindPlanners(py::module_& m) {
  // the planners on a given depth image and mask
  m.def(
      "plan",
      [](const py::handle& primitive, const py::array& depth, const py::array& mask,
         const py::object& config, uint64_t seed) {
        const Primitive p = PrimitiveOf(primitive);
        const SimulationConfig c = ConfigOf(config);
        cv::Mat d = ArrayImage(depth, CV_32F, 1, "depth");
        cv::Mat k = ArrayImage(mask, CV_8U, 1, "mask");
        if (d.size() != k.size()) throw std::invalid_argument("mask: not the size of depth");
        if (d.cols != c.heap.camera.width || d.rows != c.heap.camera.height)
          throw std::invalid_argument("depth: not the configured camera's size");
        if (!cv::checkRange(d)) throw std::invalid_argument("depth: has NaN or infinite values");
        cv::Mat binary = k > 0, labels;
        binary.convertTo(labels, CV_16U, 1.0 / 255.0);
        Action a;
        {
          py::gil_scoped_release release;
          const Observation obs =
              MakeObservation(d, cv::Mat(), labels, c.heap.camera, c.heap.bin, 0);
          a = MakePlanner(p, c.heap.tools, c.trial.planner)->Plan(obs, k, seed);
        }
        return ActionDict(a, 1);
      },
      "primitive"_a, "depth"_a, "mask"_a, "config"_a = py::none(), "seed"_a = 0);
}

// the environment's core: an episode, its state and what it observes
py::class_<Episode> BindEpisode(py::module_& m) {
  py::class_<Episode> episode(m, "Episode");
  episode
      .def(py::init([](const ObjectSet& objects, const py::object& config, int num_objects) {
             SimulationConfig c = ConfigOf(config);
             py::gil_scoped_release release;
             return std::make_unique<Episode>(objects, std::move(c), num_objects);
           }),
           "objects"_a, "config"_a, "num_objects"_a)
      .def("reset", &Episode::Reset, "heap_seed"_a, "trial_seed"_a,
           py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("started", &Episode::started)
      .def_property_readonly("done", [](Episode& e) { return e.trial().done(); })
      .def_property_readonly("actions", [](Episode& e) { return e.trial().actions(); })
      .def_property_readonly("max_actions", [](Episode& e) { return e.trial().max_actions(); })
      .def_property_readonly("consecutive_pushes",
                             [](Episode& e) { return e.trial().consecutive_pushes(); })
      .def_property_readonly("heap_seed", &Episode::heap_seed)
      .def_property_readonly("heap", [](Episode& e) { return HeapDict(e.sim()); })
      .def_property_readonly("config", [](const Episode& e) { return ToPython(e.config()); })
      .def("observation",
           [](Episode& e) {
             const Observation* obs = nullptr;
             {
               py::gil_scoped_release release;
               obs = &e.trial().observation();
             }
             return ObservationDict(*obs);
           })
      .def("object_of_label", [](Episode& e, int label) { return e.trial().ObjectOfLabel(label); })
      .def("labels", [](Episode& e) { return e.trial().observation().Labels(); });
  return episode;
}

// the episode's decisions: plan, select, prioritize, step, end, and what it shows
void BindEpisodeDecisions(py::class_<Episode>& episode) {
  episode
      .def("plan",
           [](Episode& e, const py::handle& primitive, int label) {
             const Primitive p = PrimitiveOf(primitive);
             Action a;
             {
               py::gil_scoped_release release;
               a = e.Plan(p, label);
             }
             return ActionDict(a, label);
           })
      .def("select",
           [](Episode& e, const std::vector<int>& priority, bool pushes) {
             Decision d;
             {
               py::gil_scoped_release release;
               d = e.Select(priority, pushes);
             }
             if (!d.act)
               return py::dict("primitive"_a = "stop", "reason"_a = d.reason,
                               "push_limit"_a = d.stop == StopReason::kPushLimit);
             return ActionDict(d.action, d.label);
           })
      .def("prioritize", &Episode::Prioritize, "policy"_a, py::call_guard<py::gil_scoped_release>())
      .def("step",
           [](Episode& e, const py::dict& action) {
             SearchTrial& trial = e.trial();
             if (trial.done()) throw std::logic_error("the trial is over: call reset()");
             const Decision d = DecisionOf(e, action);
             const ActionRecord* a = nullptr;
             {
               py::gil_scoped_release release;
               a = trial.Apply(d);
             }
             const nlohmann::json record = TrialToJson(trial.record());
             py::dict out("done"_a = trial.done(), "end"_a = TrialEndName(trial.record().end),
                          "reason"_a = trial.record().reason);
             out["action"] = a ? ToPython(record["actions"].back()) : py::object(py::none());
             return out;
           })
      .def("end", [](Episode& e,
                     const std::string& reason) { e.trial().End(TrialEnd::kNoAction, reason); })
      .def("record",
           [](Episode& e) {
             TrialRecord t = e.trial().record();
             t.num_objects = e.num_objects();
             t.heap_seed = e.heap_seed();
             t.heap_s = e.heap_seconds();
             return ToPython(TrialToJson(t));
           })
      .def("render_rgb",
           [](Episode& e) {
             cv::Mat rgb;
             {
               py::gil_scoped_release release;
               rgb = e.RenderRgb();
             }
             return ImageArray(rgb);
           })
      .def(
          "render",
          [](Episode& e, bool rgb, bool amodal) {
            return RenderDict(e.sim(), e.renderer(), rgb, amodal);
          },
          "rgb"_a = true, "amodal"_a = false);
}

// the study over Python policies, and what policies compute
void BindStudyAndOrders(py::module_& m) {
  // the study over Python policies
  m.def("bench", &Bench, "objects"_a, "policies"_a, "sizes"_a, "heaps"_a, "seed"_a, "jobs"_a,
        "config"_a, "out"_a, "resume"_a, "shard_index"_a, "shard_count"_a, "progress"_a);
  // where a remembered action falls now
  m.def(
      "label_at",
      [](const py::array_t<uint16_t, py::array::c_style>& labels, const py::array& intrinsics,
         const py::array& camera_pose, const py::handle& world) {
        if (labels.ndim() != 2) throw std::invalid_argument("labels: expected (H, W)");
        Observation obs;
        // a header over the array's pixels, read only here
        obs.labels = cv::Mat(static_cast<int>(labels.shape(0)), static_cast<int>(labels.shape(1)),
                             CV_16UC1, const_cast<uint16_t*>(labels.data()));
        obs.camera = CameraOf(intrinsics, camera_pose, obs.labels.size());
        return obs.LabelAt(Vector3(world, "world"));
      },
      "labels"_a, "intrinsics"_a, "camera_pose"_a, "world"_a,
      "The label at the pixel a world point projects to (0: none), as the C++ policies find it");
  // Occluders-First's order of an observation (for ablations in Python)
  m.def(
      "occluders_first_order",
      [](const py::dict& obs, bool near, double radius, double margin) {
        auto get = [&](const char* key) -> py::object {
          if (!obs.contains(key)) throw std::invalid_argument(std::string("obs: no '") + key + "'");
          return obs[key];
        };
        cv::Mat depth = ArrayImage(get("depth"), CV_32F, 1, "depth");
        cv::Mat labels = ArrayImage(get("labels"), CV_16U, 1, "labels");
        if (depth.size() != labels.size())
          throw std::invalid_argument("labels: not the size of depth");
        if (!(radius > 0) || !std::isfinite(margin))
          throw std::invalid_argument("radius must be positive and margin finite");
        const Camera camera = CameraOf(get("intrinsics"), get("camera_pose"), depth.size());
        const int target = get("target_label").cast<int>();
        py::gil_scoped_release release;
        // the order reads depth, labels and world points, not normals: those are not made
        Observation o;
        o.depth = depth, o.labels = labels, o.camera = camera, o.target_label = target;
        o.points = WorldPointImage(depth, camera);
        return OccludersFirstOrder(o, {radius, margin}, near);
      },
      "obs"_a, "near"_a = true, "radius"_a = OccluderParams{}.radius,
      "margin"_a = OccluderParams{}.margin,
      "Occluders-First's order of a policy observation: the visible target, the objects that "
      "cover it, then (near) those within radius of it, then the rest by visible area");
}

// images for people, and a study's trials
void BindImagesAndTrials(py::module_& m) {
  // images for people
  m.def(
      "write_png",
      [](const fs::path& path, const py::array& image) {
        const bool colour = image.ndim() == 3;
        const bool wide = image.dtype().is(py::dtype::of<uint16_t>());
        WritePng(path, ArrayImage(image, wide ? CV_16U : CV_8U, colour ? 3 : 1, "image"));
      },
      "path"_a, "image"_a, "Writes a uint8 or uint16 image (H, W) or RGB (H, W, 3) as PNG");
  m.def(
      "colorize_depth",
      [](const py::array& depth) {
        return ImageArray(ColorizeDepth(ArrayImage(depth, CV_32F, 1, "depth")));
      },
      "A false-colour RGB view of a depth image (near = warm)");
  m.def(
      "colorize_labels",
      [](const py::array& labels) {
        return ImageArray(ColorizeLabels(ArrayImage(labels, CV_16U, 1, "labels")));
      },
      "A distinct colour per id (0 stays black)");
  m.def("read_trials", [](const fs::path& file) {
    py::list l;
    for (const TrialRecord& t : ReadTrials(file)) l.append(ToPython(TrialToJson(t)));
    return l;
  });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "mechsearch's C++ core (use the mechsearch package, not this module)";
  m.attr("__version__") = CodeVersion();
  mju_user_warning = MujocoWarning;
  mju_user_error = MujocoError;
  m.def(
      "mujoco_warnings",
      [] {
        std::lock_guard<std::mutex> lock(Warnings().mutex);
        return std::exchange(Warnings().messages, {});
      },
      "MuJoCo's warnings since the last call (they are also printed on stderr)");

  BindConfigAndSeeds(m);
  BindObjectSets(m);
  BindHeaps(m);
  BindPlanners(m);
  py::class_<Episode> episode = BindEpisode(m);
  BindEpisodeDecisions(episode);
  BindStudyAndOrders(m);
  BindImagesAndTrials(m);
  BindStatistics(m);
  BindCommands(m);
}

}  // namespace mechsearch::python
