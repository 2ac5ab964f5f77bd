// Depth image utilities: deprojection with a pinhole camera.
// (unit conversion of depth images lives in sim/image_io.h, beside the writers)
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mechsearch/sim/camera.h"

namespace mechsearch {

// valid pixels of a depth image as points in the camera frame (OpenCV convention);
// with a mask (CV_8U), only the pixels where it is non-zero.
std::vector<Eigen::Vector3d> DeprojectDepth(const cv::Mat& depth_m, const Camera& camera,
                                            const cv::Mat& mask = cv::Mat());

// the same points in the world frame
std::vector<Eigen::Vector3d> DeprojectToWorld(const cv::Mat& depth_m, const Camera& camera,
                                              const cv::Mat& mask = cv::Mat());

// the world point of every pixel (CV_32FC3, x y z in metres; NaN where depth is invalid)
cv::Mat WorldPointImage(const cv::Mat& depth_m, const Camera& camera);

// unit surface normals (CV_32FC3, world frame, facing the camera; NaN where unknown) from
// central differences of the world points `step` pixels apart
cv::Mat NormalImage(const cv::Mat& world_points, int step = 2);

}  // namespace mechsearch
