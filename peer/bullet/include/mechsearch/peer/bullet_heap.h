// The heap drop protocol on Bullet 3.24: a peer baseline for the MuJoCo generator (issue 7).
// It drops the same plan (PlanHeapDrop) with the same settle test and thresholds.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsearch/models/object_set.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {

// Bullet settings that are not Bullet's defaults
struct BulletOptions {
  // collision margin of every convex shape, m; hulls shrink by it so the margin-inflated
  // surface matches the hull (Bullet's default margin, 4 cm, is as large as the objects)
  double margin = 0.001;
};

// a rigid body's velocity: linear of its centre of mass and angular, world frame
struct BodyVelocity {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // rad/s
};

// one step of the damping MuJoCo gives a free joint with `damping` on all six degrees of
// freedom, integrated implicitly as its Euler step does: v / (1 + h d / m) and
// (1 + h d I^-1)^-1 w, with I^-1 the inverse inertia in the world frame. Bullet's own damping
// (a fraction per second of a scalar speed) cannot express it; the peer applies this before
// each step.
BodyVelocity DampLikeMujoco(const BodyVelocity& velocity, double inv_mass,
                            const Eigen::Matrix3d& inv_inertia, double damping, double h);

// one Bullet heap: final poses and the figures the peer comparison reports.
struct BulletHeap {
  uint64_t seed = 0;
  int attempt = 0;
  std::vector<HeapObject> objects;  // pose and in_bin; pixel fields unused
  std::vector<std::string> notes;
  bool blew_up = false;        // every attempt blew up
  bool settle_capped = false;  // still moving after max_settle_time
  int steps = 0;               // physics steps of the kept attempt
  double simulated_time = 0;   // s, from the first drop until at rest (or the cap)
  double max_penetration = 0;  // m, deepest contact among kept objects and the bin, at rest
  double build_s = 0;          // wall: shapes, bodies, world
  double settle_s = 0;         // wall: drops and final settle
};

// drops the plan's objects (models[k] is the object of plan.drops[k]) into the bin and
// settles them; a blow-up sets blew_up and a note. Deterministic for given inputs.
BulletHeap SimulateBulletHeap(const HeapDropPlan& plan,
                              const std::vector<const ObjectModel*>& models,
                              const HeapConfig& config, const BulletOptions& options = {});

// heaps from one object set, retried with derived seeds after a blow-up like
// HeapGenerator. Keeps loaded objects in memory; not thread-safe.
class BulletHeapGenerator {
 public:
  BulletHeapGenerator(const ObjectSet& objects, HeapConfig config, BulletOptions options = {});

  BulletHeap Generate(uint64_t seed);
  // loads the objects of a plan into the cache (so timing can leave disk reads out)
  std::vector<const ObjectModel*> Models(const HeapDropPlan& plan);

  const HeapConfig& config() const { return config_; }

 private:
  const ObjectSet& objects_;
  HeapConfig config_;
  BulletOptions options_;
  std::map<int, ObjectModel> cache_;
};

// the Bullet version this library was built against, e.g. "3.24"
std::string BulletVersion();

}  // namespace mechsearch
