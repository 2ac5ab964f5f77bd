// Sensor realism for rendered depth: Gaussian noise and missing returns at steep angles
// and at depth edges, as a structured-light camera (e.g. a PhoXi) shows them.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "mechsearch/sim/camera.h"

namespace mechsearch {

struct DepthNoiseParams {
  double sigma = 0.001;  // m: Gaussian noise on every return (0: none)
  double max_incidence_deg =
      80;  // returns on surfaces seen at a steeper angle are lost (>= 90: none lost)
  double edge_jump = 0.01;      // m: a depth step larger than this is an edge ...
  double edge_dropout = 0.5;    // ... whose pixels on both sides are lost with this probability
  int edge_width = 1;           // px either side of an edge that may be lost
  double random_dropout = 0.0;  // probability that any return is lost
};

// a noisy copy of depth (CV_32FC1 metres, 0 = no return); a pure function of (depth,
// camera, params, seed). Lost returns are 0.
cv::Mat ApplyDepthNoise(const cv::Mat& depth_m, const Camera& camera,
                        const DepthNoiseParams& params, uint64_t seed);

}  // namespace mechsearch
