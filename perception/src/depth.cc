#include "mechsearch/perception/depth.h"

#include <cmath>
#include <limits>

namespace mechsearch {

std::vector<Eigen::Vector3d> DeprojectDepth(const cv::Mat& depth_m, const Camera& camera,
                                            const cv::Mat& mask) {
  CV_Assert(depth_m.type() == CV_32FC1);
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == depth_m.size()));
  std::vector<Eigen::Vector3d> pts;
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* row = depth_m.ptr<float>(r);
    const unsigned char* m = mask.empty() ? nullptr : mask.ptr<unsigned char>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float z = row[c];
      if (!(z > 0.0f) || !std::isfinite(z) || (m && !m[c])) continue;
      pts.push_back(camera.Deproject(c, r, z));
    }
  }
  return pts;
}

std::vector<Eigen::Vector3d> DeprojectToWorld(const cv::Mat& depth_m, const Camera& camera,
                                              const cv::Mat& mask) {
  std::vector<Eigen::Vector3d> pts = DeprojectDepth(depth_m, camera, mask);
  for (Eigen::Vector3d& p : pts) p = camera.world_from_camera * p;
  return pts;
}

cv::Mat WorldPointImage(const cv::Mat& depth_m, const Camera& camera) {
  CV_Assert(depth_m.type() == CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(depth_m.size(), CV_32FC3);
  const Eigen::Matrix3f r = camera.world_from_camera.linear().cast<float>();
  const Eigen::Vector3f t = camera.world_from_camera.translation().cast<float>();
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    cv::Vec3f* p = out.ptr<cv::Vec3f>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const float z = d[u];
      if (!(z > 0.0f) || !std::isfinite(z)) {
        p[u] = cv::Vec3f(nan, nan, nan);
        continue;
      }
      const Eigen::Vector3f w = r * Eigen::Vector3f((static_cast<float>(u) - cx) * z / fx,
                                                    (static_cast<float>(v) - cy) * z / fy, z) +
                                t;
      p[u] = cv::Vec3f(w.x(), w.y(), w.z());
    }
  }
  return out;
}

cv::Mat NormalImage(const cv::Mat& world_points, int step) {
  CV_Assert(world_points.type() == CV_32FC3 && step >= 1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(world_points.size(), CV_32FC3, cv::Scalar(nan, nan, nan));
  for (int v = step; v < world_points.rows - step; ++v) {
    cv::Vec3f* n = out.ptr<cv::Vec3f>(v);
    for (int u = step; u < world_points.cols - step; ++u) {
      const cv::Vec3f dx =
          world_points.at<cv::Vec3f>(v, u + step) - world_points.at<cv::Vec3f>(v, u - step);
      const cv::Vec3f dy =
          world_points.at<cv::Vec3f>(v + step, u) - world_points.at<cv::Vec3f>(v - step, u);
      // image x and y axes cross to a normal pointing away from the camera: flip it
      cv::Vec3f c = dy.cross(dx);
      const float len = static_cast<float>(cv::norm(c));
      if (std::isfinite(len) && len > 0) n[u] = c / len;
    }
  }
  return out;
}

}  // namespace mechsearch
