// Depth-only instance segmentation of a heap in a bin: the bin is removed with the known
// camera pose and bin geometry, then the rest is split at depth discontinuities and concave
// creases and grown into instance masks. A Euclidean-clustering baseline sits beside it.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "mechsearch/sim/camera.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

// instance masks as one label image. Value type: copyable, movable.
struct Segmentation {
  cv::Mat labels;              // CV_32SC1: 0 = background or bin, k = instance k (1-based)
  int count = 0;               // instances, labels 1..count
  std::vector<double> scores;  // per instance (index k-1), in [0, 1], for ranking (AP)
  std::vector<int> areas;      // pixels per instance (index k-1)

  // the mask of instance k (CV_8UC1, 255 inside)
  cv::Mat Mask(int k) const { return labels == k; }
};

// what is bin and what may be an object
struct ForegroundParams {
  double floor_margin = 0.004;  // m: points lower than this above the floor are floor
  double wall_margin = 0.003;   // m: points closer than this to an inner wall are wall
  double max_height = 0.45;     // m above the floor: higher points are not in the heap
};
MECHSEARCH_DECLARE_JSON(ForegroundParams);

// the colour cues of SegmentRgbd. Colour is compared as chromaticity (r, g over r + g + b),
// which shading scales away: a face turned from the light keeps its chromaticity.
struct ColourCueParams {
  bool use = true;       // SegmentRgbd uses the colour image (false: depth only)
  double edge = 0.05;    // chromaticity distance between neighbours that is an edge
  double merge = 0.012;  // adjacent regions whose mean chromaticities are closer are one
  double merge_across_jump = 0.012;  // ... the same where their boundary is a depth jump
  int min_shared = 3;                // px: ... when they share at least this much boundary
  double dark = 20.0;         // mean channel value under which a pixel's colour is not trusted
  bool keep_creases = false;  // creases split regions even where the colour runs on
};
MECHSEARCH_DECLARE_JSON(ColourCueParams);

// parameters of the edge-and-grow segmenter (defaults for a 512x384 overhead view at ~0.8 m)
struct SegmentationParams {
  ForegroundParams foreground;
  ColourCueParams colour;  // SegmentRgbd only
  int smooth = 0;          // median filter aperture on depth before edges (0: none; 3 or 5)
  double jump =
      0.004;  // m: a neighbour farther than this (plus `jump_rel` x depth) is another surface
  double jump_rel = 0.0;     // relative part of the jump threshold
  double slope_ratio = 2.5;  // ... and the step must exceed this times the slope beside it
  int crease_step = 2;       // px: second differences over +-step
  double crease = 0.0022;    // m: a concave second difference above this is a crease
  int min_seed = 20;         // px: edge-free regions smaller than this do not seed an instance
  int min_area = 40;         // px: final instances smaller than this are dropped (40 and 20
                      // from 80 and 40 on heap seeds 1000-1099: sliver recall 0.547 -> 0.606)
  int hole_fill = 4;           // px: invalid pixels (holes, NaN) this close to an instance join it
  bool merge_cavities = true;  // merge a region seen through another's opening into it ...
  double cavity_enclosed =
      0.8;  // ... when this share of its boundary with regions touches that one ...
  double cavity_open = 0.5;     // ... at most this share of its boundary is background ...
  double cavity_depth = 0.004;  // ... and it lies this much deeper there on average (m)
};
MECHSEARCH_DECLARE_JSON(SegmentationParams);

// pixels of the depth image that may belong to objects (CV_8UC1, 255): valid depth whose
// world point lies inside the bin's free volume, above the floor and away from the walls.
// `points` (optional, CV_32FC3) receives the world point of every pixel (NaN where invalid).
cv::Mat ForegroundMask(const cv::Mat& depth_m, const Camera& camera, const BinSpec& bin,
                       const ForegroundParams& params = {}, cv::Mat* points = nullptr);

// our segmenter: bin removal, depth-jump and concave-crease edges, seeded region growing.
// depth_m: CV_32FC1 metres, planar z; 0, negative or NaN = no return.
Segmentation SegmentDepth(const cv::Mat& depth_m, const Camera& camera, const BinSpec& bin,
                          const SegmentationParams& params = {});

// our segmenter with the colour image (CV_8UC3 RGB, the depth's size) as well: an edge
// also where the colour changes, a concave crease no edge where the colour runs on across
// it (params.colour.keep_creases), and neighbouring regions of one colour merged. The
// renderer paints each object one colour, so this cue is stronger here than on textured
// real objects. With params.colour.use false it is SegmentDepth.
Segmentation SegmentRgbd(const cv::Mat& depth_m, const cv::Mat& rgb, const Camera& camera,
                         const BinSpec& bin, const SegmentationParams& params = {});

// the baseline: Euclidean clustering of the foreground point cloud (points closer than
// `tolerance` join one cluster), the classic method SD Mask R-CNN was compared against.
struct ClusteringParams {
  ForegroundParams foreground;
  double tolerance = 0.005;  // m
  int min_area = 80;         // px: smaller clusters are dropped
};
Segmentation ClusterEuclidean(const cv::Mat& depth_m, const Camera& camera, const BinSpec& bin,
                              const ClusteringParams& params = {});

// the ranking score both segmenters give an instance of `area` pixels (bigger is surer)
double InstanceScore(int area);

}  // namespace mechsearch
