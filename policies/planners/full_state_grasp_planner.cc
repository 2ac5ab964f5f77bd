// The seed simulator's full-state grasp planners: the goal's grasp table, in the world by the
// goal's simulated pose, filtered by the approach limit and a clear straight approach.
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "../src/planner_common.h"
#include "mechsearch/policies/seed_simulator.h"
#include "mechsearch/sim/approach_check.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

// the label a mask covers (its first pixel's); 0 for an empty mask
int LabelOfMask(const Observation& obs, const cv::Mat& mask) {
  for (int r = 0; r < mask.rows; ++r) {
    const unsigned char* m = mask.ptr<unsigned char>(r);
    for (int c = 0; c < mask.cols; ++c) {
      if (m[c]) return obs.labels.at<uint16_t>(r, c);
    }
  }
  return 0;
}

// where a world point shows in the image (for pictures)
void MarkPixel(const Observation& obs, Action& a) {
  const Eigen::Vector3d p = obs.camera.world_from_camera.inverse() * a.position;
  if (p.z() <= 0) return;
  const Eigen::Vector2d px = obs.camera.Project(p);
  a.pixel_u = static_cast<int>(std::lround(px.x()));
  a.pixel_v = static_cast<int>(std::lround(px.y()));
}

class FullStateGraspPlanner : public ActionPlanner {
 public:
  FullStateGraspPlanner(Primitive primitive, const GraspTableStore& tables,
                        const PlannerConfig& config, const ApproachCheckConfig& approach)
      : primitive_(primitive), tables_(tables), config_(config), approach_(approach) {}

  Primitive primitive() const override { return primitive_; }

  Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t) const override {
    if (!obs.state)
      throw std::invalid_argument("a full-state planner needs the simulation (obs.state)");
    const HeapSim& sim = *obs.state;
    // the goal: oracle labels are object index + 1
    const int goal = LabelOfMask(obs, mask) - 1;
    if (goal < 0 || goal >= sim.num_objects() || sim.parked(goal))
      return planning::NoAction(primitive_, "the mask is on no object in the bin");
    const std::string& name = sim.scene().spec.objects[static_cast<size_t>(goal)].model->name;
    const GraspTable& table = tables_.Get(name);
    const Eigen::Quaterniond rotation = sim.ObjectOrientation(goal);
    const Eigen::Vector3d origin = sim.ObjectPosition(goal);
    const Eigen::Vector3d camera_axis = obs.camera.world_from_camera.linear().col(2);
    const double min_cos = std::cos(config_.max_approach_angle * std::numbers::pi / 180.0);
    // the best grasp of positive quality within the approach limit whose approach is clear
    int within_limit = 0;
    std::string first_collision;
    auto consider = [&](Action a, const Eigen::Vector3d& approach) -> bool {
      if (a.quality <= 0 || approach.dot(camera_axis) < min_cos) return false;
      ++within_limit;
      const std::string why = ApproachCollision(sim, a, goal, approach_);
      if (why.empty()) return true;
      if (first_collision.empty()) first_collision = why;
      return false;
    };
    Action a;
    a.primitive = primitive_;
    a.valid = true;
    if (primitive_ == Primitive::kSuction) {
      for (const SuctionEntry& e : table.suction) {
        a.quality = e.quality;
        a.position = rotation * e.grasp.point + origin;
        a.direction = rotation * e.grasp.approach;
        if (consider(a, a.direction)) return Found(obs, a);
      }
    } else {
      for (const JawEntry& e : table.jaw) {
        a.quality = e.quality;
        a.position = rotation * e.grasp.center + origin;
        a.direction = rotation * e.grasp.axis;
        a.approach = rotation * e.grasp.approach;
        a.width = tables_.options().jaw.opening;
        if (consider(a, a.approach)) return Found(obs, a);
      }
    }
    const int limit = static_cast<int>(std::lround(config_.max_approach_angle));
    if (within_limit == 0)
      return planning::NoAction(primitive_, "no grasp of positive quality in the table within " +
                                                std::to_string(limit) +
                                                " degrees of the camera axis");
    return planning::NoAction(
        primitive_, "every grasp within " + std::to_string(limit) +
                        " degrees collides on approach (the best: " + first_collision + ")");
  }

 private:
  static Action Found(const Observation& obs, Action a) {
    MarkPixel(obs, a);
    return a;
  }

  Primitive primitive_;
  const GraspTableStore& tables_;
  PlannerConfig config_;
  ApproachCheckConfig approach_;
};

}  // namespace

std::unique_ptr<ActionPlanner> MakeFullStateSuctionPlanner(const GraspTableStore& tables,
                                                           const PlannerConfig& config,
                                                           const ApproachCheckConfig& approach) {
  return std::make_unique<FullStateGraspPlanner>(Primitive::kSuction, tables, config, approach);
}

std::unique_ptr<ActionPlanner> MakeFullStateJawPlanner(const GraspTableStore& tables,
                                                       const PlannerConfig& config,
                                                       const ApproachCheckConfig& approach) {
  return std::make_unique<FullStateGraspPlanner>(Primitive::kParallelJaw, tables, config, approach);
}

}  // namespace mechsearch
