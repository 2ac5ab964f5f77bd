// Target recognition (seed, section IV-A): each colour mask of the heap is compared with k
// images of the target alone; a mask's confidence is the best match over the k images, and
// the best mask is the target when its confidence exceeds t_r. Classical cues stand in for
// the seed's Siamese network: hue-saturation histograms of the visible pixels (invariant to
// shading and to occlusion), and metric area and length from depth as upper bounds (a part of
// the target may look smaller than the target, never much bigger). Local features (ORB) are
// not used: objects are untextured, one colour each. A per-view silhouette comparison was
// tried and dropped: heap poses are tilted and occluded, and it rejected true targets.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "mechsearch/perception/segmentation.h"
#include "mechsearch/sim/camera.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

// one image of the target alone, cropped around it. Value type.
struct TargetView {
  cv::Mat rgb;        // CV_8UC3, RGB order
  cv::Mat mask;       // CV_8UC1, 255 on the object
  cv::Mat depth;      // CV_32FC1 metres (0 = none); may be empty (then no size cue)
  double fx = 552.5;  // focal length the view was taken with, px (for metric size)
};

struct RecognitionParams {
  // t_r: the best mask is the target above this confidence. The seed's 0.9 is on its
  // Siamese network's scale, not this one's: 0.85 was chosen on heap seeds 1000-1099
  // (recall at >= 25% visible 0.929 -> 0.946, wrong choices 3.2% -> 3.4%; docs/perception.md)
  double threshold = 0.85;
  int min_pixels = 25;  // masks with fewer pixels score 0
  double colour_scale =
      0.77;  // Bhattacharyya distance at which the colour cue falls to 1/e (0.9 at 0.25)
  double size_slack =
      1.25;  // a mask may look this much bigger than the target's views (pose, height)
  // under the threshold, the best mask is still the target when its confidence is above
  // margin_floor and beats every other mask's by margin: a part of the target that matches
  // far better than anything else in the view. Off by default (a floor of 1): at 0.6 and 0.4
  // recall rose from 0.936 to 0.962 at >= 25% visible, but wrong choices over all views from
  // 0.2% to 2.0%, most where the target is hidden (docs/perception.md)
  double margin_floor = 1.0;
  double margin = 0.4;
  // a mask wider (its shorter principal extent) than size_slack x the widest view of the
  // target is not the target: a part of it is never wider than all of it in some pose
  bool width_bound = true;
};
MECHSEARCH_DECLARE_JSON(RecognitionParams);

// a mask's (or a view's) descriptor: colour histogram, metric area and extents
struct MaskDescriptor {
  std::vector<float> hist;  // hue x saturation, normalised (sums to 1), smoothed
  int pixels = 0;
  double area_m2 = 0;   // 0: unknown
  double length_m = 0;  // principal extents (4 sigma), 0: unknown
  double width_m = 0;
};

// the comparator: holds the k views' descriptors. Immutable after construction, so one
// recogniser may be shared by threads.
class TargetRecognizer {
 public:
  explicit TargetRecognizer(const std::vector<TargetView>& views, RecognitionParams params = {});

  // descriptors of every instance of a label image in one pass (index k-1);
  // depth may be empty (no size cue)
  std::vector<MaskDescriptor> Describe(const cv::Mat& rgb, const cv::Mat& depth, double fx,
                                       const cv::Mat& labels, int count) const;
  // confidence in [0, 1] that a descriptor is the target: the best over the views
  double Confidence(const MaskDescriptor& d) const;

  size_t num_views() const { return views_.size(); }
  const RecognitionParams& params() const { return params_; }

 private:
  RecognitionParams params_;
  std::vector<MaskDescriptor> views_;
  double max_area_ = 0, max_length_ = 0, max_width_ = 0;
};

struct Recognition {
  std::vector<double> confidences;  // per instance (index k-1)
  int target = 0;                   // label of the target instance; 0 = no target visible
  double best = 0;                  // highest confidence
  double second = 0;                // the next highest
};

// whether the best of several masks (confidence `best`, the next `second`) is taken for the
// target: above the threshold, or above margin_floor and by margin over the second
bool TakesBestAsTarget(double best, double second, const RecognitionParams& params);

// scores every instance of `labels` (CV_32SC1, 1..count) and picks the target
// (TakesBestAsTarget)
Recognition RecognizeTarget(const TargetRecognizer& recognizer, const cv::Mat& rgb,
                            const cv::Mat& depth, const Camera& camera, const cv::Mat& labels,
                            int count);

// the perception step a policy loop calls: segment the depth image, recognise the target
struct Perception {
  Segmentation segmentation;
  Recognition recognition;
  double segment_ms = 0, recognize_ms = 0;
};
Perception Perceive(const cv::Mat& depth_m, const cv::Mat& rgb, const Camera& camera,
                    const BinSpec& bin, const TargetRecognizer& recognizer,
                    const SegmentationParams& params = {});

}  // namespace mechsearch
