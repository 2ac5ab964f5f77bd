#include "mechsearch/sim/approach_check.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include <Eigen/Geometry>

namespace mechsearch {
namespace {

// the first geom a ray meets: its distance (m, along a unit direction; -1 none) and body
struct Hit {
  double distance = -1;
  int body = -1;
};

Hit CastRay(const HeapSim& sim, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  // every geom of the world (MuJoCo 2.2's geomgroup filter misreports the hit geom); an
  // object's visual and hull geoms share its body
  int geom = -1;
  const double d =
      mj_ray(sim.model(), sim.data(), origin.data(), dir.data(), nullptr, 1, -1, &geom);
  Hit h;
  if (d >= 0 && geom >= 0) h = {d, sim.model()->geom_bodyid[geom]};
  return h;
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
  // the lip: nothing else before the axis reaches the surface, the goal not far ahead of it
  const Eigen::Vector3d u = dir.unitOrthogonal(), v = dir.cross(u);
  const double radius = std::max(0.0, sim.scene().spec.tools.cup_radius + c.margin);
  for (int i = 0; i < 8; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / 8;
    const Eigen::Vector3d lip = radius * (std::cos(phi) * u + std::sin(phi) * v);
    const Hit h = CastRay(sim, a.position + lip - reach * dir, dir);
    if (h.distance < 0 || h.distance > axis.distance) continue;
    if (sim.ObjectOfBody(h.body) != goal)
      return "the cup's lip meets " + Describe(sim, h.body, goal);
    if (h.distance < axis.distance - c.lip_standoff) return "the cup's lip meets the goal object";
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
  // each finger's cross-section, grown by the margin: inner face, middle, outer face by its
  // two edges and middle
  const double half = t.jaw_opening / 2;
  const double ft = std::max(0.001, t.finger_thickness + c.margin);
  const double fw = std::max(0.0, t.finger_width / 2 + c.margin);
  for (double side : {-1.0, 1.0}) {
    for (double off : {half + 0.0005, half + ft / 2, half + ft - 0.0005}) {
      for (double w : {-fw, 0.0, fw}) {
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
