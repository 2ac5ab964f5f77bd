#include "mechsearch/perception/depth.h"

#include <cmath>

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

}  // namespace mechsearch
