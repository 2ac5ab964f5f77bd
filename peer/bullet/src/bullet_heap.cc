#include "mechsearch/peer/bullet_heap.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

btVector3 Bt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}
btQuaternion Bt(const Eigen::Quaterniond& q) {
  return {static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()), static_cast<btScalar>(q.z()),
          static_cast<btScalar>(q.w())};
}
Eigen::Vector3d Eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Quaterniond Eig(const btQuaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Matrix3d Eig(const btMatrix3x3& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[r][c];
  return out;
}

// MuJoCo's default gravity, m/s^2 (the heap model does not change it)
constexpr double kGravity = 9.81;

// Bullet multiplies the two bodies' frictions; MuJoCo takes the larger. sqrt(mu) on every
// body gives each contact the configured mu.
btScalar BodyFriction(const HeapConfig& config) {
  return static_cast<btScalar>(std::sqrt(config.physics.friction));
}

// an object as a Bullet body: a compound of hulls in the principal frame of its inertia
struct BodyShape {
  std::unique_ptr<btCompoundShape> compound;
  std::vector<std::unique_ptr<btConvexHullShape>> hulls;
  btVector3 inertia;             // principal moments
  Eigen::Quaterniond principal;  // object frame from principal frame
};

BodyShape MakeBodyShape(const ObjectModel& model, const BulletOptions& options) {
  BodyShape s;
  // principal axes of the inertia about the centre of mass (the object origin)
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(model.inertia);
  Eigen::Matrix3d r = eig.eigenvectors();
  if (r.determinant() < 0) r.col(2) = -r.col(2);
  s.principal = Eigen::Quaterniond(r).normalized();
  const Eigen::Vector3d moments = eig.eigenvalues().cwiseMax(1e-12);
  s.inertia = Bt(moments);
  s.compound = std::make_unique<btCompoundShape>(false, static_cast<int>(model.hulls.size()));
  const Eigen::Matrix3d to_principal = s.principal.conjugate().toRotationMatrix();
  for (const std::vector<Eigen::Vector3d>& hull : model.hulls) {
    std::vector<double> coords;
    coords.reserve(3 * hull.size());
    for (const Eigen::Vector3d& v : hull) {
      const Eigen::Vector3d p = to_principal * v;
      coords.insert(coords.end(), {p.x(), p.y(), p.z()});
    }
    // shrink the hull by the margin (at most a quarter of its inner radius): the
    // margin-inflated surface Bullet collides is then the hull itself, edges rounded
    btConvexHullComputer computer;
    computer.compute(coords.data(), 3 * static_cast<int>(sizeof(double)),
                     static_cast<int>(hull.size()), static_cast<btScalar>(options.margin),
                     btScalar(0.25));
    auto shape = std::make_unique<btConvexHullShape>();
    for (int i = 0; i < computer.vertices.size(); ++i) shape->addPoint(computer.vertices[i], false);
    shape->recalcLocalAabb();
    shape->setMargin(static_cast<btScalar>(options.margin));
    btTransform identity;
    identity.setIdentity();
    s.compound->addChildShape(identity, shape.get());
    s.hulls.push_back(std::move(shape));
  }
  return s;
}

// a Bullet world holding the bin; objects are added as they drop
class BulletWorld {
 public:
  BulletWorld(const HeapConfig& config, const BulletOptions& options)
      : dispatcher_(&collision_config_),
        world_(&dispatcher_, &broadphase_, &solver_, &collision_config_) {
    world_.setGravity(btVector3(0, 0, btScalar(-kGravity)));
    const BinSpec& b = config.bin;
    // the floor: a plane through z = 0
    floor_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), btScalar(0));
    AddStatic(floor_.get(), btVector3(0, 0, 0), config);
    // four walls, as in BuildMjcf: boxes from z = 0 to the bin height at the rim
    const double hx = b.length / 2, hy = b.width / 2, hw = b.wall / 2, hz = b.height / 2;
    for (int w = 0; w < 4; ++w) {
      const double sx = w < 2 ? hw : hx, sy = w < 2 ? hy : hw;
      const double px = w == 0 ? -hx + hw : w == 1 ? hx - hw : 0.0;
      const double py = w == 2 ? -hy + hw : w == 3 ? hy - hw : 0.0;
      auto box = std::make_unique<btBoxShape>(Bt(Eigen::Vector3d(sx, sy, hz)));
      box->setMargin(static_cast<btScalar>(options.margin));
      AddStatic(box.get(), Bt(Eigen::Vector3d(px, py, hz)), config);
      walls_.push_back(std::move(box));
    }
  }
  ~BulletWorld() {
    for (int i = world_.getNumCollisionObjects() - 1; i >= 0; --i) {
      world_.removeCollisionObject(world_.getCollisionObjectArray()[i]);
    }
  }
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  btDiscreteDynamicsWorld& world() { return world_; }

  // adds a dynamic body at rest with its centre of mass at p
  btRigidBody* AddBody(const BodyShape& shape, double mass, const btTransform& pose,
                       const HeapConfig& config) {
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), nullptr,
                                                  shape.compound.get(), shape.inertia);
    info.m_startWorldTransform = pose;
    info.m_friction = BodyFriction(config);
    auto body = std::make_unique<btRigidBody>(info);
    // no sleeping: the protocol's settle test, not Bullet's deactivation, decides rest
    body->setActivationState(DISABLE_DEACTIVATION);
    world_.addRigidBody(body.get());
    bodies_.push_back(std::move(body));
    return bodies_.back().get();
  }

 private:
  void AddStatic(btCollisionShape* shape, const btVector3& origin, const HeapConfig& config) {
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape);
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(origin);
    info.m_friction = BodyFriction(config);
    auto body = std::make_unique<btRigidBody>(info);
    world_.addRigidBody(body.get());
    statics_.push_back(std::move(body));
  }

  btDefaultCollisionConfiguration collision_config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld world_;
  std::unique_ptr<btStaticPlaneShape> floor_;
  std::vector<std::unique_ptr<btBoxShape>> walls_;
  std::vector<std::unique_ptr<btRigidBody>> statics_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
};

}  // namespace

BodyVelocity DampLikeMujoco(const BodyVelocity& velocity, double inv_mass,
                            const Eigen::Matrix3d& inv_inertia, double damping, double h) {
  BodyVelocity out;
  out.linear = velocity.linear / (1.0 + h * damping * inv_mass);
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() + h * damping * inv_inertia;
  out.angular = a.partialPivLu().solve(velocity.angular);
  return out;
}

std::string BulletVersion() {
  const int v = btGetVersion();
  return std::to_string(v / 100) + "." + std::to_string(v % 100);
}

namespace {

// the heap's bodies in the world while they drop one by one and settle
class DropRun {
 public:
  DropRun(BulletWorld& bw, const HeapDropPlan& plan, const std::vector<const ObjectModel*>& models,
          const std::vector<BodyShape>& shapes, const HeapConfig& cfg, BulletHeap& heap)
      : bw_(bw), plan_(plan), models_(models), shapes_(shapes), cfg_(cfg), heap_(heap) {}

  const std::vector<btRigidBody*>& bodies() const { return bodies_; }
  const std::string& failure() const { return failure_; }

  // drops object k from just above the heap and simulates until the heap is quiet or its
  // time is up; false on a blow-up
  bool Drop(int k) {
    const auto i = static_cast<size_t>(k);
    const HeapDrop& drop = plan_.drops[i];
    // the same start as MuJoCo's: the free fall down to just above the heap in closed form
    const DropStart start = StartOfDrop(cfg_, HeapTop(), models_[i]->BoundingRadius(), kGravity);
    btTransform pose;
    pose.setOrigin(Bt(Eigen::Vector3d(drop.xy.x(), drop.xy.y(), start.z)));
    pose.setRotation(Bt(drop.orientation * shapes_[i].principal));
    bodies_.push_back(bw_.AddBody(shapes_[i], models_[i]->mass, pose, cfg_));
    if (start.fallen_s > 0) {
      bodies_.back()->setLinearVelocity(
          btVector3(0, 0, static_cast<btScalar>(-kGravity * start.fallen_s)));
    }
    const int max_steps =
        static_cast<int>(std::ceil((cfg_.max_drop_time - start.fallen_s) / cfg_.physics.timestep));
    bool ok = true;
    for (int s = 0; s < max_steps && ok; ++s) {
      ok = Step();
      if (ok && start.fallen_s + s * cfg_.physics.timestep > cfg_.min_drop_time &&
          AtRest(cfg_.quiet_factor * cfg_.rest_linear, cfg_.quiet_factor * cfg_.rest_angular)) {
        break;
      }
    }
    return ok;
  }

  // the whole heap settles until at rest or the settle cap; false on a blow-up
  bool Settle(bool& rested) {
    const int settle_steps =
        static_cast<int>(std::ceil(cfg_.max_settle_time / cfg_.physics.timestep));
    rested = false;
    bool ok = true;
    for (int s = 0; s < settle_steps && ok; ++s) {
      if (AtRest(cfg_.rest_linear, cfg_.rest_angular)) {
        rested = true;
        break;
      }
      ok = Step();
    }
    return ok;
  }

 private:
  // the MuJoCo model's free-joint damping (DampLikeMujoco), before each step
  void Damp() {
    const double damping = cfg_.physics.object_damping;
    if (damping <= 0) return;
    for (btRigidBody* b : bodies_) {
      const BodyVelocity v = DampLikeMujoco(
          {Eig(b->getLinearVelocity()), Eig(b->getAngularVelocity())}, b->getInvMass(),
          Eig(b->getInvInertiaTensorWorld()), damping, cfg_.physics.timestep);
      b->setLinearVelocity(Bt(v.linear));
      b->setAngularVelocity(Bt(v.angular));
    }
  }

  // one fixed step (maxSubSteps 0: exactly dt, no interpolation); false on a blow-up
  bool Step() {
    Damp();
    bw_.world().stepSimulation(static_cast<btScalar>(cfg_.physics.timestep), 0);
    ++heap_.steps;
    for (size_t k = 0; k < bodies_.size(); ++k) {
      const double v = bodies_[k]->getLinearVelocity().length();
      if (!std::isfinite(v) || v > cfg_.max_speed) {
        failure_ = "object " + plan_.drops[k].name + " reached an exploding speed";
        return false;
      }
    }
    return true;
  }

  bool AtRest(double lin, double ang) const {
    for (const btRigidBody* b : bodies_) {
      const double v = b->getLinearVelocity().length(), w = b->getAngularVelocity().length();
      if (!(v < lin && w < ang)) return false;
    }
    return true;
  }

  // highest point of the heap so far (origin height plus bounding radius)
  double HeapTop() const {
    double top = 0.0;
    for (size_t k = 0; k < bodies_.size(); ++k) {
      top = std::max(top, static_cast<double>(bodies_[k]->getWorldTransform().getOrigin().z()) +
                              models_[k]->BoundingRadius());
    }
    return top;
  }

  BulletWorld& bw_;
  const HeapDropPlan& plan_;
  const std::vector<const ObjectModel*>& models_;
  const std::vector<BodyShape>& shapes_;
  const HeapConfig& cfg_;
  BulletHeap& heap_;
  std::vector<btRigidBody*> bodies_;
  std::string failure_;
};

// the final poses; objects outside the bin's inner volume left the workspace (the MuJoCo test)
void RecordObjects(const std::vector<btRigidBody*>& bodies, const HeapDropPlan& plan,
                   const std::vector<BodyShape>& shapes, const HeapConfig& cfg, BulletHeap& heap) {
  const int n = static_cast<int>(plan.drops.size());
  const double hx = cfg.bin.InnerHalfX(), hy = cfg.bin.InnerHalfY();
  for (int k = 0; k < n; ++k) {
    const btTransform& t = bodies.size() > static_cast<size_t>(k)
                               ? bodies[static_cast<size_t>(k)]->getWorldTransform()
                               : btTransform::getIdentity();
    HeapObject o;
    o.set_index = plan.drops[static_cast<size_t>(k)].set_index;
    o.name = plan.drops[static_cast<size_t>(k)].name;
    o.position = Eig(t.getOrigin());
    o.orientation =
        (Eig(t.getRotation()) * shapes[static_cast<size_t>(k)].principal.conjugate()).normalized();
    const Eigen::Vector3d& q = o.position;
    o.in_bin = std::abs(q.x()) < hx && std::abs(q.y()) < hy && q.z() > -0.005 &&
               q.z() < cfg.bin.height + 0.15;
    if (!o.in_bin) heap.notes.push_back("object " + o.name + " left the workspace");
    heap.objects.push_back(o);
  }
}

// resting contacts: fresh collision detection at the final poses. Records the deepest among
// objects kept in the bin; "" or the failure (a contact deeper than the limit: the solver lost
// the heap)
std::string CheckRestingContacts(btDiscreteDynamicsWorld& world,
                                 const std::vector<btRigidBody*>& bodies, const HeapConfig& cfg,
                                 BulletHeap& heap) {
  world.performDiscreteCollisionDetection();
  btDispatcher* dispatcher = world.getDispatcher();
  auto removed = [&](const btCollisionObject* c) {
    for (size_t k = 0; k < bodies.size(); ++k) {
      if (bodies[k] == c) return !heap.objects[k].in_bin;
    }
    return false;
  };
  double deepest_all = 0.0;
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
    const btPersistentManifold* mf = dispatcher->getManifoldByIndexInternal(i);
    const bool kept = !removed(mf->getBody0()) && !removed(mf->getBody1());
    for (int c = 0; c < mf->getNumContacts(); ++c) {
      const double depth = -static_cast<double>(mf->getContactPoint(c).getDistance());
      deepest_all = std::max(deepest_all, depth);
      if (kept) heap.max_penetration = std::max(heap.max_penetration, depth);
    }
  }
  if (deepest_all > cfg.max_penetration)
    return "penetration of " + std::to_string(deepest_all * 1000) + " mm after settling";
  return "";
}

}  // namespace

BulletHeap SimulateBulletHeap(const HeapDropPlan& plan,
                              const std::vector<const ObjectModel*>& models,
                              const HeapConfig& config, const BulletOptions& options) {
  if (models.size() != plan.drops.size()) {
    throw std::invalid_argument("SimulateBulletHeap: one model per drop");
  }
  const HeapConfig& cfg = config;
  const int n = static_cast<int>(plan.drops.size());
  BulletHeap heap;
  heap.seed = plan.seed;
  heap.attempt = plan.attempt;
  // the bodies' shapes and the bin
  const auto t0 = Clock::now();
  std::vector<BodyShape> shapes;
  shapes.reserve(models.size());
  for (const ObjectModel* m : models) shapes.push_back(MakeBodyShape(*m, options));
  BulletWorld bw(cfg, options);
  const auto t1 = Clock::now();
  heap.build_s = Seconds(t0, t1);

  // drop one by one: each waits until the heap is quiet or its time is up; then settle
  DropRun run(bw, plan, models, shapes, cfg, heap);
  bool ok = true;
  for (int k = 0; k < n && ok; ++k) ok = run.Drop(k);
  bool rested = false;
  if (ok) ok = run.Settle(rested);
  std::string failure = run.failure();
  heap.simulated_time = heap.steps * cfg.physics.timestep;
  if (ok && !rested) {
    heap.settle_capped = true;
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "seed %llu: heap still moving after the %.1f s settle cap; kept as is",
                  static_cast<unsigned long long>(plan.seed), cfg.max_settle_time);
    heap.notes.push_back(buf);
  }

  RecordObjects(run.bodies(), plan, shapes, cfg, heap);
  if (ok) {
    failure = CheckRestingContacts(bw.world(), run.bodies(), cfg, heap);
    ok = failure.empty();
  }
  if (!ok) {
    heap.blew_up = true;
    heap.notes.push_back("seed " + std::to_string(plan.seed) + " attempt " +
                         std::to_string(plan.attempt) + ": physics blow-up (" + failure + ")");
  }
  heap.settle_s = Seconds(t1, Clock::now());
  return heap;
}

BulletHeapGenerator::BulletHeapGenerator(const ObjectSet& objects, HeapConfig config,
                                         BulletOptions options)
    : objects_(objects), config_(std::move(config)), options_(options) {}

std::vector<const ObjectModel*> BulletHeapGenerator::Models(const HeapDropPlan& plan) {
  std::vector<const ObjectModel*> models;
  for (const HeapDrop& d : plan.drops) {
    auto it = cache_.find(d.set_index);
    if (it == cache_.end())
      it = cache_.emplace(d.set_index, LoadHeapObject(objects_, d.set_index, config_)).first;
    models.push_back(&it->second);
  }
  return models;
}

BulletHeap BulletHeapGenerator::Generate(uint64_t seed) {
  std::vector<std::string> notes;
  double build_s = 0, settle_s = 0;
  for (int attempt = 0;; ++attempt) {
    const HeapDropPlan plan = PlanHeapDrop(objects_, config_, seed, attempt);
    BulletHeap heap = SimulateBulletHeap(plan, Models(plan), config_, options_);
    build_s += heap.build_s;
    settle_s += heap.settle_s;
    notes.insert(notes.end(), heap.notes.begin(), heap.notes.end());
    if (!heap.blew_up || attempt + 1 >= config_.max_attempts) {
      // wall time of every attempt, notes of every attempt
      heap.build_s = build_s;
      heap.settle_s = settle_s;
      heap.notes = notes;
      return heap;
    }
  }
}

}  // namespace mechsearch
