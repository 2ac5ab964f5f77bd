// Suction planner: sample points on the goal mask, fit the surface under the cup from the
// depth image, score the seal (a ring at the cup radius close to a plane), the approach
// angle, and how well the seal resists gravity about the estimated centre of mass; the best
// is the best whose way down the cup is clear in the depth image.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "../src/planner_common.h"
#include "mechsearch/base/random.h"
#include "mechsearch/policies/planner.h"

namespace mechsearch {
namespace {

using planning::ObjectView;

class SuctionPlanner final : public ActionPlanner {
 public:
  SuctionPlanner(const ToolSpec& tools, const PlannerConfig& c) : tools_(tools), config_(c) {
    config_.suction_calibration.Validate();
  }
  Primitive primitive() const override { return Primitive::kSuction; }

  Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t seed) const override {
    std::string reason;
    std::optional<ObjectView> view = planning::ViewObject(obs, mask, reason);
    if (!view) return planning::NoAction(Primitive::kSuction, reason);
    // the cup's lip must lie on the object: keep pixels a cup radius inside the mask
    const double ppm = planning::PixelsPerMetre(obs, view->median_depth);
    const int radius_px = std::max(1, static_cast<int>(std::ceil(tools_.cup_radius * ppm)));
    cv::Mat inner;
    cv::erode(view->mask, inner,
              cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius_px + 1, 2 * radius_px + 1}));
    std::vector<cv::Point> candidates;
    cv::findNonZero(inner, candidates);
    if (candidates.empty())
      return planning::NoAction(Primitive::kSuction, "the visible surface is smaller than the cup");
    Rng rng(seed);
    const Eigen::Vector3d camera_axis = obs.camera.world_from_camera.linear().col(2);
    const double max_angle = config_.max_approach_angle * std::numbers::pi / 180.0;
    Action best = planning::NoAction(
        Primitive::kSuction, "no candidate point seals within 30 degrees of the camera axis");
    // the cup's way down is checked on candidates that would be the best so far
    const bool check_path = config_.cup_path_tolerance > 0.0;
    const double top = check_path ? planning::HighestPoint(obs) : 0.0;
    int blocked = 0;
    for (int i = 0; i < config_.samples; ++i) {
      const cv::Point c = candidates[rng.Index(candidates.size())];
      const Eigen::Vector3d p = planning::PointAt(obs, c.x, c.y);
      // the ring of lip points, found in the image at the cup radius
      std::vector<Eigen::Vector3d> ring;
      for (int k = 0; k < 8; ++k) {
        const double phi = 2.0 * std::numbers::pi * k / 8;
        const int u = c.x + static_cast<int>(std::lround(radius_px * std::cos(phi)));
        const int v = c.y + static_cast<int>(std::lround(radius_px * std::sin(phi)));
        if (!view->mask.at<unsigned char>(v, u)) break;
        ring.push_back(planning::PointAt(obs, u, v));
      }
      if (ring.size() < 8) continue;
      // plane through the centre and the ring (least squares)
      Eigen::Vector3d mean = p;
      for (const Eigen::Vector3d& q : ring) mean += q;
      mean /= 9.0;
      Eigen::Matrix3d cov = (p - mean) * (p - mean).transpose();
      for (const Eigen::Vector3d& q : ring) cov += (q - mean) * (q - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      Eigen::Vector3d n = eig.eigenvectors().col(0);
      if (n.dot(camera_axis) > 0) n = -n;  // facing the camera
      double deviation = std::abs(n.dot(p - mean));
      for (const Eigen::Vector3d& q : ring)
        deviation = std::max(deviation, std::abs(n.dot(q - mean)));
      const double angle = std::acos(std::clamp(-n.dot(camera_axis), -1.0, 1.0));
      if (angle > max_angle) continue;
      // seal, gravity moment about the centre of mass, approach angle, neighbours on top
      const double q_seal = std::clamp(1.0 - deviation / config_.seal_tolerance, 0.0, 1.0);
      const double lever = (p - view->centroid).head<2>().norm();
      const double q_wrench = std::exp(-lever / 0.04);
      const double q_angle = 1.0 - 0.5 * angle / max_angle;
      const double q_free = 1.0 - 0.9 * view->occluded_border;
      const double q = q_seal * q_wrench * q_angle * q_free;
      if (!best.valid || q > best.quality) {
        // a cup stopped on something above the surface does not seal
        if (check_path && planning::CylinderPathObstacle(obs, p, -n, tools_.cup_radius, top) >
                              config_.cup_path_tolerance) {
          ++blocked;
          continue;
        }
        best.valid = true;
        best.reason.clear();
        best.quality = q;
        best.position = p;
        best.direction = -n;
        best.pixel_u = c.x;
        best.pixel_v = c.y;
      }
    }
    if (!best.valid && blocked > 0)
      best.reason =
          "something lies in the cup's way down to every sampled point within the approach limit";
    // the best candidate's quality as the fraction of such grasps that held
    if (best.valid) best.quality = config_.suction_calibration(best.quality);
    return best;
  }

 private:
  ToolSpec tools_;
  PlannerConfig config_;
};

}  // namespace

std::unique_ptr<ActionPlanner> MakeSuctionPlanner(const ToolSpec& tools,
                                                  const PlannerConfig& config) {
  return std::make_unique<SuctionPlanner>(tools, config);
}

}  // namespace mechsearch
