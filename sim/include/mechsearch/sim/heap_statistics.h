// What a settled heap looks like: how hidden its objects are, what rests on what, how far
// each object came to rest from its drop point, which touch a wall, how high the pile is.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mechsearch/sim/heap.h"

namespace mechsearch {

// visible fractions below these count as fully hidden and as mostly hidden
inline constexpr double kHiddenFraction = 0.05;
inline constexpr double kHalfVisibleFraction = 0.5;
// a contact supports an object when its normal points up into it within 60 degrees of
// vertical (normal z >= cos 60)
inline constexpr double kSupportNormalZ = 0.5;
// an object counts as lying over the target when at least this many of its visible pixels
// fall on the target's amodal mask (a pixel is about 1.5 mm across from the overhead camera)
inline constexpr int kOccluderMinPixels = 10;

// one object of a settled heap. Copyable, movable.
struct HeapObjectMeasure {
  std::string family;
  bool in_bin = true;
  double visible_fraction = 0;
  bool on_object = false;     // supported by another object (not only by the floor)
  bool touches_wall = false;  // in contact with a bin wall
  double drift = 0;           // m, planar distance from its drop point to where it rests
  double top = 0;             // m, its highest point above the bin floor
};

// one settled heap. Copyable, movable.
struct HeapMeasure {
  int num_objects = 0;
  int target = -1;
  double target_visible_fraction = 1;  // 1 when the heap has no target
  int hidden = 0;                      // in-bin objects under kHiddenFraction visible
  int under_half_visible = 0;          // in-bin objects under kHalfVisibleFraction visible
  int on_object = 0;                   // in-bin objects resting on another object
  int touching_wall = 0;
  double height = 0;  // m, the pile's highest point above the floor
  // objects seen over the target from the camera (CountTargetOccluders); -1 where not
  // measured (MeasureHeap leaves it so: it needs a render)
  int target_occluders = -1;
  std::vector<HeapObjectMeasure> objects;
};

// measures a heap from HeapGenerator::Generate (its world holds the settled state and its
// contacts; objects' visible fractions and drop points are filled). Objects that left
// the bin count in no statistic.
HeapMeasure MeasureHeap(const HeapScene& scene);

// the objects lying over the target from the camera: the distinct labels of `modal`
// (CV_16UC1, object index + 1, 0 for none) with at least kOccluderMinPixels pixels on the
// target's amodal mask (CV_8UC1, nonzero inside), the target's own label left out. Throws
// std::invalid_argument when the images' sizes or types differ from those.
int CountTargetOccluders(const cv::Mat& modal, const cv::Mat& target_amodal, int target);

}  // namespace mechsearch
