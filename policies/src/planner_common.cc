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

}  // namespace mechsearch::planning
