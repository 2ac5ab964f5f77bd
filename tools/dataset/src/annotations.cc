// Per-scene annotations: the BOP files (scene_camera, scene_gt, scene_gt_info), the COCO
// entries of each image and object, and heap.json.
#include <algorithm>

#include <opencv2/core.hpp>

#include "dataset_internal.h"

namespace mechsearch::dataset {
namespace {

// ---------------------------------------------------------------- geometry

json Row9(const Eigen::Matrix3d& m) {
  json out = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.push_back(m(r, c));
  }
  return out;
}

json Vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Matrix3d KMatrix(const Camera& c) {
  Eigen::Matrix3d k;
  k << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return k;
}

// radius of the origin-centred sphere holding the render mesh and the hulls, m
double RenderRadius(const ObjectModel& model) {
  double r = model.BoundingRadius();
  for (const Eigen::Vector3d& v : model.visual.vertices) r = std::max(r, v.norm());
  return r;
}

// ---------------------------------------------------------------- masks

json RleJson(const Rle& rle) {
  return {{"size", {rle.height, rle.width}}, {"counts", RleToString(rle)}};
}

// BOP's box of an empty mask is all -1
json BopBox(const std::vector<int>& box) {
  if (box[2] == 0) return json::array({-1, -1, -1, -1});
  return json::array({box[0], box[1], box[2], box[3]});
}

}  // namespace

// ---------------------------------------------------------------- images

CameraExtrinsics WorldToCamera(const Camera& cam) {
  const Eigen::Matrix3d r_w2c = cam.world_from_camera.linear().transpose();
  const Eigen::Vector3d t_w2c = -r_w2c * cam.world_from_camera.translation();
  return {r_w2c, t_w2c};
}

json BopCameraEntry(const Camera& cam, const CameraExtrinsics& extrinsics) {
  return {{"cam_K", Row9(KMatrix(cam))},
          {"cam_R_w2c", Row9(extrinsics.r_w2c)},
          {"cam_t_w2c", Vec3(1000.0 * extrinsics.t_w2c)},
          {"depth_scale", 1.0},
          {"width", cam.width},
          {"height", cam.height}};
}

json CocoImageEntry(int64_t image_id, const std::string& rel, const std::string& im,
                    const Camera& cam, int scene_id, int view) {
  return {{"id", image_id},
          {"file_name", rel + "/rgb/" + im + ".png"},
          {"depth_file", rel + "/depth/" + im + ".png"},
          {"depth_m_file", rel + "/depth_m/" + im + ".npy"},
          {"modal_file", rel + "/modal/" + im + ".png"},
          {"width", cam.width},
          {"height", cam.height},
          {"scene_id", scene_id},
          {"im_id", view},
          {"cam_K", Row9(KMatrix(cam))}};
}

// ---------------------------------------------------------------- objects

ObjectMasks MeasureMasks(const cv::Mat& modal, int inst, const cv::Mat& full,
                         const cv::Mat& valid_depth) {
  ObjectMasks m;
  m.visib = modal == inst;
  m.visib_rle = EncodeRle(m.visib);
  m.full_rle = EncodeRle(full);
  m.px_visib = RleArea(m.visib_rle);
  m.px_all = RleArea(m.full_rle);
  m.px_valid = cv::countNonZero(full & valid_depth);
  m.box_visib = RleBox(m.visib_rle);
  m.box_all = RleBox(m.full_rle);
  m.visib_fract =
      m.px_all > 0 ? static_cast<double>(m.px_visib) / static_cast<double>(m.px_all) : 0.0;
  return m;
}

json BopGtEntry(const HeapObject& o, int inst, const CameraExtrinsics& extrinsics) {
  const Eigen::Matrix3d r_m2c = extrinsics.r_w2c * o.orientation.toRotationMatrix();
  const Eigen::Vector3d t_m2c = extrinsics.r_w2c * o.position + extrinsics.t_w2c;
  return {{"obj_id", o.set_index + 1},
          {"inst_id", inst},
          {"cam_R_m2c", Row9(r_m2c)},
          {"cam_t_m2c", Vec3(1000.0 * t_m2c)}};
}

json BopGtInfoEntry(const ObjectMasks& m) {
  return {{"bbox_obj", BopBox(m.box_all)}, {"bbox_visib", BopBox(m.box_visib)},
          {"px_count_all", m.px_all},      {"px_count_valid", m.px_valid},
          {"px_count_visib", m.px_visib},  {"visib_fract", m.visib_fract}};
}

json CocoAnnotationEntry(int64_t image_id, int gt, int inst, const HeapObject& o,
                         const std::string& family, const ObjectMasks& m) {
  return {{"id", CocoAnnotationId(image_id, gt)},
          {"image_id", image_id},
          {"category_id", 1},
          {"iscrowd", 0},
          {"segmentation", RleJson(m.visib_rle)},
          {"area", m.px_visib},
          {"bbox", {m.box_visib[0], m.box_visib[1], m.box_visib[2], m.box_visib[3]}},
          {"amodal_segmentation", RleJson(m.full_rle)},
          {"amodal_area", m.px_all},
          {"amodal_bbox", {m.box_all[0], m.box_all[1], m.box_all[2], m.box_all[3]}},
          {"visible_fraction", m.visib_fract},
          {"gt_index", gt},
          {"inst_id", inst},
          {"obj_id", o.set_index + 1},
          {"object_name", o.name},
          {"family", family}};
}

// ---------------------------------------------------------------- scene

json HeapJson(int scene_id, uint64_t heap_seed, const HeapScene& heap) {
  const std::vector<HeapObject>& objects = heap.heap.objects;
  json heap_json = {{"scene_id", scene_id},
                    {"heap_seed", heap_seed},
                    {"attempt", heap.heap.attempt},
                    {"num_objects", objects.size()},
                    {"target_inst_id", heap.heap.target + 1},
                    {"notes", heap.heap.notes}};
  json objs = json::array();
  for (size_t k = 0; k < objects.size(); ++k) {
    const HeapObject& o = objects[k];
    objs.push_back({{"inst_id", k + 1},
                    {"obj_id", o.set_index + 1},
                    {"name", o.name},
                    {"family", heap.models[k].family},
                    {"in_bin", o.in_bin},
                    {"position_m", Vec3(o.position)},
                    {"quaternion_wxyz",
                     {o.orientation.w(), o.orientation.x(), o.orientation.y(), o.orientation.z()}},
                    {"radius_m", RenderRadius(heap.models[k])}});
  }
  heap_json["objects"] = objs;
  return heap_json;
}

std::string SceneCocoText(const json& images, const json& annotations) {
  std::string coco = "{\"images\": [\n";
  for (size_t i = 0; i < images.size(); ++i) coco += (i ? ",\n" : "") + images[i].dump();
  coco += "\n],\n\"annotations\": [\n";
  for (size_t i = 0; i < annotations.size(); ++i) coco += (i ? ",\n" : "") + annotations[i].dump();
  coco += "\n]}\n";
  return coco;
}

}  // namespace mechsearch::dataset
