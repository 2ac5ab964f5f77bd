// Occluders-First (issue 16): when the target shows but cannot be grasped, what lies on it
// comes out first, then what touches it; Largest-First + Memory's rule (a grasp that failed
// since the scene last changed waits) applies on top. With the target hidden it is
// Largest-First + Memory. The pushing variant pushes only when no object has a grasp above
// t_thresh: it keeps the target's threshold for every object, unlike the seed's t_high rule.
#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "mechsearch/policies/occlusion.h"
#include "search_policies.h"

namespace mechsearch {
namespace {

// the median depth of the target's pixels with a return within box (0: none)
double MedianTargetDepth(const Observation& obs, const cv::Rect& box) {
  std::vector<float> depths;
  for (int r = box.y; r < box.y + box.height; ++r) {
    const uint16_t* l = obs.labels.ptr<uint16_t>(r);
    const float* d = obs.depth.ptr<float>(r);
    for (int c = box.x; c < box.x + box.width; ++c) {
      if (l[c] == obs.target_label && d[c] > 0) depths.push_back(d[c]);
    }
  }
  if (depths.empty()) return 0;
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2),
                   depths.end());
  return depths[depths.size() / 2];
}

void Count(std::vector<int>& per_label, uint16_t label) {
  if (label >= per_label.size()) per_label.resize(static_cast<size_t>(label) + 1, 0);
  ++per_label[label];
}

class OccludersFirstSearch final : public SearchPolicy {
 public:
  explicit OccludersFirstSearch(bool pushing) : pushing_(pushing) {}
  bool pushes() const override { return pushing_; }
  bool raises_threshold_on_others() const override { return false; }
  std::vector<int> Prioritize(const Observation& obs, Rng& /*rng*/) const override {
    std::vector<int> labels = OccludersFirstOrder(obs, OccluderParams{});
    search::FailedGraspsWait(labels, obs);
    return labels;
  }

 private:
  bool pushing_;
};

}  // namespace

TargetSurroundings SurroundingsOfTarget(const Observation& obs, const OccluderParams& params) {
  TargetSurroundings out;
  const int target = obs.target_label;
  if (target <= 0 || obs.labels.empty() || obs.depth.empty() || obs.points.empty()) return out;
  cv::Rect box = cv::boundingRect(obs.labels == target);
  const double depth = box.area() ? MedianTargetDepth(obs, box) : 0;
  if (!(depth > 0)) return out;
  // the radius in pixels at the target's depth; the window: the target's box grown by it
  const int reach = static_cast<int>(std::ceil(obs.camera.fx * params.radius / depth));
  box.x -= reach, box.y -= reach, box.width += 2 * reach, box.height += 2 * reach;
  box &= cv::Rect(0, 0, obs.labels.cols, obs.labels.rows);
  const cv::Mat labels = obs.labels(box), points = obs.points(box);
  // each pixel's nearest target pixel (by the index distanceTransform gives it) and distance
  cv::Mat distance, nearest;
  cv::distanceTransform(labels != target, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  // the height of each target pixel by that index
  std::vector<float> height(static_cast<size_t>(box.area()) + 1,
                            std::numeric_limits<float>::quiet_NaN());
  for (int r = 0; r < labels.rows; ++r) {
    const uint16_t* l = labels.ptr<uint16_t>(r);
    const int* n = nearest.ptr<int>(r);
    const cv::Vec3f* p = points.ptr<cv::Vec3f>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] == target) height[static_cast<size_t>(n[c])] = p[c][2];
    }
  }
  // other objects' pixels within reach: near, and covering where higher than the target's
  for (int r = 0; r < labels.rows; ++r) {
    const uint16_t* l = labels.ptr<uint16_t>(r);
    const int* n = nearest.ptr<int>(r);
    const float* dist = distance.ptr<float>(r);
    const cv::Vec3f* p = points.ptr<cv::Vec3f>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] == 0 || l[c] == target || dist[c] > static_cast<float>(reach)) continue;
      Count(out.near, l[c]);
      const double below = static_cast<double>(height[static_cast<size_t>(n[c])]);
      // false for a pixel without a point, or a target pixel without one
      if (static_cast<double>(p[c][2]) > below + params.margin) Count(out.cover, l[c]);
    }
  }
  return out;
}

std::vector<int> OccludersFirstOrder(const Observation& obs, const OccluderParams& params,
                                     bool near_next) {
  std::vector<int> labels = search::LargestFirstOrder(obs);
  const TargetSurroundings around = SurroundingsOfTarget(obs, params);
  // the target, then by cover, then by nearness, then as Largest-First had them
  std::stable_sort(labels.begin(), labels.end(), [&](int a, int b) {
    const bool ta = a == obs.target_label, tb = b == obs.target_label;
    if (ta != tb) return ta;
    if (around.Cover(a) != around.Cover(b)) return around.Cover(a) > around.Cover(b);
    return near_next && around.Near(a) > around.Near(b);
  });
  return labels;
}

namespace search {

std::unique_ptr<SearchPolicy> MakeOccludersFirst() {
  return std::make_unique<OccludersFirstSearch>(false);
}
std::unique_ptr<SearchPolicy> MakeOccludersFirstPushing() {
  return std::make_unique<OccludersFirstSearch>(true);
}

}  // namespace search
}  // namespace mechsearch
