#include "mechsearch/perception/sensor_noise.h"

#include <cmath>
#include <numbers>

#include "mechsearch/base/random.h"

namespace mechsearch {

namespace {

bool Valid(float z) { return std::isfinite(z) && z > 0.0f; }

// steep incidence: pixels whose surface normal (from central differences) is farther than
// max_incidence_deg from the ray are marked lost
void MarkSteepIncidence(const cv::Mat& depth_m, const Camera& camera,
                        const DepthNoiseParams& params, cv::Mat& lost) {
  const int rows = depth_m.rows, cols = depth_m.cols;
  const auto valid = Valid;
  const double cos_max = std::cos(params.max_incidence_deg * std::numbers::pi / 180.0);
  if (params.max_incidence_deg < 90.0) {
    for (int r = 1; r + 1 < rows; ++r) {
      for (int c = 1; c + 1 < cols; ++c) {
        const float z = depth_m.at<float>(r, c);
        const float zl = depth_m.at<float>(r, c - 1), zr = depth_m.at<float>(r, c + 1);
        const float zu = depth_m.at<float>(r - 1, c), zd = depth_m.at<float>(r + 1, c);
        if (!valid(z) || !valid(zl) || !valid(zr) || !valid(zu) || !valid(zd)) continue;
        const Eigen::Vector3d p = camera.Deproject(c, r, z);
        const Eigen::Vector3d tx = camera.Deproject(c + 1, r, zr) - camera.Deproject(c - 1, r, zl);
        const Eigen::Vector3d ty = camera.Deproject(c, r + 1, zd) - camera.Deproject(c, r - 1, zu);
        // a depth step is an edge, not a steep surface: leave it to the edge rule
        const float step_max = static_cast<float>(2 * params.edge_jump);
        if (std::abs(zr - zl) > step_max || std::abs(zd - zu) > step_max) continue;
        const Eigen::Vector3d n = tx.cross(ty);
        if (n.norm() < 1e-12) continue;
        const double cosang = std::abs(n.normalized().dot(p.normalized()));
        if (cosang < cos_max) lost.at<unsigned char>(r, c) = 1;
      }
    }
  }
}

}  // namespace

cv::Mat ApplyDepthNoise(const cv::Mat& depth_m, const Camera& camera,
                        const DepthNoiseParams& params, uint64_t seed) {
  CV_Assert(depth_m.type() == CV_32FC1);
  const int rows = depth_m.rows, cols = depth_m.cols;
  cv::Mat out = depth_m.clone();
  const auto valid = Valid;
  cv::Mat lost(depth_m.size(), CV_8UC1, cv::Scalar(0));
  Rng rng(DeriveSeed(seed, 0x5e5));

  MarkSteepIncidence(depth_m, camera, params, lost);
  // edges: pixels within edge_width of a depth step, lost at random
  if (params.edge_dropout > 0.0) {
    cv::Mat edge(depth_m.size(), CV_8UC1, cv::Scalar(0));
    const float jump = static_cast<float>(params.edge_jump);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const float z = depth_m.at<float>(r, c);
        if (!valid(z)) continue;
        if (c + 1 < cols && valid(depth_m.at<float>(r, c + 1)) &&
            std::abs(depth_m.at<float>(r, c + 1) - z) > jump) {
          edge.at<unsigned char>(r, c) = edge.at<unsigned char>(r, c + 1) = 1;
        }
        if (r + 1 < rows && valid(depth_m.at<float>(r + 1, c)) &&
            std::abs(depth_m.at<float>(r + 1, c) - z) > jump) {
          edge.at<unsigned char>(r, c) = edge.at<unsigned char>(r + 1, c) = 1;
        }
      }
    }
    const int w = std::max(0, params.edge_width - 1);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        bool near_edge = false;
        for (int dr = -w; dr <= w && !near_edge; ++dr) {
          for (int dc = -w; dc <= w && !near_edge; ++dc) {
            const int r1 = r + dr, c1 = c + dc;
            near_edge =
                r1 >= 0 && r1 < rows && c1 >= 0 && c1 < cols && edge.at<unsigned char>(r1, c1);
          }
        }
        // one draw per pixel whether or not it is used keeps the stream aligned
        const double u = rng.Uniform();
        if (near_edge && u < params.edge_dropout) lost.at<unsigned char>(r, c) = 1;
      }
    }
  }
  // Gaussian noise and random dropout on what is left
  for (int r = 0; r < rows; ++r) {
    float* o = out.ptr<float>(r);
    const unsigned char* l = lost.ptr<unsigned char>(r);
    for (int c = 0; c < cols; ++c) {
      const double g = params.sigma > 0.0 ? rng.Normal() : 0.0;
      const double u = params.random_dropout > 0.0 ? rng.Uniform() : 1.0;
      if (!valid(o[c]) || l[c] || u < params.random_dropout) {
        o[c] = 0.0f;
        continue;
      }
      o[c] = static_cast<float>(std::max(0.0, static_cast<double>(o[c]) + params.sigma * g));
    }
  }
  return out;
}

}  // namespace mechsearch
