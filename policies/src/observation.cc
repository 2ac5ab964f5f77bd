#include "mechsearch/policies/observation.h"

#include <set>

#include "mechsearch/perception/depth.h"

namespace mechsearch {

std::vector<int> Observation::Labels() const {
  std::set<int> seen;
  for (int r = 0; r < labels.rows; ++r) {
    const uint16_t* row = labels.ptr<uint16_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (row[c]) seen.insert(row[c]);
    }
  }
  return {seen.begin(), seen.end()};
}

Observation MakeObservation(cv::Mat depth, cv::Mat rgb, cv::Mat labels, const Camera& camera, const BinSpec& bin,
                            int target_label) {
  Observation obs;
  obs.depth = std::move(depth);
  obs.rgb = std::move(rgb);
  obs.labels = std::move(labels);
  obs.camera = camera;
  obs.bin = bin;
  obs.target_label = target_label;
  obs.points = WorldPointImage(obs.depth, camera);
  obs.normals = NormalImage(obs.points, 2);
  return obs;
}

}  // namespace mechsearch
