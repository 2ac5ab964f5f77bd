// A heap in simulation: the world plus which objects are out of play, stepping that holds
// out-of-play objects and idle tools still, snapshots, and bin membership.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {

// model indices of the tools
struct ToolIndex {
  int cup_mocap = -1, palm_mocap = -1, pusher_mocap = -1;  // palm_mocap drives the palm
  int palm_qpos = -1, palm_dof = -1;
  int finger_qpos[2] = {-1, -1};
  int finger_dof[2] = {-1, -1};
  int finger_actuator[2] = {-1, -1};
  int cup_geom = -1, pusher_geom = -1;
  int finger_geom[2] = {-1, -1}, palm_geom = -1;
  bool present() const { return cup_mocap >= 0; }
};

// a full copy of the simulation state: the world's, which objects are parked, which welds
// are on. Value type.
struct SimSnapshot : WorldState {
  std::vector<char> parked;
  std::vector<mjtByte> eq_active;  // the suction welds that are on (mjData::eq_active)
};

// objects at rest sleep: held where they are (at zero velocity), their contacts with the bin
// and with other sleeping objects skipped, woken by a contact with a tool or with an object
// that moves. An island-free sleeping: a resting object on a sleeping one keeps its support.
struct SleepConfig {
  bool enabled = false;
  double linear = 0.005;  // m/s: an object slower than this ...
  double angular = 0.1;   // rad/s
  int steps = 10;         // ... for this many steps in a row, touching nothing that moves
  int awake_object = -1;  // an object that never sleeps (an action's goal), or -1
};

// owns the world of a settled heap. Move-only (World is move-only).
class HeapSim {
 public:
  // takes the world of a generated heap; objects already out of the bin start parked
  explicit HeapSim(HeapScene&& scene);

  World& world() { return world_; }
  const mjModel* model() const { return world_.model(); }
  mjData* data() { return world_.data(); }
  const mjData* data() const { return world_.data(); }
  const HeapScene& scene() const { return scene_; }
  const BinSpec& bin() const { return scene_.spec.bin; }
  const ToolIndex& tools() const { return tools_; }
  int num_objects() const { return static_cast<int>(parked_.size()); }

  // one physics step; parked objects and idle tools are put back where they wait, and an
  // object spinning faster than max_angular_speed() is slowed to it
  void Step();
  // the cap on an object's angular speed, rad/s: explicit Euler at dt = 4 ms diverges once
  // a body turns a large fraction of a radian per step (seen: a capsule rolled between
  // the fingers, 200 rad/s, then NaN). 50 rad/s (8 turns/s) is far above any settling
  // object's speed.
  double max_angular_speed() const { return max_angular_speed_; }
  void set_max_angular_speed(double w) { max_angular_speed_ = w; }
  // object-steps in which the cap slowed an object, since construction
  long spin_limited_steps() const { return spin_limited_steps_; }
  // called after every Step (e.g. to record a video); must not change the state
  void set_step_observer(std::function<void()> observer) { step_observer_ = std::move(observer); }
  // steps until every object in play is at rest or max_time has passed; returns steps
  int Settle(double max_time, double rest_linear = 0.005, double rest_angular = 0.1);

  // holds every object in play but `except` where it is, velocities kept and contacts off,
  // until ReleaseHeld: for the rest of a lift whose object is clear of the heap, the heap's
  // own motion waits instead of being stepped beside it (the steps become cheap)
  void HoldHeap(int except);
  // lets the held objects go on from the poses and velocities they were held at
  void ReleaseHeld();
  bool holding_heap() const { return !held_.empty(); }
  // the world-axis box around object k's collision hulls (their vertices, as placed now)
  Eigen::AlignedBox3d ObjectBox(int k) const;

  // starts (or, disabled, ends: every object wakes) sleeping at rest; off at construction
  void set_sleeping(const SleepConfig& config);
  bool asleep(int k) const { return !asleep_.empty() && asleep_[static_cast<size_t>(k)] != 0; }
  // object-steps spent asleep since construction
  long asleep_object_steps() const { return asleep_object_steps_; }

  // takes object k out of play (moves it to its parking spot)
  void Park(int k);
  bool parked(int k) const { return parked_[static_cast<size_t>(k)] != 0; }
  // object k is in play and its centre lies inside the bin's inner volume
  bool InBin(int k) const;
  Eigen::Vector3d ObjectPosition(int k) const;
  Eigen::Quaterniond ObjectOrientation(int k) const;
  // body id of object k
  int ObjectBody(int k) const { return object_body_[static_cast<size_t>(k)]; }
  // object index of a body id, or -1
  int ObjectOfBody(int body) const {
    return body >= 0 && body < static_cast<int>(body_object_.size())
               ? body_object_[static_cast<size_t>(body)]
               : -1;
  }

  // sends every tool back to its parking spot, fingers open
  void ParkTools();
  // places the gripper (palm, its target and open fingers) at a pose, at rest
  void PlaceGripper(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);

  SimSnapshot Save() const;
  void Restore(const SimSnapshot& snapshot);

 private:
  void HoldParked();
  // wakes and puts to sleep after a step
  void UpdateSleeping();
  void Sleep(int k);
  void Wake(int k);
  // an object index moving faster than the wake threshold, or a tool body
  bool Moves(int body) const;
  // an object held by HoldHeap: its state and its geoms' collision bits
  struct Held {
    int object = 0;
    std::vector<mjtNum> qpos, qvel;
    std::vector<int> contype, conaffinity;
  };

  HeapScene scene_;
  World world_;
  ToolIndex tools_;
  std::vector<char> parked_;
  std::vector<int> object_body_, object_qpos_, object_dof_;
  std::vector<Eigen::Quaterniond> park_rotation_;
  std::vector<Held> held_;
  std::vector<int> body_object_;                        // per body: its object index, or -1
  std::vector<char> tool_body_;                         // per body: one of the tools'
  std::vector<int> awake_contype_, awake_conaffinity_;  // per geom, nobody asleep
  SleepConfig sleep_;
  std::vector<char> asleep_;                     // per object, while sleeping is enabled
  std::vector<int> rest_steps_;                  // per object: steps in a row at rest
  std::vector<std::vector<mjtNum>> sleep_pose_;  // per object: where it sleeps
  long asleep_object_steps_ = 0;
  double max_angular_speed_ = 50.0;
  long spin_limited_steps_ = 0;
  std::function<void()> step_observer_;
};

}  // namespace mechsearch
