#include "planner_common.h"

#include <algorithm>
#include <cmath>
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
  const Eigen::Vector3d up = -approach.normalized();
  if (up.z() <= 1e-6 || top <= point.z()) return 0.0;
  // the cylinder from the point up to the top projects inside the box of its end discs
  const Eigen::Isometry3d camera_from_world = obs.camera.world_from_camera.inverse();
  const Eigen::Vector3d end = point + (top - point.z()) / up.z() * up;
  int u0 = obs.points.cols, v0 = obs.points.rows, u1 = -1, v1 = -1;
  for (const Eigen::Vector3d& w : {point, end}) {
    const Eigen::Vector3d c = camera_from_world * w;
    if (c.z() <= 1e-3) return 0.0;
    const Eigen::Vector2d px = obs.camera.Project(c);
    const int r = static_cast<int>(std::ceil(radius * obs.camera.fx / c.z())) + 1;
    u0 = std::min(u0, static_cast<int>(std::floor(px.x())) - r);
    v0 = std::min(v0, static_cast<int>(std::floor(px.y())) - r);
    u1 = std::max(u1, static_cast<int>(std::ceil(px.x())) + r);
    v1 = std::max(v1, static_cast<int>(std::ceil(px.y())) + r);
  }
  u0 = std::max(u0, 0), v0 = std::max(v0, 0);
  u1 = std::min(u1, obs.points.cols - 1), v1 = std::min(v1, obs.points.rows - 1);
  // every visible point inside the cylinder: the highest along the axis
  double highest = 0.0;
  for (int v = v0; v <= v1; ++v) {
    const cv::Vec3f* row = obs.points.ptr<cv::Vec3f>(v);
    for (int u = u0; u <= u1; ++u) {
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
