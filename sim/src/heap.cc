#include "mechsearch/sim/heap.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "mechsearch/base/random.h"
#include "mechsearch/base/worker_pool.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// how far above the heap's top an object's bounding sphere starts its drop, m
constexpr double kDropClearance = 0.01;

// where an object waits before its drop: far from the bin and from each other
Eigen::Vector3d ParkingSpot(int k) { return {20.0 + 2.0 * k, 20.0, 1.0}; }

// a uniformly random rotation (normalised 4D Gaussian)
Eigen::Quaterniond RandomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  return q.normalized();
}

void SetPose(const mjModel* m, mjData* d, int k, const Eigen::Vector3d& p,
             const Eigen::Quaterniond& q) {
  mjtNum* qpos = d->qpos + ObjectQposAddress(m, k);
  qpos[0] = p.x(), qpos[1] = p.y(), qpos[2] = p.z();
  qpos[3] = q.w(), qpos[4] = q.x(), qpos[5] = q.y(), qpos[6] = q.z();
  mju_zero(d->qvel + ObjectDofAddress(m, k), 6);
}

bool AtRest(const mjModel* m, const mjData* d, int k, double lin, double ang) {
  const mjtNum* v = d->qvel + ObjectDofAddress(m, k);
  return mju_norm3(v) < lin && mju_norm3(v + 3) < ang;
}

// ---------------------------------------------------------------- one attempt

// the parked scene of an attempt: every object at its parking spot in its drop
// orientation, contact buffers sized from the collision parts (grown when a heap
// overflows them)
void SetUpParkedScene(const HeapConfig& cfg, const HeapDropPlan& plan, int buffer_scale,
                      HeapScene& out) {
  out.spec.bin = cfg.bin;
  out.spec.camera = cfg.camera;
  out.spec.physics = cfg.physics;
  out.spec.tools = cfg.tools;
  int hulls = 0;
  for (const ObjectModel& model : out.models) hulls += static_cast<int>(model.hulls.size());
  if (out.spec.physics.nconmax <= 0) out.spec.physics.nconmax = buffer_scale * (40 + 4 * hulls);
  if (out.spec.physics.njmax <= 0) {
    out.spec.physics.njmax = ConstraintRowsPerContact(out.spec.physics) * out.spec.physics.nconmax;
  }
  for (int k = 0; k < cfg.num_objects; ++k) {
    out.spec.objects.push_back({&out.models[static_cast<size_t>(k)], ParkingSpot(k),
                                plan.drops[static_cast<size_t>(k)].orientation});
  }
}

// the live simulation of one attempt, and why it failed when it did
struct DropRun {
  DropRun(const HeapConfig& config, const HeapDropPlan& drop_plan, HeapScene& out)
      : cfg(config),
        plan(drop_plan),
        models(out.models),
        heap(out.heap),
        world(*out.world),
        m(world.model()),
        d(world.data()) {}

  const HeapConfig& cfg;
  const HeapDropPlan& plan;
  const std::vector<ObjectModel>& models;
  Heap& heap;
  World& world;
  const mjModel* m;
  mjData* d;
  std::string failure;
  bool buffer_full = false;

  const Eigen::Quaterniond& Rotation(int k) const {
    return plan.drops[static_cast<size_t>(k)].orientation;
  }
};

// one physics step with the parked objects held still; false on a blow-up
bool StepHoldingParked(DropRun& run, int dropped) {
  const HeapConfig& cfg = run.cfg;
  const mjModel* m = run.m;
  mjData* d = run.d;
  mj_step(m, d);
  ++run.heap.timings.steps;
  for (int k = dropped; k < cfg.num_objects; ++k) SetPose(m, d, k, ParkingSpot(k), run.Rotation(k));
  run.buffer_full =
      d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0;
  for (const std::string& w : run.world.TakeWarnings()) {
    run.failure = w;
    return false;
  }
  for (int k = 0; k < dropped; ++k) {
    const mjtNum* v = d->qvel + ObjectDofAddress(m, k);
    if (!std::isfinite(mju_norm3(v)) || mju_norm3(v) > cfg.max_speed) {
      run.failure =
          "object " + run.heap.objects[static_cast<size_t>(k)].name + " reached an exploding speed";
      return false;
    }
  }
  return true;
}

// true when the first `dropped` objects move slower than lin (m/s) and ang (rad/s)
bool AllAtRest(const DropRun& run, int dropped, double lin, double ang) {
  for (int k = 0; k < dropped; ++k) {
    if (!AtRest(run.m, run.d, k, lin, ang)) return false;
  }
  return true;
}

// highest point of the heap so far, to spawn the next object above it
double HeapTop(const DropRun& run, int dropped) {
  double top = 0.0;
  for (int k = 0; k < dropped; ++k) {
    double z = run.d->qpos[ObjectQposAddress(run.m, k) + 2] +
               run.models[static_cast<size_t>(k)].BoundingRadius();
    top = std::max(top, z);
  }
  return top;
}

// drop one by one: each waits until the heap is at rest or its time is up; false on a
// blow-up
bool DropObjects(DropRun& run) {
  const HeapConfig& cfg = run.cfg;
  const double dt = run.m->opt.timestep;
  bool ok = true;
  for (int k = 0; k < cfg.num_objects && ok; ++k) {
    const double radius = run.models[static_cast<size_t>(k)].BoundingRadius();
    const double top = HeapTop(run, k);
    const Eigen::Vector2d& xy = run.plan.drops[static_cast<size_t>(k)].xy;
    // the fall down to just above the heap touches nothing: take it in closed form
    const double g = std::abs(run.m->opt.gravity[2]);
    const DropStart drop = StartOfDrop(cfg, top, radius, g);
    const double fallen = drop.fallen_s;  // s of fall not stepped
    SetPose(run.m, run.d, k, {xy.x(), xy.y(), drop.z}, run.Rotation(k));
    if (fallen > 0) run.d->qvel[ObjectDofAddress(run.m, k) + 2] = -g * fallen;
    mj_forward(run.m, run.d);
    const int max_steps = static_cast<int>(std::ceil((cfg.max_drop_time - fallen) / dt));
    for (int s = 0; s < max_steps && ok; ++s) {
      ok = StepHoldingParked(run, k + 1);
      // the next object drops once the heap is quiet (quiet_factor x the rest thresholds)
      if (ok && fallen + s * dt > cfg.min_drop_time &&
          AllAtRest(run, k + 1, cfg.quiet_factor * cfg.rest_linear,
                    cfg.quiet_factor * cfg.rest_angular)) {
        break;
      }
    }
  }
  return ok;
}

// final settle of the whole heap, up to the settle cap; false on a blow-up
bool SettleHeap(DropRun& run, bool& rested) {
  const HeapConfig& cfg = run.cfg;
  const int settle_steps = static_cast<int>(std::ceil(cfg.max_settle_time / run.m->opt.timestep));
  bool ok = true;
  for (int s = 0; s < settle_steps && ok; ++s) {
    if (AllAtRest(run, cfg.num_objects, cfg.rest_linear, cfg.rest_angular)) {
      rested = true;
      break;
    }
    ok = StepHoldingParked(run, cfg.num_objects);
  }
  return ok;
}

// names the fastest object of a heap still moving, so a user can see what kept moving
std::string StillMovingNote(const DropRun& run, uint64_t seed) {
  const HeapConfig& cfg = run.cfg;
  int worst = 0;
  double worst_lin = 0, worst_ang = 0;
  for (int k = 0; k < cfg.num_objects; ++k) {
    const mjtNum* v = run.d->qvel + ObjectDofAddress(run.m, k);
    if (mju_norm3(v) / cfg.rest_linear + mju_norm3(v + 3) / cfg.rest_angular >
        worst_lin / cfg.rest_linear + worst_ang / cfg.rest_angular) {
      worst = k, worst_lin = mju_norm3(v), worst_ang = mju_norm3(v + 3);
    }
  }
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "seed %llu: heap still moving after the %.1f s settle cap (%s at %.4f m/s, %.3f "
                "rad/s); kept as is",
                static_cast<unsigned long long>(seed), cfg.max_settle_time,
                run.heap.objects[static_cast<size_t>(worst)].name.c_str(), worst_lin, worst_ang);
  return buf;
}

// a resting contact deeper than the limit means the solver lost the heap
bool PenetrationWithinLimit(DropRun& run) {
  const mjData* d = run.d;
  for (int c = 0; c < d->ncon; ++c) {
    if (d->contact[c].dist < -run.cfg.max_penetration) {
      run.failure =
          "penetration of " + std::to_string(-d->contact[c].dist * 1000) + " mm after settling";
      return false;
    }
  }
  return true;
}

// objects outside the bin's inner volume left the workspace: remove them
void RemoveEscapedObjects(DropRun& run) {
  const HeapConfig& cfg = run.cfg;
  const double hx = cfg.bin.InnerHalfX(), hy = cfg.bin.InnerHalfY();
  for (int k = 0; k < cfg.num_objects; ++k) {
    const mjtNum* q = run.d->qpos + ObjectQposAddress(run.m, k);
    HeapObject& o = run.heap.objects[static_cast<size_t>(k)];
    o.in_bin =
        std::abs(q[0]) < hx && std::abs(q[1]) < hy && q[2] > -0.005 && q[2] < cfg.bin.height + 0.15;
    if (!o.in_bin) {
      run.heap.notes.push_back("object " + o.name + " left the workspace and was removed");
      SetPose(run.m, run.d, k, ParkingSpot(k), run.Rotation(k));
    }
  }
}

// the settled pose of every object
void RecordFinalPoses(DropRun& run) {
  for (int k = 0; k < run.cfg.num_objects; ++k) {
    const mjtNum* q = run.d->qpos + ObjectQposAddress(run.m, k);
    HeapObject& o = run.heap.objects[static_cast<size_t>(k)];
    o.position = {q[0], q[1], q[2]};
    o.orientation = Eigen::Quaterniond(q[3], q[4], q[5], q[6]);
  }
}

}  // namespace

int ObjectQposAddress(const mjModel* m, int k) {
  int joint = mj_name2id(m, mjOBJ_JOINT, (ObjectBodyName(k) + "_joint").c_str());
  if (joint < 0) throw std::out_of_range("no object " + std::to_string(k) + " in the model");
  return m->jnt_qposadr[joint];
}

int ObjectDofAddress(const mjModel* m, int k) {
  int joint = mj_name2id(m, mjOBJ_JOINT, (ObjectBodyName(k) + "_joint").c_str());
  if (joint < 0) throw std::out_of_range("no object " + std::to_string(k) + " in the model");
  return m->jnt_dofadr[joint];
}

void ChooseTarget(Heap& heap, const cv::Mat& modal, const std::vector<cv::Mat>& amodal) {
  // modal pixel counts per label
  std::vector<int> modal_count(heap.objects.size() + 1, 0);
  for (int r = 0; r < modal.rows; ++r) {
    const uint16_t* row = modal.ptr<uint16_t>(r);
    for (int c = 0; c < modal.cols; ++c) {
      if (row[c] > 0 && row[c] <= heap.objects.size()) ++modal_count[row[c]];
    }
  }
  heap.target = -1;
  double best = 2.0;
  for (size_t k = 0; k < heap.objects.size(); ++k) {
    HeapObject& o = heap.objects[k];
    o.modal_pixels = modal_count[k + 1];
    o.amodal_pixels = k < amodal.size() ? cv::countNonZero(amodal[k]) : 0;
    o.visible_fraction =
        o.amodal_pixels > 0 ? static_cast<double>(o.modal_pixels) / o.amodal_pixels : 0.0;
    if (!o.in_bin || o.amodal_pixels == 0) continue;
    if (o.visible_fraction < best) {
      best = o.visible_fraction;
      heap.target = static_cast<int>(k);
    }
  }
}

HeapDropPlan PlanHeapDrop(const ObjectSet& objects, const HeapConfig& config, uint64_t seed,
                          int attempt) {
  const HeapConfig& cfg = config;
  if (cfg.num_objects <= 0 || static_cast<size_t>(cfg.num_objects) > objects.size()) {
    throw std::invalid_argument("num-objects must be between 1 and the set size (" +
                                std::to_string(objects.size()) + ")");
  }
  HeapDropPlan plan;
  plan.seed = seed;
  plan.attempt = attempt;
  Rng rng(attempt == 0 ? seed : DeriveSeed(seed, 1000 + static_cast<uint64_t>(attempt)));
  // sample N distinct objects (partial Fisher-Yates) and their drop poses
  std::vector<int> order(objects.size());
  std::iota(order.begin(), order.end(), 0);
  for (int k = 0; k < cfg.num_objects; ++k) {
    size_t j = static_cast<size_t>(k) + rng.Index(order.size() - static_cast<size_t>(k));
    std::swap(order[static_cast<size_t>(k)], order[j]);
  }
  const Eigen::Vector2d centre(rng.Uniform(-cfg.center_range, cfg.center_range),
                               rng.Uniform(-cfg.center_range, cfg.center_range));
  for (int k = 0; k < cfg.num_objects; ++k) {
    HeapDrop drop;
    drop.xy = centre + Eigen::Vector2d(rng.Uniform(-cfg.offset_range, cfg.offset_range),
                                       rng.Uniform(-cfg.offset_range, cfg.offset_range));
    drop.orientation = RandomRotation(rng);
    drop.set_index = order[static_cast<size_t>(k)];
    drop.name = objects.summaries()[static_cast<size_t>(drop.set_index)].name;
    plan.drops.push_back(std::move(drop));
  }
  return plan;
}

double DropHeight(const HeapConfig& config, double heap_top, double radius) {
  return std::max(config.drop_height, heap_top + radius + kDropClearance);
}

DropStart StartOfDrop(const HeapConfig& config, double heap_top, double radius, double gravity) {
  DropStart start{DropHeight(config, heap_top, radius), 0.0};
  const double clear = heap_top + radius + kDropClearance;
  if (config.closed_form_fall && start.z > clear && gravity > 0)
    start = {clear, std::sqrt(2.0 * (start.z - clear) / gravity)};
  return start;
}

HeapGenerator::HeapGenerator(const ObjectSet& objects, HeapConfig config)
    : objects_(objects), config_(std::move(config)) {
  if (config_.num_objects <= 0 || static_cast<size_t>(config_.num_objects) > objects_.size()) {
    throw std::invalid_argument("num-objects must be between 1 and the set size (" +
                                std::to_string(objects_.size()) + ")");
  }
}

ObjectModel LoadHeapObject(const ObjectSet& objects, int index, const HeapConfig& config) {
  ObjectModel model = objects.Load(static_cast<size_t>(index));
  CapMass(model, config.max_object_mass);
  return model;
}

const ObjectModel& HeapGenerator::Model(int index) {
  auto it = cache_.find(index);
  if (it == cache_.end())
    it = cache_.emplace(index, LoadHeapObject(objects_, index, config_)).first;
  return it->second;
}

std::optional<HeapScene> HeapGenerator::Rebuild(uint64_t seed, SettledHeap settled,
                                                std::string* problem) {
  auto refuse = [&](const std::string& why) -> std::optional<HeapScene> {
    if (problem) *problem = why;
    return std::nullopt;
  };
  // the heap must be the one this seed's drop plan starts
  const HeapDropPlan plan = PlanHeapDrop(objects_, config_, seed, settled.heap.attempt);
  bool same = settled.heap.seed == seed && settled.heap.objects.size() == plan.drops.size();
  for (size_t k = 0; same && k < plan.drops.size(); ++k)
    same = settled.heap.objects[k].set_index == plan.drops[k].set_index;
  if (!same) return refuse("not the heap of its drop plan");
  // the same model as the generating attempt: its plan and its contact buffers
  HeapScene out;
  CompileParkedScene(plan, settled.buffer_scale, out);
  const HeapTimings compiled = out.heap.timings;
  // and its settled state
  World& world = *out.world;
  if (!ApplyState(settled.state, world.model(), world.data()))
    return refuse("its state does not fit the model");
  // the state was kept before the generating run's last mj_forward, which normalises the
  // quaternions in qpos (not idempotent in floating point): the same call gives the same bits
  mj_forward(world.model(), world.data());
  out.heap = std::move(settled.heap);
  out.heap.timings = compiled;
  return out;
}

void HeapGenerator::CompileParkedScene(const HeapDropPlan& plan, int buffer_scale, HeapScene& out) {
  HeapTimings& timings = out.heap.timings;
  auto t0 = Clock::now();
  out.models.reserve(plan.drops.size());
  for (const HeapDrop& drop : plan.drops) out.models.push_back(Model(drop.set_index));
  auto t1 = Clock::now();
  timings.load = Seconds(t0, t1);
  SetUpParkedScene(config_, plan, buffer_scale, out);
  std::string xml = BuildMjcf(out.spec);
  auto t2 = Clock::now();
  timings.build = Seconds(t1, t2);
  out.world.emplace(World::FromXml(xml));
  timings.compile = Seconds(t2, Clock::now());
}

HeapScene HeapGenerator::Generate(uint64_t seed, Renderer& renderer, SettledHeap* settled_out) {
  HeapScene out;
  WorldState settled;
  std::vector<std::string> notes;
  int settle_caps = 0;  // those of the attempts that blew up
  int buffer_scale = 1;
  for (int attempt = 0;;) {
    out = HeapScene();
    const Outcome outcome = TryGenerate(seed, attempt, buffer_scale, out, settled);
    if (outcome == Outcome::kOk) break;
    // a full contact buffer is our sizing, not the heap's fault: grow it and rerun
    if (outcome == Outcome::kBufferFull && buffer_scale < 16) {
      buffer_scale *= 2;
      notes.push_back("seed " + std::to_string(seed) + ": contact buffer full; rerun with " +
                      std::to_string(buffer_scale) + "x buffers");
      continue;
    }
    notes.insert(notes.end(), out.heap.notes.begin(), out.heap.notes.end());
    settle_caps += out.heap.settle_caps;
    if (++attempt == config_.max_attempts) {
      throw std::runtime_error("heap seed " + std::to_string(seed) + ": physics blew up in all " +
                               std::to_string(config_.max_attempts) + " attempts (" + notes.back() +
                               ")");
    }
  }
  out.heap.notes.insert(out.heap.notes.begin(), notes.begin(), notes.end());
  out.heap.settle_caps += settle_caps;
  // render the settled heap: modal ids and amodal masks choose the target
  auto t0 = Clock::now();
  World& world = *out.world;
  Frame frame = renderer.Render(world.model(), world.data(), config_.camera, kRenderModal);
  std::vector<cv::Mat> amodal = renderer.RenderAmodal(world.model(), world.data(), config_.camera);
  ChooseTarget(out.heap, frame.modal, amodal);
  out.heap.timings.render = Seconds(t0, Clock::now());
  // what rebuilds it, for a store
  if (settled_out) {
    settled_out->heap = out.heap;
    settled_out->buffer_scale = buffer_scale;
    settled_out->state = std::move(settled);
  }
  return out;
}

HeapGenerator::Outcome HeapGenerator::TryGenerate(uint64_t seed, int attempt, int buffer_scale,
                                                  HeapScene& out, WorldState& settled) {
  const HeapConfig& cfg = config_;
  Heap& heap = out.heap;
  heap.seed = seed;
  heap.attempt = attempt;

  // the sampled objects and drop poses (PlanHeapDrop: the same for every engine)
  const HeapDropPlan plan = PlanHeapDrop(objects_, cfg, seed, attempt);
  // one model holds every object; those not yet dropped wait at parking spots
  CompileParkedScene(plan, buffer_scale, out);
  for (size_t k = 0; k < plan.drops.size(); ++k) {
    HeapObject o;
    o.set_index = plan.drops[k].set_index;
    o.name = out.models[k].name;
    o.drop_xy = plan.drops[k].xy;
    heap.objects.push_back(o);
  }
  auto t3 = Clock::now();

  // drop one by one, settle, and check the solver kept the heap together
  DropRun run(cfg, plan, out);
  bool ok = DropObjects(run);
  bool rested = false;
  if (ok) ok = SettleHeap(run, rested);
  if (ok && !rested) {
    heap.notes.push_back(StillMovingNote(run, seed));
    ++heap.settle_caps;
  }
  if (ok) ok = PenetrationWithinLimit(run);
  heap.timings.settle = Seconds(t3, Clock::now());
  if (!ok && run.buffer_full) return Outcome::kBufferFull;
  if (!ok) {
    heap.notes.push_back("seed " + std::to_string(seed) + " attempt " + std::to_string(attempt) +
                         ": physics blow-up (" + run.failure + "); retrying with a derived seed");
    return Outcome::kBlowUp;
  }

  RemoveEscapedObjects(run);
  mju_zero(run.d->qvel, run.m->nv);
  settled = CaptureState(run.m, run.d);  // what a heap store keeps
  mj_forward(run.m, run.d);
  RecordFinalPoses(run);
  return Outcome::kOk;
}

HeapScene SceneFromPoses(std::vector<ObjectModel> models,
                         const std::vector<Eigen::Vector3d>& positions,
                         const std::vector<Eigen::Quaterniond>& orientations,
                         const HeapConfig& config) {
  if (positions.size() != models.size() || orientations.size() != models.size()) {
    throw std::invalid_argument("SceneFromPoses: one position and orientation per object");
  }
  HeapScene out;
  out.models = std::move(models);
  for (ObjectModel& model : out.models) CapMass(model, config.max_object_mass);
  out.spec.bin = config.bin;
  out.spec.camera = config.camera;
  out.spec.physics = config.physics;
  out.spec.tools = config.tools;
  for (size_t k = 0; k < out.models.size(); ++k) {
    out.spec.objects.push_back({&out.models[k], positions[k], orientations[k]});
    HeapObject o;
    o.name = out.models[k].name;
    o.position = positions[k];
    o.orientation = orientations[k];
    out.heap.objects.push_back(o);
  }
  out.world.emplace(World::FromXml(BuildMjcf(out.spec)));
  return out;
}

std::vector<Heap> GenerateHeaps(const ObjectSet& objects, const HeapConfig& config,
                                const std::vector<uint64_t>& seeds, int workers,
                                const std::function<void(int, int)>& progress) {
  std::vector<Heap> heaps(seeds.size());
  // each worker owns a generator and a renderer (one GL context per thread)
  struct Worker {
    HeapGenerator generator;
    Renderer renderer;
    Worker(const ObjectSet& o, const HeapConfig& c) : generator(o, c) {}
  };
  WorkerPoolOptions pool;
  pool.workers = workers;
  pool.progress = progress;
  pool.progress_period_s = 0.1;
  ParallelFor(
      static_cast<int>(seeds.size()), pool,
      [&](int) { return std::make_unique<Worker>(objects, config); },
      [&](std::unique_ptr<Worker>& w, int i) {
        // a heap that fails keeps its seed and the reason
        const size_t k = static_cast<size_t>(i);
        try {
          heaps[k] = w->generator.Generate(seeds[k], w->renderer).heap;
        } catch (const std::runtime_error& e) {
          heaps[k].seed = seeds[k];
          heaps[k].notes.push_back(e.what());
        }
      });
  return heaps;
}

}  // namespace mechsearch
