// The three action planners of the seed (section IV-B): each takes the observation and
// one object's mask and returns its best action with a quality in [0, 1].
#pragma once

#include <cstdint>
#include <memory>

#include "mechsearch/policies/observation.h"
#include "mechsearch/sim/action.h"

namespace mechsearch {

// analytic parameters shared with the executor's tools
struct PlannerConfig {
  double cup_radius = 0.0075;        // m
  double max_approach_angle = 30.0;  // degrees from the camera axis
  double seal_tolerance = 0.003;     // m, ring points off the plane
  double jaw_opening = 0.05;         // m
  double finger_thickness = 0.008;   // m
  double finger_width = 0.02;        // m
  double finger_length = 0.06;       // m, fingertip to palm
  double friction = 0.8;
  double pusher_size = 0.02;         // m
  double push_height = 0.012;        // pusher bottom above the floor, m
  double push_length = 0.12;         // m, at most
  int samples = 64;                  // candidates per call
};

// plans one primitive. Implementations are stateless and thread-safe; Plan is a pure
// function of (observation, mask, seed).
class ActionPlanner {
 public:
  virtual ~ActionPlanner() = default;
  virtual Primitive primitive() const = 0;
  // mask: CV_8U, non-zero on the goal object. Returns an invalid action with a reason
  // for an empty mask, a mask outside the image, invalid depth, or no feasible action.
  virtual Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t seed) const = 0;
};

std::unique_ptr<ActionPlanner> MakeSuctionPlanner(const PlannerConfig& config = {});
std::unique_ptr<ActionPlanner> MakeParallelJawPlanner(const PlannerConfig& config = {});
std::unique_ptr<ActionPlanner> MakePushPlanner(const PlannerConfig& config = {});
std::unique_ptr<ActionPlanner> MakePlanner(Primitive p, const PlannerConfig& config = {});

}  // namespace mechsearch
