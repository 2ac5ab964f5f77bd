// Internals shared by the planners: mask checks, object statistics from depth.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mechsearch/policies/observation.h"
#include "mechsearch/sim/action.h"

namespace mechsearch::planning {

// what the planners know about the goal object from its visible pixels
struct ObjectView {
  cv::Mat mask;  // goal pixels with valid depth (CV_8U)
  int pixels = 0;
  Eigen::Vector3d centroid;  // mean world point of the visible surface
  double top = 0;            // highest visible point, m
  double median_depth = 0;   // m
  cv::Rect box;
  double occluded_border = 0;  // fraction of the outline where a neighbour lies higher
};

// checks the mask against the observation; returns the view, or the reason it is unusable
std::optional<ObjectView> ViewObject(const Observation& obs, const cv::Mat& mask,
                                     std::string& reason);

// an invalid action of a primitive with a reason
Action NoAction(Primitive p, std::string reason);

// world height (z) at a pixel, NaN when unknown
inline float HeightAt(const Observation& obs, int u, int v) {
  if (u < 0 || v < 0 || u >= obs.points.cols || v >= obs.points.rows)
    return std::numeric_limits<float>::quiet_NaN();
  return obs.points.at<cv::Vec3f>(v, u)[2];
}

inline Eigen::Vector3d PointAt(const Observation& obs, int u, int v) {
  const cv::Vec3f p = obs.points.at<cv::Vec3f>(v, u);
  return {p[0], p[1], p[2]};
}

// pixels per metre at a depth
inline double PixelsPerMetre(const Observation& obs, double depth) {
  return obs.camera.fx / std::max(depth, 1e-3);
}

}  // namespace mechsearch::planning
