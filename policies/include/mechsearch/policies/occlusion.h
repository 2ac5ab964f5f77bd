// What lies on the visible target, read from the depth image and the masks alone: the cue
// behind Occluders-First (issue 16).
#pragma once

#include <vector>

#include "mechsearch/policies/observation.h"

namespace mechsearch {

// what counts as near the target and what as lying on it
struct OccluderParams {
  double radius = 0.04;   // m: how far from a visible target pixel, at the target's depth
  double margin = 0.005;  // m: how much higher than that target pixel counts as on it
};

// per label (index = label), pixels of the other objects around the visible target. Value type.
struct TargetSurroundings {
  std::vector<int> cover;  // within radius of a target pixel, higher than the nearest by margin
  std::vector<int> near;   // within radius of a target pixel, at any height
  int Cover(int label) const { return At(cover, label); }
  int Near(int label) const { return At(near, label); }

 private:
  static int At(const std::vector<int>& v, int label) {
    return label >= 0 && static_cast<size_t>(label) < v.size() ? v[static_cast<size_t>(label)] : 0;
  }
};

// the surroundings of obs.target_label; empty without a visible target, depth or points
TargetSurroundings SurroundingsOfTarget(const Observation& obs, const OccluderParams& params);

// Occluders-First's order: the visible target, then the objects that cover it (the most
// covering pixels first), then (with near_next) those near it (the most near pixels first),
// then the others in Largest-First's order (visible area, largest first, ties to the lower
// label). With the target hidden it is Largest-First's order.
std::vector<int> OccludersFirstOrder(const Observation& obs, const OccluderParams& params,
                                     bool near_next = true);

}  // namespace mechsearch
