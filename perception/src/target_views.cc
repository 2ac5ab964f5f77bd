#include "mechsearch/perception/target_views.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/base/random.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {
namespace {

// a uniformly random rotation (normalised 4D Gaussian)
Eigen::Quaterniond RandomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  return q.normalized();
}

std::string ViewName(size_t i, const char* what) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "view_%02zu_%s.png", i, what);
  return buf;
}

}  // namespace

std::vector<TargetView> RenderTargetViews(const ObjectModel& object, const TargetViewParams& params,
                                          Renderer& renderer) {
  SceneSpec spec;
  spec.bin = params.bin;
  spec.camera = params.camera;
  spec.physics = params.physics;
  spec.objects = {{&object, Eigen::Vector3d(0, 0, 0.5), Eigen::Quaterniond::Identity()}};
  World world = World::FromXml(BuildMjcf(spec));
  const mjModel* m = world.model();
  mjData* d = world.data();
  const int qa = ObjectQposAddress(m, 0), da = ObjectDofAddress(m, 0);
  const double lift = object.BoundingRadius() + 0.005;
  Rng rng(DeriveSeed(params.seed, 0x7a79));
  std::vector<TargetView> views;
  Rng tilt_rng(DeriveSeed(params.seed, 0x7417));
  for (int i = 0; i < params.k + params.tilted; ++i) {
    mj_resetData(m, d);
    mjtNum* qpos = d->qpos + qa;
    if (i < params.k) {
      // drop from a random orientation and let it come to rest
      const Eigen::Quaterniond q0 = RandomRotation(rng);
      const double yaw = rng.Uniform(0.0, 2.0 * std::numbers::pi);
      qpos[0] = 0, qpos[1] = 0, qpos[2] = lift;
      qpos[3] = q0.w(), qpos[4] = q0.x(), qpos[5] = q0.y(), qpos[6] = q0.z();
      mj_forward(m, d);
      const int steps = static_cast<int>(std::ceil(params.max_settle_time / m->opt.timestep));
      for (int s = 0; s < steps; ++s) {
        mj_step(m, d);
        const mjtNum* v = d->qvel + da;
        if (s * m->opt.timestep > 0.1 && mju_norm3(v) < 0.002 && mju_norm3(v + 3) < 0.05) break;
      }
      for (const std::string& w : world.TakeWarnings())
        throw std::runtime_error("target views of " + object.name + ": " + w);
      // turn about the vertical through the object and centre it under the camera
      const Eigen::Quaterniond rest(qpos[3], qpos[4], qpos[5], qpos[6]);
      const Eigen::Quaterniond turned =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * rest;
      qpos[0] = 0, qpos[1] = 0;
      qpos[3] = turned.w(), qpos[4] = turned.x(), qpos[5] = turned.y(), qpos[6] = turned.z();
    } else {
      // a random orientation, held just above the floor somewhere near the centre
      const Eigen::Quaterniond q = RandomRotation(tilt_rng);
      qpos[0] = tilt_rng.Uniform(-0.1, 0.1), qpos[1] = tilt_rng.Uniform(-0.1, 0.1);
      qpos[2] = lift;
      qpos[3] = q.w(), qpos[4] = q.x(), qpos[5] = q.y(), qpos[6] = q.z();
    }
    mju_zero(d->qvel, m->nv);
    mj_forward(m, d);
    Frame f = renderer.Render(m, d, params.camera, kRenderDepth | kRenderModal | kRenderRgb);
    const cv::Mat mask = f.modal == 1;
    const cv::Rect box = cv::boundingRect(mask);
    if (box.area() == 0)
      throw std::runtime_error("target views of " + object.name + ": object not visible");
    const cv::Rect crop = (box + cv::Size(2 * params.margin, 2 * params.margin) -
                           cv::Point(params.margin, params.margin)) &
                          cv::Rect(0, 0, mask.cols, mask.rows);
    TargetView view;
    view.rgb = f.rgb(crop).clone();
    view.mask = mask(crop).clone();
    view.depth = cv::Mat::zeros(crop.size(), CV_32FC1);
    f.depth(crop).copyTo(view.depth, view.mask);
    view.fx = params.camera.fx;
    views.push_back(std::move(view));
  }
  return views;
}

void WriteTargetViews(const std::filesystem::path& dir, const std::string& object_name,
                      const std::vector<TargetView>& views) {
  std::filesystem::create_directories(dir);
  nlohmann::json j = {
      {"object", object_name}, {"k", views.size()}, {"views", nlohmann::json::array()}};
  for (size_t i = 0; i < views.size(); ++i) {
    const TargetView& v = views[i];
    // WritePng may swap the channels of its argument in place: hand it a copy
    WritePng(dir / ViewName(i, "rgb"), v.rgb.clone());
    WritePng(dir / ViewName(i, "mask"), v.mask);
    WritePng(dir / ViewName(i, "depth"), DepthToMillimetres(v.depth));
    j["views"].push_back({{"rgb", ViewName(i, "rgb")},
                          {"mask", ViewName(i, "mask")},
                          {"depth_mm", ViewName(i, "depth")},
                          {"fx", v.fx},
                          {"pixels", cv::countNonZero(v.mask)}});
  }
  WriteFileAtomic(dir / "views.json", j.dump(2) + "\n");
}

std::vector<TargetView> ReadTargetViews(const std::filesystem::path& dir) {
  const std::filesystem::path index = dir / "views.json";
  nlohmann::json j;
  try {
    j = ParseJson(ReadFile(index));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(index.string() + ": " + e.what());
  }
  std::vector<TargetView> views;
  for (const auto& e : j.at("views")) {
    TargetView v;
    v.rgb = ReadPng(dir / e.at("rgb").get<std::string>());
    v.mask = ReadPng(dir / e.at("mask").get<std::string>());
    v.depth = MillimetresToDepth(ReadPng(dir / e.at("depth_mm").get<std::string>()));
    v.fx = e.value("fx", 552.5);
    if (v.rgb.type() != CV_8UC3 || v.mask.type() != CV_8UC1 || v.rgb.size() != v.mask.size()) {
      throw std::runtime_error((dir / e.at("rgb").get<std::string>()).string() +
                               ": not an RGB view with its mask");
    }
    views.push_back(std::move(v));
  }
  if (views.empty()) throw std::runtime_error(index.string() + ": no views");
  return views;
}

}  // namespace mechsearch
