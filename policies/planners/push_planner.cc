// Push planner (seed IV-B): the most free point p' is the maximum of the distance transform
// of the free bin floor (away from walls and objects); the push runs along a line through
// the object's estimated centre of mass, as close as possible to the direction of p', from
// a start where the closed gripper is not in collision. Quality 1 if such a push exists.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "../src/planner_common.h"
#include "mechsearch/policies/planner.h"

namespace mechsearch {
namespace {

using planning::ObjectView;

class PushPlanner final : public ActionPlanner {
 public:
  PushPlanner(const ToolSpec& tools, const PlannerConfig& c) : tools_(tools), config_(c) {}
  Primitive primitive() const override { return Primitive::kPush; }

  Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t /*seed*/) const override {
    std::string reason;
    std::optional<ObjectView> view = planning::ViewObject(obs, mask, reason);
    if (!view) return planning::NoAction(Primitive::kPush, reason);
    const BinSpec& bin = obs.bin;
    const double margin = tools_.pusher_size;
    // free floor: inside the walls (with a margin) and nothing higher than a few mm
    cv::Mat free_space(obs.depth.size(), CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < free_space.rows; ++v) {
      for (int u = 0; u < free_space.cols; ++u) {
        const cv::Vec3f p = obs.points.at<cv::Vec3f>(v, u);
        if (!std::isfinite(p[2])) continue;
        const bool inside = std::abs(static_cast<double>(p[0])) < bin.InnerHalfX() - margin &&
                            std::abs(static_cast<double>(p[1])) < bin.InnerHalfY() - margin;
        if (inside && p[2] < 0.005f) free_space.at<unsigned char>(v, u) = 255;
      }
    }
    cv::Mat distance;
    cv::distanceTransform(free_space, distance, cv::DIST_L2, 5);
    double max_distance = 0;
    cv::Point most_free;
    cv::minMaxLoc(distance, nullptr, &max_distance, nullptr, &most_free);
    if (max_distance <= 0) return planning::NoAction(Primitive::kPush, "no free space in the bin");
    const Eigen::Vector3d goal_point = planning::PointAt(obs, most_free.x, most_free.y);
    const Eigen::Vector3d com = view->centroid;
    Eigen::Vector2d toward = (goal_point - com).head<2>();
    if (toward.norm() < 1e-3)
      return planning::NoAction(Primitive::kPush, "the object already sits in the most free spot");
    toward.normalize();
    // the object's visible points, to find how far it reaches behind its centre
    std::vector<Eigen::Vector2d> xy;
    for (int v = view->box.y; v < view->box.br().y; ++v) {
      for (int u = view->box.x; u < view->box.br().x; ++u) {
        if (view->mask.at<unsigned char>(v, u))
          xy.push_back(planning::PointAt(obs, u, v).head<2>());
      }
    }
    // directions closest to the free one first
    for (int k = 0; k <= 18; ++k) {
      const double delta = (k % 2 ? 1 : -1) * ((k + 1) / 2) * 10.0 * std::numbers::pi / 180.0;
      const Eigen::Vector2d d = Eigen::Rotation2Dd(delta) * toward;
      double behind = 0;
      for (const Eigen::Vector2d& q : xy) behind = std::max(behind, -(q - com.head<2>()).dot(d));
      const Eigen::Vector2d start = com.head<2>() - d * (behind + tools_.pusher_size / 2 + 0.01);
      if (!StartIsFree(obs, start, d)) continue;
      const double reach =
          std::min(config_.push_length, (goal_point.head<2>() - com.head<2>()).norm());
      Eigen::Vector2d end = com.head<2>() + d * reach;
      end.x() = std::clamp(end.x(), -bin.InnerHalfX() + margin, bin.InnerHalfX() - margin);
      end.y() = std::clamp(end.y(), -bin.InnerHalfY() + margin, bin.InnerHalfY() - margin);
      Action a;
      a.primitive = Primitive::kPush;
      a.valid = true;
      a.quality = 1.0;
      a.position = Eigen::Vector3d(start.x(), start.y(), config_.push_height);
      a.end = Eigen::Vector3d(end.x(), end.y(), config_.push_height);
      a.direction = Eigen::Vector3d(d.x(), d.y(), 0);
      const Eigen::Vector2d uv =
          obs.camera.Project(obs.camera.world_from_camera.inverse() * a.position);
      a.pixel_u = static_cast<int>(uv.x());
      a.pixel_v = static_cast<int>(uv.y());
      return a;
    }
    return planning::NoAction(Primitive::kPush,
                              "no collision-free start for a push through the centre of mass");
  }

 private:
  // the pusher's footprint at the start holds nothing above its bottom, inside the walls
  bool StartIsFree(const Observation& obs, const Eigen::Vector2d& start,
                   const Eigen::Vector2d& d) const {
    const double half = tools_.pusher_size / 2 + 0.003;
    const Eigen::Vector2d side(-d.y(), d.x());
    if (std::abs(start.x()) > obs.bin.InnerHalfX() - half ||
        std::abs(start.y()) > obs.bin.InnerHalfY() - half)
      return false;
    for (double a = -half; a <= half + 1e-9; a += 0.003) {
      for (double b = -half; b <= half + 1e-9; b += 0.003) {
        const Eigen::Vector2d q = start + a * d + b * side;
        const Eigen::Vector2d uv = obs.camera.Project(obs.camera.world_from_camera.inverse() *
                                                      Eigen::Vector3d(q.x(), q.y(), 0.0));
        const float h = planning::HeightAt(obs, static_cast<int>(std::lround(uv.x())),
                                           static_cast<int>(std::lround(uv.y())));
        if (!std::isfinite(h) || static_cast<double>(h) > config_.push_height - 0.002) return false;
      }
    }
    return true;
  }

  ToolSpec tools_;
  PlannerConfig config_;
};

}  // namespace

std::unique_ptr<ActionPlanner> MakePushPlanner(const ToolSpec& tools, const PlannerConfig& config) {
  return std::make_unique<PushPlanner>(tools, config);
}

}  // namespace mechsearch
