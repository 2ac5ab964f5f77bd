#include "mechsearch/sim/approach_check.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace mechsearch {
namespace {

// the first geom a ray meets: its distance (m, along a unit direction; -1 none) and body
struct Hit {
  double distance = -1;
  int body = -1;
};

Hit CastRay(const HeapSim& sim, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  // every geom of the world; an object's visual and hull geoms share its body
  int geom = -1;
  const double d =
      mj_ray(sim.model(), sim.data(), origin.data(), dir.data(), nullptr, 1, -1, &geom, nullptr);
  Hit h;
  if (d >= 0 && geom >= 0) h = {d, sim.model()->geom_bodyid[geom]};
  return h;
}

// the most a check leaves between two neighbouring rays, m
constexpr double kRaySpacing = 0.006;

// rays on a ring of `radius`, at least 8
int RaysAround(double radius) {
  return std::max(8, static_cast<int>(std::ceil(2 * std::numbers::pi * radius / kRaySpacing)));
}

// rays across a span of `length`, both ends included: at least 3
int RaysAcross(double length) {
  return std::max(3, static_cast<int>(std::ceil(length / kRaySpacing)) + 1);
}

// what a hit body is, for the reason
std::string Describe(const HeapSim& sim, int body, int goal) {
  const int object = sim.ObjectOfBody(body);
  if (object == goal) return "the goal object";
  if (object >= 0) return "object " + std::to_string(object);
  // the tools' bodies are named tool_* and finger_body_*; the bin is the rest
  const char* name = mj_id2name(sim.model(), mjOBJ_BODY, body);
  const std::string_view n = name ? name : "";
  return n.rfind("tool", 0) == 0 || n.rfind("finger", 0) == 0 ? "a tool" : "the bin";
}

std::string SuctionPath(const HeapSim& sim, const Action& a, int goal,
                        const ApproachCheckConfig& c) {
  const Eigen::Vector3d dir = a.direction.normalized();
  const double reach = c.approach_distance;
  // the axis: the goal first, at the grasp point
  const Hit axis = CastRay(sim, a.position - reach * dir, dir);
  if (axis.distance < 0 || axis.distance > reach + c.axis_late)
    return "the cup's axis misses the goal object";
  if (sim.ObjectOfBody(axis.body) != goal)
    return "the cup's axis meets " + Describe(sim, axis.body, goal);
  if (axis.distance < reach - c.axis_early) return "the cup's axis meets the goal object early";
  // the lip: nothing else before the axis reaches the surface, the goal not far ahead of it.
  // The cup's own ring has 8 rays; a positive margin adds a ring at cup_radius + margin with
  // rays at most about kRaySpacing apart
  const Eigen::Vector3d u = dir.unitOrthogonal(), v = dir.cross(u);
  const double cup = sim.scene().spec.tools.cup_radius;
  std::vector<double> rings = {c.margin < 0 ? std::max(0.0, cup + c.margin) : cup};
  if (c.margin > 0) rings.push_back(cup + c.margin);
  for (size_t r = 0; r < rings.size(); ++r) {
    const double radius = rings[r];
    const int n = r == 0 ? 8 : RaysAround(radius);  // the cup's own ring: 8 rays
    for (int i = 0; i < n; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / n;
      const Eigen::Vector3d lip = radius * (std::cos(phi) * u + std::sin(phi) * v);
      const Hit h = CastRay(sim, a.position + lip - reach * dir, dir);
      if (h.distance < 0 || h.distance > axis.distance) continue;
      if (sim.ObjectOfBody(h.body) != goal)
        return "the cup's lip meets " + Describe(sim, h.body, goal);
      if (h.distance < axis.distance - c.lip_standoff) return "the cup's lip meets the goal object";
    }
  }
  return "";
}

std::string JawPath(const HeapSim& sim, const Action& a, int goal, const ApproachCheckConfig& c) {
  const ToolSpec& t = sim.scene().spec.tools;
  const Eigen::Vector3d approach = a.approach.normalized();
  const Eigen::Vector3d axis = a.direction.normalized();
  const Eigen::Vector3d across = axis.cross(approach).normalized();
  const Eigen::Vector3d tips = a.position + c.finger_reach * approach;
  const double reach = c.approach_distance;
  // a ray ending at `end` after `length` of travel along the approach
  auto blocked = [&](const Eigen::Vector3d& end, double length, const char* part) -> std::string {
    const Hit h = CastRay(sim, end - length * approach, approach);
    if (h.distance >= 0 && h.distance < length)
      return std::string(part) + " meets " + Describe(sim, h.body, goal);
    return "";
  };
  // each finger's cross-section, grown by the margin (outwards and to both sides): rays on
  // its inner face, through its middle and on its outer face, by its two edges and middle;
  // with a positive margin, at most about kRaySpacing apart each way
  const double half = t.jaw_opening / 2;
  const double ft =
      c.margin < 0 ? std::max(0.001, t.finger_thickness + c.margin) : t.finger_thickness + c.margin;
  const double fw =
      c.margin < 0 ? std::max(0.0, t.finger_width / 2 + c.margin) : t.finger_width / 2 + c.margin;
  std::vector<double> offsets = {half + 0.0005, half + ft / 2, half + ft - 0.0005};
  std::vector<double> widths = {-fw, 0.0, fw};
  if (c.margin > 0) {
    // from 0.5 mm inside the inner face to 0.5 mm inside the outer face, and edge to edge
    const int nt = RaysAcross(ft), nw = RaysAcross(2 * fw);
    offsets.clear();
    widths.clear();
    for (int i = 0; i < nt; ++i) offsets.push_back(half + 0.0005 + (ft - 0.001) * i / (nt - 1));
    for (int j = 0; j < nw; ++j) widths.push_back(-fw + 2 * fw * j / (nw - 1));
  }
  for (double side : {-1.0, 1.0}) {
    for (double off : offsets) {
      for (double w : widths) {
        if (std::string why = blocked(tips + side * off * axis + w * across, reach, "a finger");
            !why.empty())
          return why;
      }
    }
  }
  // the palm between the fingers, finger_length behind the tips
  const Eigen::Vector3d palm = tips - t.finger_length * approach;
  for (double off : {-half, -half / 2, 0.0, half / 2, half}) {
    if (std::string why = blocked(palm + off * axis, reach - t.finger_length, "the palm");
        !why.empty())
      return why;
  }
  return "";
}

}  // namespace

std::string ApproachCollision(const HeapSim& sim, const Action& action, int goal,
                              const ApproachCheckConfig& config) {
  if (goal < 0 || goal >= sim.num_objects() || sim.parked(goal))
    return "the goal object is not in the bin";
  switch (action.primitive) {
    case Primitive::kSuction:
      return SuctionPath(sim, action, goal, config);
    case Primitive::kParallelJaw:
      return JawPath(sim, action, goal, config);
    case Primitive::kPush:
      return "";
  }
  return "";
}

}  // namespace mechsearch
