// The JSON form of the policies' configuration structs and of the whole configuration.
#include <nlohmann/json.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_fields.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/policies/seed_simulator.h"

namespace mechsearch {

using json_fields::InRange;
using json_fields::NonNegative;
using json_fields::OneOf;
using json_fields::Positive;

namespace {

// an enum from its name through its parser; a name it does not know is a ConfigError
template <class E>
void ReadEnum(const nlohmann::json& j, E& value, E (*parse)(const std::string&)) {
  std::string name;
  json_fields::ReadValue(j, name);
  try {
    value = parse(name);
  } catch (const std::invalid_argument& e) {
    throw ConfigError("", e.what());
  }
}

LiftModel ParseLiftModel(const std::string& name) {
  if (name == "motion") return LiftModel::kMotion;
  if (name == "force") return LiftModel::kForce;
  throw std::invalid_argument("unknown lift '" + name + "' (motion, force)");
}

}  // namespace

void to_json(nlohmann::json& j, const PerceptionMode& mode) { j = PerceptionModeName(mode); }
void from_json(const nlohmann::json& j, PerceptionMode& mode) {
  ReadEnum(j, mode, ParsePerceptionMode);
}

// an odd Gaussian kernel size in pixels
struct OddKernel {
  std::string operator()(int v) const {
    return v >= 1 && v <= 99 && v % 2 == 1 ? "" : "must be an odd number in [1, 99]";
  }
};
// a sampling step in metres: zero or a tiny step would make the sweep never end
constexpr InRange kStep{0.0001, 0.1};

template <class V>
void Fields(V& v, JawQualityParams& j) {
  v("normal_blur", j.normal_blur, OddKernel{});
  v("normal_sigma", j.normal_sigma, InRange{0.01, 50});
  v("axis_jitter", j.axis_jitter, InRange{0, 3.15});
  v("walk_reach", j.walk_reach, InRange{0.01, 10});
  v("walk_slack", j.walk_slack, InRange{0, 1000});
  v("min_width", j.min_width, NonNegative{});
  v("opening_margin", j.opening_margin, NonNegative{});
  v("cavity_probe", j.cavity_probe, InRange{0, 1000});
  v("top_samples", j.top_samples, InRange{1, 1000});
  v("sweep_step", j.sweep_step, kStep);
  v("sweep_step_across", j.sweep_step_across, kStep);
  v("contact_half_width", j.contact_half_width, Positive{});
  v("contact_reach", j.contact_reach, Positive{});
  v("palm_step", j.palm_step, kStep);
  v("palm_step_across", j.palm_step_across, kStep);
  v("max_depth", j.max_depth, Positive{});
  v("floor_margin", j.floor_margin, NonNegative{});
  v("min_depth", j.min_depth, NonNegative{});
  v("finger_overlap", j.finger_overlap, NonNegative{});
  v("palm_clearance", j.palm_clearance, NonNegative{});
  v("occluder_probe", j.occluder_probe, InRange{0, 1000});
  v("lever_scale", j.lever_scale, Positive{});
  v("depth_scale", j.depth_scale, Positive{});
  v("separation_scale", j.separation_scale, Positive{});
  v("spread_scale", j.spread_scale, Positive{});
  v("edge_penalty", j.edge_penalty, InRange{0, 1});
  v("edge_step_offset", j.edge_step_offset, NonNegative{});
  v("edge_step_range", j.edge_step_range, Positive{});
  v("clear_floor", j.clear_floor, InRange{0, 1});
  v("clear_scale", j.clear_scale, Positive{});
  v("cavity_factor", j.cavity_factor, InRange{0, 1});
}
MECHSEARCH_JSON_FIELDS(JawQualityParams)

template <class V>
void Fields(V& v, PlannerConfig& p) {
  v("max_approach_angle", p.max_approach_angle, InRange{0, 90});
  v("seal_tolerance", p.seal_tolerance, Positive{});
  v("cup_path_tolerance", p.cup_path_tolerance, NonNegative{});
  v("friction", p.friction, NonNegative{});
  v("push_height", p.push_height, NonNegative{});
  v("push_length", p.push_length, Positive{});
  v("samples", p.samples, InRange{1, 100000});
  v("jaw", p.jaw);
  v("suction_calibration", p.suction_calibration);
  v("jaw_calibration", p.jaw_calibration);
}
MECHSEARCH_JSON_FIELDS(PlannerConfig)

GraspPreference ParseGraspPreference(const std::string& name) {
  if (name == "quality") return GraspPreference::kQuality;
  if (name == "quality-jaw-ties") return GraspPreference::kQualityJawTies;
  if (name == "jaw-first") return GraspPreference::kJawFirst;
  throw std::invalid_argument("unknown grasp preference '" + name +
                              "' (quality, quality-jaw-ties, jaw-first)");
}
std::string GraspPreferenceName(GraspPreference preference) {
  switch (preference) {
    case GraspPreference::kQuality:
      return "quality";
    case GraspPreference::kQualityJawTies:
      return "quality-jaw-ties";
    case GraspPreference::kJawFirst:
      return "jaw-first";
  }
  return "quality";
}
void to_json(nlohmann::json& j, const GraspPreference& preference) {
  j = GraspPreferenceName(preference);
}
void from_json(const nlohmann::json& j, GraspPreference& preference) {
  ReadEnum(j, preference, ParseGraspPreference);
}

template <class V>
void Fields(V& v, SearchConfig& s) {
  v("t_thresh", s.t_thresh, InRange{0, 1});
  v("t_high", s.t_high, InRange{0, 1});
  v("max_consecutive_pushes", s.max_consecutive_pushes, NonNegative{});
  v("actions_per_object", s.actions_per_object, InRange{1, 100});
  v("grasp_preference", s.grasp_preference);
}
MECHSEARCH_JSON_FIELDS(SearchConfig)

template <class V>
void Fields(V& v, PerceptionConfig& p) {
  v("mode", p.mode);
  v("segmentation", p.segmentation);
  v("recognition", p.recognition);
  v("target_views", p.target_views, InRange{1, 1000});
  v("target_views_tilted", p.target_views_tilted, InRange{0, 1000});
  v("target_view_settle_time", p.target_view_settle_time, Positive{});
  v("target_view_margin", p.target_view_margin, NonNegative{});
}
MECHSEARCH_JSON_FIELDS(PerceptionConfig)

void to_json(nlohmann::json& j, const SimulatorMode& mode) { j = SimulatorModeName(mode); }
void from_json(const nlohmann::json& j, SimulatorMode& mode) {
  ReadEnum(j, mode, ParseSimulatorMode);
}

template <class V>
void Fields(V& v, JawModel& j) {
  v("torsion_radius", j.torsion_radius, NonNegative{});
  v("force_limit", j.force_limit, NonNegative{});
}
MECHSEARCH_JSON_FIELDS(JawModel)

template <class V>
void Fields(V& v, SuctionModel& c) {
  v("ring_points", c.ring_points, InRange{3, 64});
  v("cone_height", c.cone_height, Positive{});
  v("max_stretch", c.max_stretch, InRange{0, 10});
  v("vacuum_force", c.vacuum_force, Positive{});
  v("bending_stiffness", c.bending_stiffness, NonNegative{});
}
MECHSEARCH_JSON_FIELDS(SuctionModel)

template <class V>
void Fields(V& v, QualitySampling& q) {
  v("samples", q.samples, InRange{1, 10000});
  v("position_sigma", q.position_sigma, InRange{0, 0.1});
  v("angle_sigma", q.angle_sigma, InRange{0, 3.15});
  v("friction_mean", q.friction_mean, InRange{0, 10});
  v("friction_sigma", q.friction_sigma, InRange{0, 10});
  v("com_sigma", q.com_sigma, InRange{0, 0.1});
}
MECHSEARCH_JSON_FIELDS(QualitySampling)

template <class V>
void Fields(V& v, GraspTableOptions& o) {
  v("jaw_pairs", o.jaw_pairs, InRange{1, 100000});
  v("approaches_per_pair", o.approaches_per_pair, InRange{1, 360});
  v("suction_points", o.suction_points, InRange{1, 100000});
  v("antipodal_friction", o.antipodal_friction, InRange{0, 10});
  v("jaw", o.jaw);
  v("cup", o.cup);
  v("jaw_sampling", o.jaw_sampling);
  v("suction_sampling", o.suction_sampling);
  v("seed", o.seed);
}
MECHSEARCH_JSON_FIELDS(GraspTableOptions)

template <class V>
void Fields(V& v, ApproachCheckConfig& a) {
  v("approach_distance", a.approach_distance, InRange{0.01, 10});
  v("axis_early", a.axis_early, InRange{0, 0.1});
  v("axis_late", a.axis_late, InRange{0, 0.1});
  v("lip_standoff", a.lip_standoff, InRange{0, 0.1});
  v("finger_reach", a.finger_reach, InRange{0, 0.1});
  v("margin", a.margin, InRange{-0.01, 0.05});
}
MECHSEARCH_JSON_FIELDS(ApproachCheckConfig)

void to_json(nlohmann::json& j, const LiftModel& lift) {
  j = lift == LiftModel::kMotion ? "motion" : "force";
}
void from_json(const nlohmann::json& j, LiftModel& lift) { ReadEnum(j, lift, ParseLiftModel); }

template <class V>
void Fields(V& v, WrenchRolloutConfig& r) {
  v("quality_threshold", r.quality_threshold, InRange{0, 1});
  v("execution_samples", r.execution_samples, InRange{0, 100000});
  v("lift", r.lift);
  v("lift_acceleration", r.lift_acceleration, InRange{0.01, 1000});
  v("lift_clearance", r.lift_clearance, InRange{0, 10});
  v("max_lift_time", r.max_lift_time, InRange{0.001, 100});
  v("finish_clear_lift", r.finish_clear_lift);
  v("riders_leave", r.riders_leave);
  v("approach", r.approach);
}
MECHSEARCH_JSON_FIELDS(WrenchRolloutConfig)

template <class V>
void Fields(V& v, SeedSimulatorConfig& c) {
  v("grasps", c.grasps);
  v("rollout", c.rollout);
}
MECHSEARCH_JSON_FIELDS(SeedSimulatorConfig)

template <class V>
void Fields(V& v, TrialConfig& t) {
  v("simulator", t.simulator);
  v("perception", t.perception);
  v("search", t.search);
  v("planner", t.planner);
  v("execution", t.execution);
  v("seed_simulator", t.seed_simulator);
}
MECHSEARCH_JSON_FIELDS(TrialConfig)

template <class V>
void Fields(V& v, SimulationConfig& c) {
  v("heap", c.heap);
  v("trial", c.trial);
}
MECHSEARCH_JSON_FIELDS(SimulationConfig)

SimulationConfig ConfigFromJson(const nlohmann::json& overrides, SimulationConfig base) {
  from_json(overrides, base);
  return base;
}

SimulationConfig LoadConfig(const std::filesystem::path& file, SimulationConfig base) {
  std::string text;
  try {
    text = ReadFile(file);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  nlohmann::json j;
  try {
    j = ParseJson(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  try {
    return ConfigFromJson(j, std::move(base));
  } catch (const ConfigError& e) {
    throw std::invalid_argument(file.string() + ": " + e.what());
  }
}

}  // namespace mechsearch
