// Heap generation (seed, appendix IX-C): sample, drop one by one, settle, pick the target.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/renderer.h"
#include "mechsearch/sim/scene.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {

// the most objects a heap may hold
inline constexpr int kMaxHeapObjects = 60;

// parameters of the drop protocol; defaults follow the authors' public heap generator.
struct HeapConfig {
  int num_objects = 15;
  BinSpec bin;
  Camera camera = OverheadCamera();
  PhysicsOptions physics;
  ToolSpec tools;               // the robot's tools, compiled into every heap's scene
  double drop_height = 0.2;     // m above the bin floor (raised to clear the heap)
  double center_range = 0.1;    // heap centre uniform within +-range of the bin centre, m
  double offset_range = 0.025;  // per-object planar offset within +-range, m
  double rest_linear = 0.005;   // m/s: at rest below this
  double rest_angular = 0.1;    // rad/s
  // the drops (docs/physics_settings.md): each object falls, and the next follows once the
  // heap is quiet or the drop time is up. Drop times count from the release at the drop
  // height; a fall taken in closed form counts as time passed, though the heap below is
  // not stepped during it (it was quiet, or capped, when the object was released)
  double min_drop_time = 0.1;    // s after a release before the next drop may follow
  double max_drop_time = 0.4;    // s after a release at most before the next drop
  double quiet_factor = 3.0;     // the next drop waits until speeds < factor x rest thresholds
  double max_settle_time = 3.0;  // s simulated for the final settle
  // the fall from the drop height to just above the heap (its top plus the object's
  // bounding radius) touches nothing and is set in closed form instead of stepped
  bool closed_form_fall = true;
  double max_speed = 10.0;        // m/s: faster is a blow-up
  double max_penetration = 0.01;  // m: deeper resting contact is a blow-up
  int max_attempts = 4;           // a blown-up heap is retried with a derived seed
  // kg: an object heavier than this enters the heap lightened to it, density and inertia
  // scaled alike (CapMass: a uniformly lighter solid of the same shape); 0: the
  // set's masses. The robot the physical mode models, an ABB YuMi, carries at most 0.5 kg
  // per arm (ABB's IRB 14000 product specification), so its objects weighed no more
  // (docs/physical_mode.md). The seed simulator refuses it: its grasp tables use the set's
  // masses
  double max_object_mass = 0.0;
};
MECHSEARCH_DECLARE_JSON(HeapConfig);

// one sampled object and where it ended up.
struct HeapObject {
  int set_index = -1;
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector2d drop_xy = Eigen::Vector2d::Zero();  // where it was dropped, m (bin frame)
  bool in_bin = true;  // false: it left the workspace and was removed
  int modal_pixels = 0;
  int amodal_pixels = 0;
  double visible_fraction = 0;  // modal / amodal pixels
};

// wall-clock cost of each phase, seconds
struct HeapTimings {
  double load = 0, build = 0, compile = 0, settle = 0, render = 0;
  int steps = 0;
  double Total() const { return load + build + compile + settle + render; }
};

// a settled heap: a pure function of (object set, seed, config). Copyable, movable.
struct Heap {
  uint64_t seed = 0;
  int attempt = 0;  // the attempts that blew up before this one (each retried, derived seed)
  std::vector<HeapObject> objects;
  int target = -1;                 // index into objects
  std::vector<std::string> notes;  // removed objects, retried blow-ups, warnings, in words
  // final settles that reached max_settle_time with the heap still moving (kept as is),
  // over every attempt that counted: this one and those that blew up
  int settle_caps = 0;
  HeapTimings timings;
};

// one object of a drop plan: which object, where over the bin and how turned.
struct HeapDrop {
  int set_index = -1;
  std::string name;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // planar drop position, m (bin frame)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// the sampled inputs of one heap attempt, in drop order; the drop height follows the heap
// as it grows (DropHeight), so it is not part of the plan.
struct HeapDropPlan {
  uint64_t seed = 0;
  int attempt = 0;
  std::vector<HeapDrop> drops;
};

// the sampling of HeapGenerator, a pure function of its arguments: N distinct objects, a
// heap centre, offsets and uniform orientations; attempt > 0 draws from a derived seed.
// Other engines drop the same plan (issue 7). Throws std::invalid_argument on a bad N.
HeapDropPlan PlanHeapDrop(const ObjectSet& objects, const HeapConfig& config, uint64_t seed,
                          int attempt);

// spawn height of an object of bounding radius `radius` over a heap whose highest point
// is `heap_top` (m above the floor): the drop height, raised to clear the heap
double DropHeight(const HeapConfig& config, double heap_top, double radius);

// where a drop's stepping starts. The fall from the spawn height (DropHeight) to just above
// the heap touches nothing, so with config.closed_form_fall it is taken in closed form: the
// object starts at `z` falling at gravity x fallen_s. Without it, z is the spawn height and
// fallen_s 0. Every engine drops by this rule (issue 7).
struct DropStart {
  double z = 0.0;         // m above the floor
  double fallen_s = 0.0;  // s of free fall already taken
};
DropStart StartOfDrop(const HeapConfig& config, double heap_top, double radius, double gravity);

// a heap with its live simulation, ready to render or act on. Move-only.
struct HeapScene {
  Heap heap;
  SceneSpec spec;
  std::vector<ObjectModel> models;  // the sampled objects (spec points into these)
  std::optional<World> world;
};

// object `index` of the set as a heap of `config` holds it: loaded, and lightened to
// config.max_object_mass (CapMass). Every engine's heap generator loads its objects so.
ObjectModel LoadHeapObject(const ObjectSet& objects, int index, const HeapConfig& config);

// a generated heap with what rebuilds its scene bit for bit: the contact buffers its
// successful attempt compiled with and its world's settled state. What a heap store keeps
// (sim/heap_store.h). Copyable, movable.
struct SettledHeap {
  Heap heap;             // as generated (a rebuilt heap's timings are those of its rebuilding)
  int buffer_scale = 1;  // the contact buffers the successful attempt compiled with
  WorldState state;      // the settled world before its last mj_forward
};

// generates heaps from one object set; keeps loaded objects in memory. Not thread-safe:
// use one generator (and one Renderer) per worker thread. Knows nothing of a store: a
// StoredHeapGenerator (sim/heap_store.h) wraps it to keep and reload its heaps.
class HeapGenerator {
 public:
  HeapGenerator(const ObjectSet& objects, HeapConfig config);

  // samples, drops and settles a heap, and picks the target with `renderer`; with `settled`,
  // also fills it with what Rebuild needs. Throws std::runtime_error when every attempt blew up.
  HeapScene Generate(uint64_t seed, Renderer& renderer, SettledHeap* settled = nullptr);

  // the scene of a heap this generator made for `seed` (as Generate filled `settled`): the
  // same model and state bit for bit, its timings those of the rebuilding (no steps).
  // nullopt when `settled` is not that heap (*problem says why): other objects than the
  // seed's drop plan, or a state that does not fit the model.
  std::optional<HeapScene> Rebuild(uint64_t seed, SettledHeap settled, std::string* problem);

  const HeapConfig& config() const { return config_; }
  const ObjectSet& objects() const { return objects_; }

 private:
  const ObjectModel& Model(int index);
  enum class Outcome { kOk, kBlowUp, kBufferFull };
  // loads the plan's objects and compiles their parked scene into out (models, spec, world,
  // the load, build and compile timings): what a generated and a rebuilt heap share
  void CompileParkedScene(const HeapDropPlan& plan, int buffer_scale, HeapScene& out);
  // one attempt with contact buffers scaled by buffer_scale; a blow-up adds a note.
  // `settled`: the world's state before the last mj_forward, for a store
  Outcome TryGenerate(uint64_t seed, int attempt, int buffer_scale, HeapScene& out,
                      WorldState& settled);

  const ObjectSet& objects_;
  HeapConfig config_;
  std::map<int, ObjectModel> cache_;
};

// a scene of given objects at given poses (no drop, no settling): for hand-made test
// scenes and for restoring a saved heap. Positions and orientations must match models.
HeapScene SceneFromPoses(std::vector<ObjectModel> models,
                         const std::vector<Eigen::Vector3d>& positions,
                         const std::vector<Eigen::Quaterniond>& orientations,
                         const HeapConfig& config = {});

// generates one heap per seed on `workers` threads, each with its own generator, MuJoCo
// data and GL context. The result is in seed order and identical for any worker count.
// A heap that fails every attempt is returned with target -1 and the reason in its notes.
// progress(done, total) is called from the calling thread.
std::vector<Heap> GenerateHeaps(const ObjectSet& objects, const HeapConfig& config,
                                const std::vector<uint64_t>& seeds, int workers,
                                const std::function<void(int, int)>& progress = {});

// the state vector address of object k in a compiled heap
int ObjectQposAddress(const mjModel* m, int k);
int ObjectDofAddress(const mjModel* m, int k);

// fills modal/amodal counts and visible fractions, and chooses the target: the object
// with the smallest modal/amodal area ratio (the least visible), ties to the lower index.
void ChooseTarget(Heap& heap, const cv::Mat& modal, const std::vector<cv::Mat>& amodal);

}  // namespace mechsearch
