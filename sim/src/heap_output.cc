#include "mechsearch/sim/heap_output.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch {

using nlohmann::json;

json HeapToJson(const Heap& heap) {
  json objects = json::array();
  for (size_t k = 0; k < heap.objects.size(); ++k) {
    const HeapObject& o = heap.objects[k];
    objects.push_back(
        {{"id", k + 1},
         {"name", o.name},
         {"set_index", o.set_index},
         {"in_bin", o.in_bin},
         {"position", {o.position.x(), o.position.y(), o.position.z()}},
         {"quaternion_wxyz",
          {o.orientation.w(), o.orientation.x(), o.orientation.y(), o.orientation.z()}},
         {"drop_xy", {o.drop_xy.x(), o.drop_xy.y()}},
         {"modal_pixels", o.modal_pixels},
         {"amodal_pixels", o.amodal_pixels},
         {"visible_fraction", o.visible_fraction}});
  }
  const HeapTimings& t = heap.timings;
  return {
      {"seed", heap.seed},
      {"attempt", heap.attempt},
      {"num_objects", heap.objects.size()},
      {"target", heap.target},
      {"target_name", heap.target >= 0 ? heap.objects[static_cast<size_t>(heap.target)].name : ""},
      {"objects", objects},
      {"notes", heap.notes},
      {"settle_caps", heap.settle_caps},
      {"timings_s",
       {{"load", t.load},
        {"build", t.build},
        {"compile", t.compile},
        {"settle", t.settle},
        {"render", t.render},
        {"total", t.Total()},
        {"steps", t.steps}}}};
}

Heap HeapFromJson(const json& j) {
  Heap heap;
  heap.seed = j.at("seed").get<uint64_t>();
  heap.attempt = j.at("attempt").get<int>();
  heap.target = j.at("target").get<int>();
  heap.notes = j.at("notes").get<std::vector<std::string>>();
  if (const auto caps = j.find("settle_caps"); caps != j.end()) {
    heap.settle_caps = caps->get<int>();
  } else {
    // heap.json before the count was kept: the notes said it, in words
    heap.settle_caps = static_cast<int>(std::count_if(
        heap.notes.begin(), heap.notes.end(),
        [](const std::string& n) { return n.find("settle cap") != std::string::npos; }));
  }
  for (const json& o : j.at("objects")) {
    HeapObject h;
    h.name = o.at("name").get<std::string>();
    h.set_index = o.at("set_index").get<int>();
    h.in_bin = o.at("in_bin").get<bool>();
    const json &p = o.at("position"), &q = o.at("quaternion_wxyz"), &xy = o.at("drop_xy");
    h.position = {p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()};
    h.orientation = Eigen::Quaterniond(q.at(0).get<double>(), q.at(1).get<double>(),
                                       q.at(2).get<double>(), q.at(3).get<double>());
    h.drop_xy = {xy.at(0).get<double>(), xy.at(1).get<double>()};
    h.modal_pixels = o.at("modal_pixels").get<int>();
    h.amodal_pixels = o.at("amodal_pixels").get<int>();
    h.visible_fraction = o.at("visible_fraction").get<double>();
    heap.objects.push_back(std::move(h));
  }
  if (heap.target < -1 || heap.target >= static_cast<int>(heap.objects.size()))
    throw std::invalid_argument("target " + std::to_string(heap.target) + " is not an object");
  const json& t = j.at("timings_s");
  heap.timings = {t.at("load").get<double>(),    t.at("build").get<double>(),
                  t.at("compile").get<double>(), t.at("settle").get<double>(),
                  t.at("render").get<double>(),  t.at("steps").get<int>()};
  return heap;
}

json CameraToJson(const Camera& c) {
  const Eigen::Matrix4d T = c.world_from_camera.matrix();
  json pose = json::array();
  for (int r = 0; r < 4; ++r) pose.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return {{"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"K", {{c.fx, 0.0, c.cx}, {0.0, c.fy, c.cy}, {0.0, 0.0, 1.0}}},
          {"world_from_camera", pose},
          {"frame", "OpenCV: x right, y down, z forward; pixel (u, v) centre at integer u, v"},
          {"depth",
           "planar z in the camera frame; depth.png uint16 millimetres, depth.npy float32 metres; "
           "0 = no return"}};
}

void WriteHeapFiles(const std::filesystem::path& dir, HeapScene& scene, Renderer& renderer) {
  std::filesystem::create_directories(dir / "amodal");
  World& world = *scene.world;
  const Camera& cam = scene.spec.camera;
  Frame frame =
      renderer.Render(world.model(), world.data(), cam, kRenderDepth | kRenderModal | kRenderRgb);
  std::vector<cv::Mat> amodal = renderer.RenderAmodal(world.model(), world.data(), cam);

  // images
  WritePng(dir / "depth.png", DepthToMillimetres(frame.depth));
  WriteNpy(dir / "depth.npy", frame.depth);
  WritePng(dir / "rgb.png", frame.rgb);
  WritePng(dir / "modal.png", frame.modal);
  for (size_t k = 0; k < amodal.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "obj_%02zu.png", k + 1);
    WritePng(dir / "amodal" / name, amodal[k]);
  }
  WriteFileAtomic(dir / "camera.json", CameraToJson(cam).dump(2) + "\n");
  WriteFileAtomic(dir / "heap.json", HeapToJson(scene.heap).dump(2) + "\n");

  // preview: colour | depth | modal ids, the target outlined (amodal dashed white, modal yellow)
  cv::Mat colour = frame.rgb.clone(), depth = ColorizeDepth(frame.depth),
          ids = ColorizeLabels(frame.modal);
  if (scene.heap.target >= 0) {
    const int t = scene.heap.target;
    std::vector<std::vector<cv::Point>> amodal_contours, modal_contours;
    cv::findContours(amodal[static_cast<size_t>(t)].clone(), amodal_contours, cv::RETR_EXTERNAL,
                     cv::CHAIN_APPROX_NONE);
    cv::Mat modal_mask = frame.modal == (t + 1);
    cv::findContours(modal_mask, modal_contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    for (cv::Mat* img : {&colour, &depth, &ids}) {
      cv::drawContours(*img, amodal_contours, -1, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      cv::drawContours(*img, modal_contours, -1, cv::Scalar(255, 230, 0), 2, cv::LINE_AA);
    }
    const HeapObject& o = scene.heap.objects[static_cast<size_t>(t)];
    char label[128];
    std::snprintf(label, sizeof(label), "target %s: %.0f%% visible", o.name.c_str(),
                  100 * o.visible_fraction);
    cv::putText(colour, label, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255),
                2, cv::LINE_AA);
    cv::putText(colour, label, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  cv::putText(depth, "depth", {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  cv::putText(ids, "modal masks", {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::Mat preview;
  cv::hconcat(std::vector<cv::Mat>{colour, depth, ids}, preview);
  WritePng(dir / "preview.png", preview);
}

}  // namespace mechsearch
