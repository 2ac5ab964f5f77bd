#include "planner_common.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace mechsearch::planning {

Action NoAction(Primitive p, std::string reason) {
  Action a;
  a.primitive = p;
  a.valid = false;
  a.reason = std::move(reason);
  return a;
}

std::optional<ObjectView> ViewObject(const Observation& obs, const cv::Mat& mask,
                                     std::string& reason) {
  if (mask.empty() || mask.type() != CV_8UC1) {
    reason = "empty mask";
    return std::nullopt;
  }
  if (mask.size() != obs.depth.size()) {
    reason = "mask size does not match the image";
    return std::nullopt;
  }
  ObjectView view;
  // goal pixels with a valid depth return
  cv::Mat valid = obs.depth > 0;
  view.mask = mask & valid;
  view.pixels = cv::countNonZero(view.mask);
  if (cv::countNonZero(mask) == 0) {
    reason = "empty mask";
    return std::nullopt;
  }
  if (view.pixels < 20) {
    reason = "no valid depth on the object";
    return std::nullopt;
  }
  // the box of the pixels themselves: OpenCV 4.6's boundingRect of a mask image is wrong
  // for some widths
  std::vector<cv::Point> nonzero;
  cv::findNonZero(view.mask, nonzero);
  view.box = cv::boundingRect(nonzero);
  // an object cut by the image border may continue outside the view
  if (view.box.x == 0 || view.box.y == 0 || view.box.br().x >= mask.cols ||
      view.box.br().y >= mask.rows) {
    reason = "the object touches the image border";
    return std::nullopt;
  }
  // centroid, top and median depth of the visible surface
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<float> depths;
  view.top = -1e9;
  for (int v = view.box.y; v < view.box.br().y; ++v) {
    const unsigned char* m = view.mask.ptr<unsigned char>(v);
    for (int u = view.box.x; u < view.box.br().x; ++u) {
      if (!m[u]) continue;
      const Eigen::Vector3d p = PointAt(obs, u, v);
      sum += p;
      view.top = std::max(view.top, p.z());
      depths.push_back(obs.depth.at<float>(v, u));
    }
  }
  view.centroid = sum / view.pixels;
  std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2),
                   depths.end());
  view.median_depth = depths[depths.size() / 2];
  // occlusion: outline pixels whose outside neighbour is clearly higher than the object
  cv::Mat ring;
  cv::dilate(view.mask, ring, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  ring &= ~mask;
  int border = 0, higher = 0;
  for (int v = std::max(0, view.box.y - 4); v < std::min(mask.rows, view.box.br().y + 4); ++v) {
    for (int u = std::max(0, view.box.x - 4); u < std::min(mask.cols, view.box.br().x + 4); ++u) {
      if (!ring.at<unsigned char>(v, u)) continue;
      const float h = HeightAt(obs, u, v);
      if (!std::isfinite(h)) continue;
      ++border;
      // the nearest object pixel's height, searched in a small window
      float inside = -1e9f;
      for (int dv = -3; dv <= 3; ++dv) {
        for (int du = -3; du <= 3; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= mask.cols || vv >= mask.rows ||
              !view.mask.at<unsigned char>(vv, uu))
            continue;
          inside = std::max(inside, HeightAt(obs, uu, vv));
        }
      }
      if (inside > -1e8f && h > inside + 0.005f) ++higher;
    }
  }
  view.occluded_border = border > 0 ? static_cast<double>(higher) / border : 0.0;
  return view;
}

double HighestPoint(const Observation& obs) {
  double top = -1e9;
  for (int v = 0; v < obs.points.rows; ++v) {
    const cv::Vec3f* row = obs.points.ptr<cv::Vec3f>(v);
    for (int u = 0; u < obs.points.cols; ++u) {
      if (std::isfinite(row[u][2])) top = std::max(top, static_cast<double>(row[u][2]));
    }
  }
  return top;
}

double CylinderPathObstacle(const Observation& obs, const Eigen::Vector3d& point,
                            const Eigen::Vector3d& approach, double radius, double top) {
  constexpr double kUnknown = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d up = -approach.normalized();
  // an approach that does not come from above cannot be checked from above: blocked
  if (up.z() <= 1e-6) return kUnknown;
  if (top <= point.z()) return 0.0;
  // the cylinder from the point up to where its lowest rim point is at the top (a tilted
  // cylinder's rim reaches r sin(tilt) below its axis)
  const double sin_tilt = std::sqrt(std::max(0.0, 1.0 - up.z() * up.z()));
  const Eigen::Vector3d end = point + (top - point.z() + radius * sin_tilt) / up.z() * up;
  // it projects inside the box of its two end discs' projections (16 rim points each, and
  // a pixel for the polygon's chords)
  const Eigen::Isometry3d camera_from_world = obs.camera.world_from_camera.inverse();
  const Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  double u0 = obs.points.cols, v0 = obs.points.rows, u1 = -1, v1 = -1;
  for (const Eigen::Vector3d& centre : {point, end}) {
    for (int k = 0; k < 16; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / 16;
      const Eigen::Vector3d c =
          camera_from_world * (centre + radius * (std::cos(phi) * e1 + std::sin(phi) * e2));
      if (c.z() <= 1e-3) return kUnknown;  // behind the camera: not seen
      const Eigen::Vector2d px = obs.camera.Project(c);
      u0 = std::min(u0, px.x()), v0 = std::min(v0, px.y());
      u1 = std::max(u1, px.x()), v1 = std::max(v1, px.y());
    }
  }
  const int iu0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
  const int iv0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
  const int iu1 = std::min(obs.points.cols - 1, static_cast<int>(std::ceil(u1)) + 1);
  const int iv1 = std::min(obs.points.rows - 1, static_cast<int>(std::ceil(v1)) + 1);
  // every visible point inside the cylinder: the highest along the axis
  double highest = 0.0;
  for (int v = iv0; v <= iv1; ++v) {
    const cv::Vec3f* row = obs.points.ptr<cv::Vec3f>(v);
    for (int u = iu0; u <= iu1; ++u) {
      if (!std::isfinite(row[u][2])) continue;
      const Eigen::Vector3d d = Eigen::Vector3d(row[u][0], row[u][1], row[u][2]) - point;
      const double h = d.dot(up);
      if (h <= highest) continue;
      if ((d - h * up).squaredNorm() < radius * radius) highest = h;
    }
  }
  return highest;
}

}  // namespace mechsearch::planning
