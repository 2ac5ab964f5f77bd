// A scene description: the bin, the objects and their poses, camera, lights, physics.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/models/object_model.h"
#include "mechsearch/sim/camera.h"

namespace mechsearch {

// an open-top box: outside dimensions, wall thickness; the floor's top face is at z = 0.
struct BinSpec {
  double length = 0.68;  // along world x, m
  double width = 0.47;   // along world y, m
  double height = 0.155;
  double wall = 0.01;
  Eigen::Vector4f rgba = Eigen::Vector4f(0.25f, 0.25f, 0.28f, 1.0f);

  // half extents of the free inner volume
  double InnerHalfX() const { return length / 2 - wall; }
  double InnerHalfY() const { return width / 2 - wall; }
};
MECHSEARCH_DECLARE_JSON(BinSpec);

// physics settings (issue 7 measures the trade-offs behind these defaults).
struct PhysicsOptions {
  double timestep = 0.004;  // s
  int iterations = 20;
  std::string solver = "Newton";  // MuJoCo's constraint solver: Newton, CG or PGS
  double tolerance = 1e-8;        // the solver stops when the cost improves by less (MuJoCo's)
  // MuJoCo's noslip post-pass: iterations of a solver that removes the slip the soft
  // friction constraints allow (0: off, MuJoCo's default)
  int noslip_iterations = 0;
  std::string cone = "pyramidal";
  // how MuJoCo stores the constraint Jacobian: auto (sparse from 60 degrees of freedom),
  // dense or sparse. The same physics; the order of floating-point sums differs
  std::string jacobian = "auto";
  double friction = 0.8;
  double impratio = 10.0;            // stiff friction relative to normal force: grasps hold
  int condim = 3;                    // 3 sliding; 4 adds torsional, 6 rolling friction
  int floor_condim = 3;              // the bin floor (6 adds rolling friction; measured slower)
  double rolling_friction = 0.0001;  // m, with condim 6
  bool multiccd = true;              // several contact points per convex pair (stable stacking)
  // MuJoCo's own convex collision (GJK/EPA, since 3.3 its default); false: libccd's MPR, as 2.2
  bool nativeccd = true;
  // constraint islands: the solver works on each group of touching bodies apart (MuJoCo's
  // default since 3.3.6)
  bool islands = true;
  // MuJoCo's sleeping: a body at rest for a while is taken out of the step until touched
  // (off: MuJoCo's default; docs/throughput.md, section 10)
  bool sleep = false;
  // damping of each object's free joint, one value for all six degrees of freedom (N s/m,
  // N m s/rad). It acts almost only on rotation (a 5 cm box of 50 g: I / d about 10 ms,
  // m / d 25 s): it takes the spin out of a landing object, as deformation does for real
  // boxes, bags and bottles and rigid contacts do not (docs/physics_settings.md)
  double object_damping = 0.002;
  int nconmax = 0;  // 0: sized from the scene
  int njmax = 0;    // 0: sized from the scene
};
MECHSEARCH_DECLARE_JSON(PhysicsOptions);

// the robot's tools, driven kinematically (mocap bodies); parked far away when idle.
struct ToolSpec {
  bool include = true;
  double cup_radius = 0.0075;   // suction cup, m (Dex-Net 3.0: 15 mm diameter)
  double jaw_opening = 0.05;    // parallel-jaw maximum opening, m
  double finger_length = 0.06;  // m
  double finger_thickness = 0.008;
  double finger_width = 0.02;  // m, across the grasp axis
  // the finger drive: a geared motor's reflected inertia and damping. Light, fast fingers
  // (0.06 kg, 1.25 m/s) passed through objects: MuJoCo's soft contacts scale with the
  // effective mass, so a squeezed object sank 8 mm and more into them (jaw grasps held 36%)
  double finger_armature = 0.5;   // kg
  double finger_damping = 150.0;  // N s/m: closes at about 0.17 m/s under 25 N
  double pusher_size = 0.02;      // closed gripper as a square pusher, m
};
MECHSEARCH_DECLARE_JSON(ToolSpec);

// where idle tools wait (far from the bin, apart from each other)
Eigen::Vector3d ToolParkingSpot(int tool);

// one object of the scene with its world pose.
struct PlacedObject {
  const ObjectModel* model = nullptr;  // not owned; must outlive the compiled scene
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// everything MJCF compilation needs. Copyable, movable (object models are borrowed).
struct SceneSpec {
  BinSpec bin;
  Camera camera = OverheadCamera();
  PhysicsOptions physics;
  ToolSpec tools;
  std::vector<PlacedObject> objects;
  int render_width = 0;  // offscreen buffer size; 0: the camera's
  int render_height = 0;
};

// names used in the compiled model, so the simulator can find its parts
std::string ObjectBodyName(int index);
inline constexpr const char* kCupBody = "tool_cup";
inline constexpr int kHullGeomGroup = 3;  // the objects' collision hulls (invisible)
inline constexpr const char* kPalmBody = "tool_palm";
inline constexpr const char* kPalmTargetBody = "tool_palm_target";
inline constexpr const char* kPusherBody = "tool_pusher";
inline constexpr const char* kFingerJoints[2] = {"finger_left", "finger_right"};
inline constexpr const char* kFingerActuators[2] = {"finger_left_motor", "finger_right_motor"};

// compiles a scene to MJCF text (no files referenced: meshes are inline).
std::string BuildMjcf(const SceneSpec& scene);
// constraint rows one contact takes: the larger of the objects' and the floor's contact
// dimension, pyramidal or elliptic cone; at least one
int ConstraintRowsPerContact(const PhysicsOptions& physics);

}  // namespace mechsearch
