#include "mechsearch/sim/camera.h"

#include <cmath>
#include <numbers>

namespace mechsearch {

double Camera::FovyDegrees() const {
  return 2.0 * std::atan(0.5 * height / fy) * 180.0 / std::numbers::pi;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up) {
  // OpenCV frame: z toward the target, y down (against `up`), x = y cross z
  Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d down = -up;
  Eigen::Vector3d y = (down - down.dot(z) * z);
  if (y.norm() < 1e-9) y = z.unitOrthogonal();
  y.normalize();
  Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

Camera OverheadCamera(double height) {
  Camera cam;
  // looking down with image y along world -y: world_from_camera has columns x, -y, -z
  cam.world_from_camera = LookAt({0, 0, height}, {0, 0, 0}, {0, 1, 0});
  return cam;
}

}  // namespace mechsearch
