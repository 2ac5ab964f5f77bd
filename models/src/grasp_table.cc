#include "mechsearch/models/grasp_table.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/base/random.h"

namespace mechsearch {
namespace {

using nlohmann::json;

// bumped whenever sampling or rating changes what a table holds
constexpr const char* kTableVersion = "mechsearch-grasp-table-1";

// a point on the surface, area-weighted, with its face's outward normal
struct SurfacePoint {
  Eigen::Vector3d point, normal;
};

class SurfaceSampler {
 public:
  explicit SurfaceSampler(const TriMesh& mesh) : mesh_(mesh) {
    double total = 0.0;
    for (const Eigen::Vector3i& f : mesh.faces) {
      total += Corner(f, 1).cross(Corner(f, 2)).norm();
      cumulative_.push_back(total);
    }
  }
  bool empty() const { return cumulative_.empty() || !(cumulative_.back() > 0.0); }

  SurfacePoint Draw(Rng& rng) const {
    const double pick = rng.Uniform() * cumulative_.back();
    const size_t i = static_cast<size_t>(
        std::upper_bound(cumulative_.begin(), cumulative_.end(), pick) - cumulative_.begin());
    const Eigen::Vector3i& f = mesh_.faces[std::min(i, mesh_.faces.size() - 1)];
    // uniform in the triangle
    double u = rng.Uniform(), v = rng.Uniform();
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
    const Eigen::Vector3d& v0 = mesh_.vertices[static_cast<size_t>(f[0])];
    return {v0 + u * Corner(f, 1) + v * Corner(f, 2),
            Corner(f, 1).cross(Corner(f, 2)).normalized()};
  }

 private:
  Eigen::Vector3d Corner(const Eigen::Vector3i& f, int k) const {
    return mesh_.vertices[static_cast<size_t>(f[k])] - mesh_.vertices[static_cast<size_t>(f[0])];
  }
  const TriMesh& mesh_;
  std::vector<double> cumulative_;
};

// a unit vector inside the cone of half-angle atan(mu) around axis
Eigen::Vector3d InCone(const Eigen::Vector3d& axis, double mu, Rng& rng) {
  Eigen::Vector3d t1, t2;
  PerpendicularPair(axis, t1, t2);
  const double r = mu * std::sqrt(rng.Uniform()), th = 2.0 * std::numbers::pi * rng.Uniform();
  return (axis + r * (std::cos(th) * t1 + std::sin(th) * t2)).normalized();
}

json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d VecFrom(const json& j) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error("a vector is not 3 numbers");
  const Eigen::Vector3d v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (!v.allFinite()) throw std::runtime_error("a vector is not finite");
  return v;
}

std::string OptionsText(const GraspTableOptions& o) {
  const json j = {
      {"version", kTableVersion},
      {"jaw_pairs", o.jaw_pairs},
      {"approaches_per_pair", o.approaches_per_pair},
      {"suction_points", o.suction_points},
      {"antipodal_friction", o.antipodal_friction},
      {"jaw", {o.jaw.opening, o.jaw.torsion_radius, o.jaw.force_limit}},
      {"cup",
       {o.cup.radius, o.cup.ring_points, o.cup.cone_height, o.cup.max_stretch, o.cup.vacuum_force,
        o.cup.bending_stiffness}},
      {"jaw_sampling",
       {o.jaw_sampling.samples, o.jaw_sampling.position_sigma, o.jaw_sampling.angle_sigma,
        o.jaw_sampling.friction_mean, o.jaw_sampling.friction_sigma, o.jaw_sampling.com_sigma}},
      {"suction_sampling",
       {o.suction_sampling.samples, o.suction_sampling.position_sigma,
        o.suction_sampling.angle_sigma, o.suction_sampling.friction_mean,
        o.suction_sampling.friction_sigma, o.suction_sampling.com_sigma}},
      {"seed", o.seed}};
  return j.dump();
}

}  // namespace

std::string GraspTableKey(const std::string& object_bytes, const GraspTableOptions& options) {
  return ContentHash(ContentHash(object_bytes) + "\n" + OptionsText(options));
}

GraspTable ComputeGraspTable(const ObjectModel& object, const GraspTableOptions& options) {
  GraspTable table;
  const SurfaceSampler surface(object.visual);
  if (surface.empty()) return table;
  // one stream per object, named by the seed and the object
  Rng rng(DeriveSeed(options.seed, std::stoull(ContentHash(object.name), nullptr, 16)));
  const double mu = options.antipodal_friction;
  const double reach = 2.0 * object.BoundingRadius() + 0.01;
  // jaw: antipodal pairs, each rated from several approaches around its axis
  for (int i = 0; i < options.jaw_pairs; ++i) {
    const SurfacePoint s = surface.Draw(rng);
    const Eigen::Vector3d axis = InCone(-s.normal, mu, rng);  // from s into the object
    const std::optional<RayHit> far = FirstEntry(object.visual, s.point + reach * axis, -axis);
    if (!far) continue;
    const double width = (far->point - s.point).norm();
    // the axis inside the friction cone at the far contact too, and the width within reach
    if (width > options.jaw.opening || width < 1e-4) continue;
    if (std::acos(std::clamp(axis.dot(far->normal), -1.0, 1.0)) > std::atan(mu)) continue;
    const Eigen::Vector3d center = 0.5 * (s.point + far->point);
    Eigen::Vector3d t1, t2;
    PerpendicularPair(axis, t1, t2);
    const double phase = 2.0 * std::numbers::pi * rng.Uniform();
    for (int k = 0; k < options.approaches_per_pair; ++k) {
      const double th = phase + 2.0 * std::numbers::pi * k / options.approaches_per_pair;
      const JawGrasp g{center, axis, std::cos(th) * t1 + std::sin(th) * t2};
      table.jaw.push_back({g, RobustJawQuality(object, g, options.jaw, options.jaw_sampling, rng)});
    }
  }
  // suction: the cup along the inward normal of surface points
  for (int i = 0; i < options.suction_points; ++i) {
    const SurfacePoint s = surface.Draw(rng);
    const SuctionGrasp g{s.point, -s.normal};
    table.suction.push_back(
        {g, RobustSuctionQuality(object, g, options.cup, options.suction_sampling, rng)});
  }
  // best first; ties keep their sampling order
  std::stable_sort(table.jaw.begin(), table.jaw.end(),
                   [](const JawEntry& a, const JawEntry& b) { return a.quality > b.quality; });
  std::stable_sort(
      table.suction.begin(), table.suction.end(),
      [](const SuctionEntry& a, const SuctionEntry& b) { return a.quality > b.quality; });
  return table;
}

std::string SerializeGraspTable(const GraspTable& t) {
  json jaw = json::array(), suction = json::array();
  for (const JawEntry& e : t.jaw) {
    jaw.push_back({Vec(e.grasp.center), Vec(e.grasp.axis), Vec(e.grasp.approach), e.quality});
  }
  for (const SuctionEntry& e : t.suction) {
    suction.push_back({Vec(e.grasp.point), Vec(e.grasp.approach), e.quality});
  }
  const std::vector<std::uint8_t> bytes = json::to_msgpack(
      {{"version", kTableVersion}, {"key", t.key}, {"jaw", jaw}, {"suction", suction}});
  return std::string(bytes.begin(), bytes.end());
}

GraspTable ParseGraspTable(std::string_view bytes) {
  const json j = ParseMsgpack(bytes);
  if (!j.is_object() || j.value("version", "") != kTableVersion)
    throw std::runtime_error("not a grasp table of this version");
  GraspTable t;
  t.key = j.at("key").get<std::string>();
  auto quality = [](const json& q) {
    const double v = q.get<double>();
    if (!(v >= 0.0 && v <= 1.0)) throw std::runtime_error("a quality outside [0, 1]");
    return v;
  };
  for (const json& e : j.at("jaw")) {
    t.jaw.push_back({{VecFrom(e.at(0)), VecFrom(e.at(1)), VecFrom(e.at(2))}, quality(e.at(3))});
  }
  for (const json& e : j.at("suction")) {
    t.suction.push_back({{VecFrom(e.at(0)), VecFrom(e.at(1))}, quality(e.at(2))});
  }
  return t;
}

GraspTable LoadOrComputeGraspTable(const ObjectSet& set, size_t index,
                                   const GraspTableOptions& options) {
  const std::string& name = set.summaries().at(index).name;
  const std::string object_bytes = ReadFile(set.dir() / "objects" / (name + ".msgpack"));
  const std::string key = GraspTableKey(object_bytes, options);
  const std::filesystem::path file = set.dir() / "grasps" / (name + ".msgpack");
  // a cached table of the same object and options
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) {
    try {
      GraspTable cached = ParseGraspTable(ReadFile(file));
      if (cached.key == key) return cached;
    } catch (const std::exception&) {
      // a damaged or older file is recomputed
    }
  }
  GraspTable table = ComputeGraspTable(set.Load(index), options);
  table.key = key;
  // the cache is best effort: a set in a read-only folder still gets its tables, each
  // computed again by the next run
  try {
    std::filesystem::create_directories(file.parent_path());
    WriteFileAtomic(file, SerializeGraspTable(table));
  } catch (const std::exception&) {
  }
  return table;
}

}  // namespace mechsearch
