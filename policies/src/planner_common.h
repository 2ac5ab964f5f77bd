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

// the highest visible point of the scene, m (the bin's rim or the heap's top)
double HighestPoint(const Observation& obs);

// how high above `point`, measured back along `approach`, a cylinder of `radius` coming
// down along `approach` (a unit vector into the surface) first meets a visible point inside
// its footprint, m; 0 when nothing the camera sees lies in its way, infinity when the
// path cannot be seen (an approach not from above, or a part of it behind the camera).
// Points from `point` up to `top` (world z) are searched. Only visible surfaces are known:
// an overhang the camera cannot see is not found.
double CylinderPathObstacle(const Observation& obs, const Eigen::Vector3d& point,
                            const Eigen::Vector3d& approach, double radius, double top);

// pixels per metre at a depth
inline double PixelsPerMetre(const Observation& obs, double depth) {
  return obs.camera.fx / std::max(depth, 1e-3);
}

}  // namespace mechsearch::planning
