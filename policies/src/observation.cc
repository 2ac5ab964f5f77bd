#include "mechsearch/policies/observation.h"

#include <algorithm>
#include <cmath>

#include "mechsearch/perception/depth.h"

namespace mechsearch {

std::vector<int> Observation::LabelAreas() const {
  // one pass with a histogram over the 16-bit ids
  std::vector<int> area(65536, 0);
  int top = 0;
  for (int r = 0; r < labels.rows; ++r) {
    const uint16_t* row = labels.ptr<uint16_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      ++area[row[c]];
      top = std::max(top, static_cast<int>(row[c]));
    }
  }
  area.resize(static_cast<size_t>(top) + 1);
  return area;
}

std::vector<int> Observation::Labels() const {
  const std::vector<int> area = LabelAreas();
  std::vector<int> out;
  for (size_t l = 1; l < area.size(); ++l) {
    if (area[l]) out.push_back(static_cast<int>(l));
  }
  return out;
}

int Observation::LabelAt(const Eigen::Vector3d& world) const {
  if (labels.empty()) return 0;
  const Eigen::Vector3d p = camera.world_from_camera.inverse() * world;
  if (!(p.z() > 0)) return 0;
  const Eigen::Vector2d uv = camera.Project(p);
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  if (u < 0 || v < 0 || u >= labels.cols || v >= labels.rows) return 0;
  return labels.at<uint16_t>(v, u);
}

Observation MakeObservation(cv::Mat depth, cv::Mat rgb, cv::Mat labels, const Camera& camera,
                            const BinSpec& bin, int target_label) {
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
