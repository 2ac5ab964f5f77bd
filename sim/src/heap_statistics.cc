#include "mechsearch/sim/heap_statistics.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <stdexcept>

#include "mechsearch/sim/renderer.h"

namespace mechsearch {
namespace {

// true when a geom is one of the bin's walls
bool IsWall(const mjModel* m, int geom) {
  const char* name = m->names + m->name_geomadr[geom];
  return std::strncmp(name, "bin_wall", 8) == 0;
}

// the highest point of an object's mesh at its settled pose
double TopOf(const ObjectModel& model, const HeapObject& o) {
  const Eigen::Matrix3d r = o.orientation.normalized().toRotationMatrix();
  double top = o.position.z();
  for (const Eigen::Vector3d& v : model.visual.vertices)
    top = std::max(top, (r * v + o.position).z());
  return top;
}

}  // namespace

HeapMeasure MeasureHeap(const HeapScene& scene) {
  const Heap& heap = scene.heap;
  HeapMeasure out;
  out.num_objects = static_cast<int>(heap.objects.size());
  out.target = heap.target;
  if (heap.target >= 0) {
    out.target_visible_fraction = heap.objects[static_cast<size_t>(heap.target)].visible_fraction;
  }
  for (size_t k = 0; k < heap.objects.size(); ++k) {
    const HeapObject& o = heap.objects[k];
    HeapObjectMeasure m;
    m.family = k < scene.models.size() ? scene.models[k].family : "";
    m.in_bin = o.in_bin;
    m.visible_fraction = o.visible_fraction;
    m.drift = (o.position.head<2>() - o.drop_xy).norm();
    if (k < scene.models.size()) m.top = TopOf(scene.models[k], o);
    out.objects.push_back(m);
  }

  // contacts of the settled state: support by another object, and walls
  if (scene.world) {
    const mjModel* model = scene.world->model();
    const mjData* d = scene.world->data();
    const std::vector<int> object_of = GeomObjectIndex(model);
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int a = object_of[static_cast<size_t>(con.geom1)];
      const int b = object_of[static_cast<size_t>(con.geom2)];
      const double nz = con.frame[2];  // the normal points from geom1 to geom2
      auto object = [&](int k) -> HeapObjectMeasure* {
        return k >= 0 && k < out.num_objects ? &out.objects[static_cast<size_t>(k)] : nullptr;
      };
      if (object(a) && object(b) && a != b) {
        if (nz >= kSupportNormalZ) object(b)->on_object = true;   // a holds b up
        if (-nz >= kSupportNormalZ) object(a)->on_object = true;  // b holds a up
      }
      if (object(a) && b < 0 && IsWall(model, con.geom2)) object(a)->touches_wall = true;
      if (object(b) && a < 0 && IsWall(model, con.geom1)) object(b)->touches_wall = true;
    }
  }

  // the heap's counts over the objects still in the bin
  for (const HeapObjectMeasure& m : out.objects) {
    if (!m.in_bin) continue;
    out.hidden += m.visible_fraction < kHiddenFraction;
    out.under_half_visible += m.visible_fraction < kHalfVisibleFraction;
    out.on_object += m.on_object;
    out.touching_wall += m.touches_wall;
    out.height = std::max(out.height, m.top);
  }
  return out;
}

int CountTargetOccluders(const cv::Mat& modal, const cv::Mat& target_amodal, int target) {
  if (modal.type() != CV_16UC1 || target_amodal.type() != CV_8UC1 ||
      modal.size() != target_amodal.size())
    throw std::invalid_argument(
        "CountTargetOccluders: a CV_16UC1 label image and a CV_8UC1 mask "
        "of the same size are needed");
  // pixels of each other label on the target's amodal mask
  std::map<int, int> pixels;
  for (int r = 0; r < modal.rows; ++r) {
    const uint16_t* label = modal.ptr<uint16_t>(r);
    const uint8_t* inside = target_amodal.ptr<uint8_t>(r);
    for (int c = 0; c < modal.cols; ++c) {
      if (inside[c] && label[c] != 0 && label[c] != target + 1) ++pixels[label[c]];
    }
  }
  return static_cast<int>(std::count_if(
      pixels.begin(), pixels.end(), [](const auto& p) { return p.second >= kOccluderMinPixels; }));
}

}  // namespace mechsearch
