// The three action planners of the seed (section IV-B): each takes the observation and
// one object's mask and returns its best action with a quality in [0, 1].
#pragma once

#include <cstdint>
#include <memory>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/policies/observation.h"
#include "mechsearch/policies/quality_calibration.h"
#include "mechsearch/sim/action.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

// the parallel-jaw planner's grasp model: the geometric margins of its checks against the
// depth image and the scales of its quality factors (defaults: the values the study ran with)
struct JawQualityParams {
  // outline normals and candidate axes
  int normal_blur = 7;        // px, Gaussian kernel over the mask before its gradient
  double normal_sigma = 1.5;  // px, that kernel's standard deviation
  double axis_jitter = 0.3;   // rad, range of the axes tried about the mask's minor axis
  double walk_reach = 1.5;    // jaw openings walked along an axis to find the outline
  int walk_slack = 4;         // px walked beyond that
  // contacts
  double min_width = 0.004;       // m, narrowest contact separation
  double opening_margin = 0.004;  // m, room kept between each contact and the open jaw
  int cavity_probe = 3;           // px beyond a contact looked at for a hole of the mask
  int top_samples = 16;           // intervals of the contact line where the top is sought
  // the fingers' closing sweep and the palm against the depth image
  double sweep_step = 0.002;          // m, along the grasp axis over a finger's sweep
  double sweep_step_across = 0.004;   // m, across a finger's width
  double contact_half_width = 0.003;  // m, half across the fingertip's patch at the contact
  double contact_reach = 0.005;       // m, outward from the contact, the patch's extent
  double palm_step = 0.004;           // m, along the grasp axis under the palm
  double palm_step_across = 0.005;    // m, across the palm
  // grasp height
  double max_depth = 0.03;        // m, deepest the fingertips go below the object's top
  double floor_margin = 0.008;    // m, fingertips above what lies beside the object
  double min_depth = 0.005;       // m, shallowest pinch
  double finger_overlap = 0.002;  // m, an obstacle may rise this far above the fingertips
  double palm_clearance = 0.002;  // m, the palm stays this far above what is under it
  int occluder_probe = 3;         // px beyond each contact compared with its height
  // quality factors
  double lever_scale = 0.06;        // m, gravity's lever where q_com falls to 1/e
  double depth_scale = 0.015;       // m, grasp depth from which q_depth is 1
  double separation_scale = 0.03;   // m, contact separation from which q_sep is 1
  double spread_scale = 0.02;       // m, outline spread where q_face falls to 1/e
  double edge_penalty = 0.7;        // 1, what q_edge loses on an occluder's edge
  double edge_step_offset = 0.005;  // m, the penalty starts where beyond lies this much lower
  double edge_step_range = 0.01;    // m, rise of the step over which it grows to full
  double clear_floor = 0.5;         // 1, q_clear of fingers that touch a neighbour
  double clear_scale = 0.01;        // m, finger clearance from which q_clear is 1
  double cavity_factor = 0.3;       // 1, q_cavity of a finger inside the object's cavity
};
MECHSEARCH_DECLARE_JSON(JawQualityParams);

// the planners' own parameters; the tools' sizes come from ToolSpec (heap.tools), the
// same values the simulated tools are built from
struct PlannerConfig {
  double max_approach_angle = 30.0;  // degrees from the camera axis
  double seal_tolerance = 0.003;     // m, ring points off the plane
  // suction: a visible point inside the cup's footprint more than this far above the grasp
  // point, along the approach, blocks the cup's way down (the cup seals where it stops only
  // within 2 cm of the surface, and a neighbour's collision hulls lie up to 1 cm outside
  // what the camera sees); 0: the path is not checked
  double cup_path_tolerance = 0.01;
  double friction = 0.8;
  double push_height = 0.012;  // pusher bottom above the floor, m
  double push_length = 0.12;   // m, at most
  int samples = 64;            // candidates per call
  JawQualityParams jaw;        // the parallel-jaw planner's grasp model
  // each image planner's quality mapped to the fraction of such grasps that held, so that
  // the two grippers' grasps compare as GQ-CNN's do (empty: the planner's own quality)
  QualityCalibration suction_calibration = PhysicalSuctionCalibration();
  QualityCalibration jaw_calibration = PhysicalJawCalibration();
};
MECHSEARCH_DECLARE_JSON(PlannerConfig);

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

std::unique_ptr<ActionPlanner> MakeSuctionPlanner(const ToolSpec& tools = {},
                                                  const PlannerConfig& config = {});
std::unique_ptr<ActionPlanner> MakeParallelJawPlanner(const ToolSpec& tools = {},
                                                      const PlannerConfig& config = {});
std::unique_ptr<ActionPlanner> MakePushPlanner(const ToolSpec& tools = {},
                                               const PlannerConfig& config = {});
std::unique_ptr<ActionPlanner> MakePlanner(Primitive p, const ToolSpec& tools = {},
                                           const PlannerConfig& config = {});

}  // namespace mechsearch
