// Parallel-jaw planner: top-down antipodal grasps. Grasp axes are sampled through points of
// the goal mask; the contacts are where the axis leaves the mask. A candidate is kept when
// the outline normals pass the friction-cone test, it fits the jaws, and the open fingers,
// their closing sweep and the palm clear the depth image; its quality is a product of
// factors, one per way a grasp fails physically (friction-cone margin, gravity's moment,
// grasp depth, contact separation, face or point contact, contact on an occluder's edge,
// finger clearance, a finger inside a cavity).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "../src/planner_common.h"
#include "mechsearch/base/random.h"
#include "mechsearch/policies/planner.h"

namespace mechsearch {
namespace {

using planning::ObjectView;

class ParallelJawPlanner final : public ActionPlanner {
 public:
  explicit ParallelJawPlanner(const PlannerConfig& c) : config_(c) {}
  Primitive primitive() const override { return Primitive::kParallelJaw; }

  Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t seed) const override {
    std::string reason;
    std::optional<ObjectView> view = planning::ViewObject(obs, mask, reason);
    if (!view) return planning::NoAction(Primitive::kParallelJaw, reason);
    const double ppm = planning::PixelsPerMetre(obs, view->median_depth);
    // outline normals from the smoothed mask's gradient (pointing outward)
    cv::Mat soft, gx, gy;
    view->mask.convertTo(soft, CV_32F, 1.0 / 255);
    cv::GaussianBlur(soft, soft, {7, 7}, 1.5);
    cv::Sobel(soft, gx, CV_32F, 1, 0, 3);
    cv::Sobel(soft, gy, CV_32F, 0, 1, 3);
    std::vector<cv::Point> pixels;
    cv::findNonZero(view->mask, pixels);
    // holes of the mask (a cup's or ring's opening seen from above): a finger placed in one
    // pinches a wall from inside the object's own cavity
    cv::Mat holes;
    {
      cv::Mat padded;
      cv::copyMakeBorder(view->mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(255));
      holes = ~padded(cv::Rect(1, 1, view->mask.cols, view->mask.rows));
    }
    const Eigen::Matrix3d r = obs.camera.world_from_camera.linear();
    const double cone = std::atan(config_.friction);
    const int max_walk = static_cast<int>(config_.jaw_opening * ppm * 1.5) + 4;
    // the mask's minor axis: the narrow way across the object, tried for half the samples
    cv::Moments mom = cv::moments(view->mask, true);
    const double minor = 0.5 * std::atan2(2 * mom.mu11, mom.mu20 - mom.mu02) + std::numbers::pi / 2;
    // distance in pixels from c along dir to the last mask pixel (-1: wider than the jaws)
    auto walk = [&](cv::Point2d c0, const Eigen::Vector2d& dir) {
      for (int s = 1; s <= max_walk; ++s) {
        const cv::Point q(static_cast<int>(std::lround(c0.x + s * dir.x())), static_cast<int>(std::lround(c0.y + s * dir.y())));
        if (q.x < 0 || q.y < 0 || q.x >= mask.cols || q.y >= mask.rows || !view->mask.at<unsigned char>(q)) return s - 1;
      }
      return -1;
    };
    Rng rng(seed);
    Action best = planning::NoAction(Primitive::kParallelJaw, "no antipodal pair fits the 5 cm jaws with clear fingers");
    for (int i = 0; i < config_.samples; ++i) {
      const cv::Point c = pixels[rng.Index(pixels.size())];
      const double theta = i % 2 ? minor + 0.3 * (rng.Uniform() - 0.5) : std::numbers::pi * rng.Uniform();
      const Eigen::Vector2d axis_img(std::cos(theta), std::sin(theta));
      // walk both ways to the outline
      cv::Point ends[2];
      bool closed = true;
      for (int side = 0; side < 2 && closed; ++side) {
        const double sgn = side == 0 ? -1.0 : 1.0;
        cv::Point last = c;
        bool left = false;
        for (int s = 1; s <= max_walk; ++s) {
          const cv::Point q(c.x + static_cast<int>(std::lround(sgn * s * axis_img.x())),
                            c.y + static_cast<int>(std::lround(sgn * s * axis_img.y())));
          if (q.x < 0 || q.y < 0 || q.x >= mask.cols || q.y >= mask.rows || !view->mask.at<unsigned char>(q)) {
            left = true;
            break;
          }
          last = q;
        }
        closed = left;
        ends[side] = last;
      }
      if (!closed) continue;  // wider than the jaws along this axis
      const Eigen::Vector3d p0 = planning::PointAt(obs, ends[0].x, ends[0].y);
      const Eigen::Vector3d p1 = planning::PointAt(obs, ends[1].x, ends[1].y);
      Eigen::Vector3d axis = p1 - p0;
      axis.z() = 0;
      const double width = axis.norm();
      if (width < 0.004 || width > config_.jaw_opening - 2 * 0.004) continue;
      axis /= width;
      // a contact facing a hole of the object means a finger inside its cavity
      bool into_cavity = false;
      for (int side = 0; side < 2; ++side) {
        const double sgn = side == 0 ? -1.0 : 1.0;
        const cv::Point beyond(ends[side].x + static_cast<int>(std::lround(3 * sgn * axis_img.x())),
                               ends[side].y + static_cast<int>(std::lround(3 * sgn * axis_img.y())));
        if (beyond.x >= 0 && beyond.y >= 0 && beyond.x < mask.cols && beyond.y < mask.rows && holes.at<unsigned char>(beyond)) {
          into_cavity = true;
        }
      }
      // friction cone: each outline normal within atan(mu) of the grasp axis
      double worst = 0;
      for (int side = 0; side < 2; ++side) {
        const cv::Point e = ends[side];
        Eigen::Vector3d n = r * Eigen::Vector3d(-gx.at<float>(e), -gy.at<float>(e), 0.0);
        n.z() = 0;
        if (n.norm() < 1e-6) {
          worst = 10;
          break;
        }
        n.normalize();
        const Eigen::Vector3d outward = side == 0 ? -axis : axis;
        worst = std::max(worst, std::acos(std::clamp(n.dot(outward), -1.0, 1.0)));
      }
      if (worst > cone) continue;
      // grasp height: below the top of the object between the contacts, above what surrounds it
      double top = -1e9;
      for (int s = 0; s <= 16; ++s) {
        const int u = ends[0].x + (ends[1].x - ends[0].x) * s / 16, v = ends[0].y + (ends[1].y - ends[0].y) * s / 16;
        top = std::max(top, static_cast<double>(planning::HeightAt(obs, u, v)));
      }
      // fingers: each comes down open (half the opening from the centre) and sweeps in to
      // its contact, so everything from the contact out to the open finger's back face
      // must be below the grasp height
      const double half_w = config_.finger_width / 2;
      const Eigen::Vector3d across(-axis.y(), axis.x(), 0);
      const Eigen::Matrix<double, 3, 4> camera_from_world = obs.camera.world_from_camera.inverse().matrix().topRows<3>();
      auto height_below = [&](const Eigen::Vector3d& w) {
        const Eigen::Vector2d uv = obs.camera.Project(camera_from_world * w.homogeneous());
        return planning::HeightAt(obs, static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
      };
      const double sweep = std::max(0.0, config_.jaw_opening / 2 - width / 2) + config_.finger_thickness;
      double below = 1e9, obstacle = -1e9;
      for (int side = 0; side < 2; ++side) {
        const Eigen::Vector3d base = (side == 0 ? p0 : p1);
        const Eigen::Vector3d out = side == 0 ? -axis : axis;
        for (double a = 0.002; a <= sweep + 1e-9; a += 0.002) {
          for (double b = -half_w; b <= half_w + 1e-9; b += 0.004) {
            const float h = height_below(base + a * out + b * across);
            if (!std::isfinite(h)) continue;
            if (std::abs(b) < 0.003 && a < 0.005) below = std::min(below, static_cast<double>(h));
            obstacle = std::max(obstacle, static_cast<double>(h));
          }
        }
      }
      // the palm, a finger length above the fingertips, spans the open jaws and the fingers
      const Eigen::Vector3d mid = 0.5 * (p0 + p1);
      const double palm_half = config_.jaw_opening / 2 + config_.finger_thickness;
      double palm_obstacle = -1e9;
      for (double a = -palm_half; a <= palm_half + 1e-9; a += 0.004) {
        for (double b = -half_w; b <= half_w + 1e-9; b += 0.005) {
          const float h = height_below(mid + a * axis + b * across);
          if (std::isfinite(h)) palm_obstacle = std::max(palm_obstacle, static_cast<double>(h));
        }
      }
      if (below > 1e8) continue;
      // fingertips stop 8 mm above what is beside the object: lower, they scrape the floor
      // (or the object underneath) as they close and the grasp is lost (measured: 74-82%
      // of jaw grasps held with under 5 mm to spare, 99% with 8-12 mm)
      const double depth_in = std::min(0.03, top - below - 0.008);
      if (depth_in < 0.005) continue;  // too flat to pinch
      const double grasp_z = top - depth_in;
      // fingers land on something higher than the grasp height: a collision
      const double clearance = grasp_z - obstacle;
      if (clearance < -0.002) continue;
      if (palm_obstacle > grasp_z + config_.finger_length - 0.002) continue;  // the palm would hit it
      // the outline under each finger's width: straight (a face the finger lies on) or
      // curved (a point contact the object can turn about)
      const Eigen::Vector2d across_img(-axis_img.y(), axis_img.x());
      const double half_w_px = half_w * ppm;
      double spread = 0;
      for (int side = 0; side < 2; ++side) {
        const Eigen::Vector2d dir = side == 0 ? -axis_img : axis_img;
        int lo = 1 << 20, hi = -1;
        for (double b : {-half_w_px, -0.5 * half_w_px, 0.0, 0.5 * half_w_px, half_w_px}) {
          const int reach = walk(cv::Point2d(c.x + b * across_img.x(), c.y + b * across_img.y()), dir);
          if (reach < 0) { hi = lo + max_walk; break; }
          lo = std::min(lo, reach), hi = std::max(hi, reach);
        }
        spread = std::max(spread, (hi - lo) / ppm);
      }
      // an outline that is another object's edge lying over the goal (the goal goes on
      // beneath it) rather than the goal's own side: just beyond the contact is higher
      double occluder_step = -1;
      for (int side = 0; side < 2; ++side) {
        const double sgn = side == 0 ? -1.0 : 1.0;
        const float h_edge = planning::HeightAt(obs, ends[side].x, ends[side].y);
        for (int k = 1; k <= 3; ++k) {
          const float h = planning::HeightAt(obs, ends[side].x + static_cast<int>(std::lround(k * sgn * axis_img.x())),
                                             ends[side].y + static_cast<int>(std::lround(k * sgn * axis_img.y())));
          if (std::isfinite(h)) occluder_step = std::max(occluder_step, static_cast<double>(h - h_edge));
        }
      }
      // the quality: a product of factors in [0, 1], each a way the grasp fails physically
      // friction-cone margin of the outline normals (slips when near the cone's edge)
      const double q_fc = 1.0 - worst / cone;
      // gravity's moment about the grasp axis (the object turns out of the jaws)
      const Eigen::Vector3d centre = 0.5 * (p0 + p1);
      const Eigen::Vector3d to_com = view->centroid - centre;
      const double lever = std::abs(to_com.head<2>().dot(across.head<2>()));
      const double q_com = std::exp(-lever / 0.06);
      // how much of the object's side the fingers hold
      const double q_depth = std::min(1.0, depth_in / 0.015);
      // friction at two contacts a width apart resists moments in proportion to it
      const double q_sep = std::min(1.0, width / 0.03);
      // a finger lying on a straight face holds; on a curved outline it is a point contact
      const double q_face = std::exp(-spread / 0.02);
      // a contact on an occluder's edge is not on the goal's side at all
      const double q_edge = 1.0 - 0.7 * std::clamp((occluder_step + 0.005) / 0.01, 0.0, 1.0);
      // fingers that pass neighbours by a few millimetres push them as they close
      const double q_clear = 0.5 + 0.5 * std::clamp(clearance / 0.01, 0.0, 1.0);
      const double q_cavity = into_cavity ? 0.3 : 1.0;
      const double q = q_fc * q_com * q_depth * q_sep * q_face * q_edge * q_clear * q_cavity;
      if (!best.valid || q > best.quality) {
        best.valid = true;
        char note[224];
        std::snprintf(note, sizeof(note),
                      "fc=%.2f com=%.2f depth=%.3f sep=%.2f face=%.2f edge=%.2f clear=%.2f cavity=%.1f width=%.3f spread=%.4f "
                      "occl=%.4f lever=%.4f gap=%.3f top=%.3f",
                      q_fc, q_com, depth_in, q_sep, q_face, q_edge, q_clear, q_cavity, width, spread, occluder_step, lever,
                      clearance, top);
        best.reason = note;
        best.quality = q;
        best.position = Eigen::Vector3d(centre.x(), centre.y(), grasp_z);
        best.direction = axis;
        best.width = width;
        best.pixel_u = c.x;
        best.pixel_v = c.y;
      }
    }
    return best;
  }

 private:
  PlannerConfig config_;
};

}  // namespace

std::unique_ptr<ActionPlanner> MakeParallelJawPlanner(const PlannerConfig& config) {
  return std::make_unique<ParallelJawPlanner>(config);
}

}  // namespace mechsearch
