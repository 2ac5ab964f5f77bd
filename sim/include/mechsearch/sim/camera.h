// Pinhole camera with OpenCV conventions: x right, y down, z forward; depth is planar z.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mechsearch/base/json_fields.h"

namespace mechsearch {

// intrinsics and pose of a pinhole camera. MuJoCo renders square pixels with the
// principal point at the image centre, so fx = fy and (cx, cy) = ((w-1)/2, (h-1)/2) are
// what the renderer produces; other values are rejected by the renderer.
// Value type: copyable, movable.
struct Camera {
  int width = 512;
  int height = 384;
  double fx = 552.5;
  double fy = 552.5;
  double cx = 255.5;
  double cy = 191.5;
  // camera-to-world transform in the OpenCV camera frame
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();

  // pixel (u, v) with planar depth z to a point in the camera frame
  Eigen::Vector3d Deproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  // camera-frame point to pixel coordinates
  Eigen::Vector2d Project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
  // vertical field of view in degrees (MuJoCo's fovy)
  double FovyDegrees() const;
};
// JSON: the intrinsics and world_from_camera as a 4x4 row-major matrix
MECHSEARCH_DECLARE_JSON(Camera);

// the default overhead camera: 512x384, f = 552.5 px, `height` metres above the bin
// floor centre, looking straight down, image x along world +x and image y along world -y.
Camera OverheadCamera(double height = 0.8);

// a camera at `eye` looking at `target`, with image "up" as close to world `up` as it can.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up);

}  // namespace mechsearch
