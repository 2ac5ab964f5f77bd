// The JSON form of sim's configuration structs: one field list each, for both directions.
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/sim/camera.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

using json_fields::InRange;
using json_fields::NonNegative;
using json_fields::OneOf;
using json_fields::Positive;

namespace {

// an RGBA colour as a list of 4 numbers in [0, 1]
struct RgbaField {
  Eigen::Vector4f& rgba;
};
void to_json(nlohmann::json& j, const RgbaField& f) {
  // the shortest decimal that reads back as the same float (0.28, not 0.2800000011920929)
  j = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    char text[32] = "";
    for (int digits = 1; digits <= 9; ++digits) {
      std::snprintf(text, sizeof(text), "%.*g", digits, static_cast<double>(f.rgba[i]));
      if (std::strtof(text, nullptr) == f.rgba[i]) break;
    }
    j.push_back(std::strtod(text, nullptr));
  }
}
void from_json(const nlohmann::json& j, RgbaField& f) {
  std::vector<float> v;
  json_fields::ReadValue(j, v);
  if (v.size() != 4)
    throw ConfigError("", "expected 4 numbers (r, g, b, a), got " + std::to_string(v.size()));
  for (int i = 0; i < 4; ++i) {
    if (!(v[static_cast<size_t>(i)] >= 0 && v[static_cast<size_t>(i)] <= 1))
      throw ConfigError("", "colour components must lie in [0, 1]");
    f.rgba[i] = v[static_cast<size_t>(i)];
  }
}

// a rigid transform as a 4x4 row-major matrix
struct PoseField {
  Eigen::Isometry3d& pose;
};
void to_json(nlohmann::json& j, const PoseField& f) {
  j = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) j.push_back({f.pose(r, 0), f.pose(r, 1), f.pose(r, 2), f.pose(r, 3)});
}
void from_json(const nlohmann::json& j, PoseField& f) {
  std::vector<std::vector<double>> m;
  json_fields::ReadValue(j, m);
  bool square = m.size() == 4;
  for (const auto& row : m) square = square && row.size() == 4;
  if (!square) throw ConfigError("", "expected a 4x4 matrix (a list of 4 rows of 4 numbers)");
  Eigen::Matrix4d mat;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) mat(r, c) = m[static_cast<size_t>(r)][static_cast<size_t>(c)];
  }
  // a rotation and a translation, nothing else
  const Eigen::Matrix3d rot = mat.topLeftCorner<3, 3>();
  const bool rigid = (rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                     rot.determinant() > 0 && mat.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
  if (!rigid)
    throw ConfigError("", "not a rigid transform (rotation and translation, last row 0 0 0 1)");
  f.pose.matrix() = mat;
}

}  // namespace

template <class V>
void Fields(V& v, BinSpec& b) {
  v("length", b.length, Positive{});
  v("width", b.width, Positive{});
  v("height", b.height, Positive{});
  v("wall", b.wall, Positive{});
  RgbaField rgba{b.rgba};
  v("rgba", rgba);
}
MECHSEARCH_JSON_FIELDS(BinSpec)

template <class V>
void Fields(V& v, PhysicsOptions& p) {
  v("timestep", p.timestep, InRange{1e-5, 0.1});
  v("iterations", p.iterations, InRange{1, 1000});
  v("solver", p.solver, OneOf{{"Newton", "CG", "PGS"}});
  v("tolerance", p.tolerance, InRange{0.0, 1e-2});
  v("noslip_iterations", p.noslip_iterations, InRange{0, 1000});
  v("cone", p.cone, OneOf{{"pyramidal", "elliptic"}});
  v("jacobian", p.jacobian, OneOf{{"auto", "dense", "sparse"}});
  v("friction", p.friction, NonNegative{});
  v("impratio", p.impratio, Positive{});
  v("condim", p.condim, OneOf{{1, 3, 4, 6}});
  v("floor_condim", p.floor_condim, OneOf{{1, 3, 4, 6}});
  v("rolling_friction", p.rolling_friction, NonNegative{});
  v("multiccd", p.multiccd);
  v("nativeccd", p.nativeccd);
  v("islands", p.islands);
  v("sleep", p.sleep);
  v("object_damping", p.object_damping, NonNegative{});
  v("nconmax", p.nconmax, InRange{0, 100000});
  v("njmax", p.njmax, InRange{0, 1000000});
}
MECHSEARCH_JSON_FIELDS(PhysicsOptions)

template <class V>
void Fields(V& v, ToolSpec& t) {
  v("include", t.include);
  v("cup_radius", t.cup_radius, Positive{});
  v("jaw_opening", t.jaw_opening, Positive{});
  v("finger_length", t.finger_length, Positive{});
  v("finger_thickness", t.finger_thickness, Positive{});
  v("finger_width", t.finger_width, Positive{});
  v("finger_armature", t.finger_armature, NonNegative{});
  v("finger_damping", t.finger_damping, NonNegative{});
  v("pusher_size", t.pusher_size, Positive{});
}
MECHSEARCH_JSON_FIELDS(ToolSpec)

template <class V>
void Fields(V& v, Camera& c) {
  v("width", c.width, InRange{16, 4096});
  v("height", c.height, InRange{16, 4096});
  v("fx", c.fx, Positive{});
  v("fy", c.fy, Positive{});
  v("cx", c.cx);
  v("cy", c.cy);
  PoseField pose{c.world_from_camera};
  v("world_from_camera", pose);
}
MECHSEARCH_JSON_FIELDS(Camera)

template <class V>
void Fields(V& v, HeapConfig& h) {
  v("num_objects", h.num_objects, InRange{1, kMaxHeapObjects});
  v("bin", h.bin);
  v("camera", h.camera);
  v("physics", h.physics);
  v("tools", h.tools);
  v("drop_height", h.drop_height, Positive{});
  v("center_range", h.center_range, NonNegative{});
  v("offset_range", h.offset_range, NonNegative{});
  v("rest_linear", h.rest_linear, Positive{});
  v("rest_angular", h.rest_angular, Positive{});
  v("min_drop_time", h.min_drop_time, NonNegative{});
  v("max_drop_time", h.max_drop_time, Positive{});
  v("quiet_factor", h.quiet_factor, Positive{});
  v("max_settle_time", h.max_settle_time, Positive{});
  v("closed_form_fall", h.closed_form_fall);
  v("max_speed", h.max_speed, Positive{});
  v("max_penetration", h.max_penetration, Positive{});
  v("max_attempts", h.max_attempts, InRange{1, 100});
  v("max_object_mass", h.max_object_mass, InRange{0.0, 1000.0});
}
MECHSEARCH_JSON_FIELDS(HeapConfig)

template <class V>
void Fields(V& v, PoseError& e) {
  v("translation", e.translation, InRange{0.0, 0.05});
  v("rotation", e.rotation, InRange{0.0, 1.0});
}
MECHSEARCH_JSON_FIELDS(PoseError)

template <class V>
void Fields(V& v, ExecutionConfig& e) {
  v("speed", e.speed, Positive{});
  v("approach_speed", e.approach_speed, Positive{});
  v("approach_distance", e.approach_distance, NonNegative{});
  v("lift_clearance", e.lift_clearance, NonNegative{});
  v("seal_tolerance", e.seal_tolerance, Positive{});
  v("seal_break", e.seal_break, Positive{});
  v("suction_force", e.suction_force, NonNegative{});
  v("vacuum_pressure", e.vacuum_pressure, InRange{1.0, 101325.0});
  v("compliant_seal", e.compliant_seal);
  v("seal_kappa", e.seal_kappa, Positive{});
  v("seal_friction", e.seal_friction, NonNegative{});
  v("bellows_tilt", e.bellows_tilt, InRange{1e-3, 1.5});
  v("bellows_damping", e.bellows_damping, NonNegative{});
  v("seal_overload_time", e.seal_overload_time, NonNegative{});
  v("grip_force", e.grip_force, NonNegative{});
  v("close_time", e.close_time, Positive{});
  v("push_speed", e.push_speed, Positive{});
  v("settle_time", e.settle_time, NonNegative{});
  v("settle_linear", e.settle_linear, Positive{});
  v("settle_angular", e.settle_angular, Positive{});
  v("skip_free_approach", e.skip_free_approach);
  v("free_margin", e.free_margin, Positive{});
  v("hold_clear_heap", e.hold_clear_heap);
  v("clear_gap", e.clear_gap, NonNegative{});
  v("sleep_at_rest", e.sleep_at_rest);
  v("sleep_linear", e.sleep_linear, Positive{});
  v("sleep_angular", e.sleep_angular, Positive{});
  v("sleep_steps", e.sleep_steps, InRange{1, 100000});
  v("suction_pose_error", e.suction_pose_error);
  v("jaw_pose_error", e.jaw_pose_error);
}
MECHSEARCH_JSON_FIELDS(ExecutionConfig)

}  // namespace mechsearch
