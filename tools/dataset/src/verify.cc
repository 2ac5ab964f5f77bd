// Checking a dataset: every scene's files against its marker, masks against the COCO RLE
// and the modal ids, depth PNG (mm) against float32 (m), poses against masks and depth,
// and the global files against what the scenes assemble to.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "dataset_internal.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using dataset::CocoImageId;
using dataset::Id6;
using dataset::MaskName;
using dataset::ReadJson;
using dataset::ReadMarker;
using dataset::SceneRel;

// row-major 3x3 matrices and 3-vectors as the annotations write them
Eigen::Matrix3d Matrix3FromJson(const json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(static_cast<size_t>(3 * r + c)).get<double>();
  }
  return m;
}
Eigen::Vector3d Vector3FromJson(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

// ---------------------------------------------------------------- one scene

// checks one scene: its files against the marker, then every image; one line per problem
class SceneChecker {
 public:
  SceneChecker(const fs::path& dir, int scene, int views)
      : dir_(dir), scene_(scene), views_(views), rel_(SceneRel(scene)) {}

  std::vector<std::string> problems;
  int images = 0, annotations = 0;

  void Run() {
    const json marker = ReadMarker(dir_, scene_);
    if (marker.is_null()) {
      Problem(rel_, "incomplete or missing (no valid complete.json): rerun with --resume");
      return;
    }
    if (marker.contains("failed")) return;  // an empty scene, counted at render time
    if (marker.value("images", -1) != views_)
      Problem(rel_ + "/complete.json", "holds " + marker.value("images", json()).dump() +
                                           " images, the dataset " + std::to_string(views_));
    // every recorded file present and intact
    for (const auto& [name, rec] : marker.at("files").items()) {
      const fs::path p = dir_ / rel_ / name;
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) {
        Problem(rel_ + "/" + name, "missing");
        continue;
      }
      const std::string bytes = ReadFile(p);
      if (bytes.size() != rec.at("bytes").get<size_t>() ||
          ContentHash(bytes) != rec.at("fnv1a64").get<std::string>()) {
        Problem(rel_ + "/" + name,
                "content differs from the completion record (corrupt or edited)");
      }
    }
    try {
      CheckImages();
    } catch (const std::exception& e) {
      Problem(rel_, std::string("cannot be checked: ") + e.what());
    }
  }

 private:
  void Problem(const std::string& where, const std::string& what) {
    problems.push_back(where + ": " + what);
  }

  cv::Mat Load(const std::string& rel, int type) {
    const fs::path p = dir_ / rel_ / rel;
    CheckPngHeader(p);
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
    if (m.empty()) throw std::runtime_error(rel_ + "/" + rel + ": cannot read image");
    if (m.type() != type) throw std::runtime_error(rel_ + "/" + rel + ": unexpected pixel type");
    return m;
  }

  // the scene's JSON files, and its COCO annotations and images by id
  struct SceneFiles {
    json cams, gts, infos, heap, coco;
    std::map<std::pair<int64_t, int>, const json*> anns;  // by (image id, gt index)
    std::map<int64_t, const json*> coco_images;
  };
  // one view: its names, camera and the images its entries are checked against
  struct ViewImages {
    int v = 0;
    std::string key, im;
    int64_t image_id = 0;
    Eigen::Matrix3d K, r_w2c;
    Eigen::Vector3d t_w2c;
    cv::Mat modal, depth_m;
  };

  void CheckImages() {
    const fs::path sd = dir_ / rel_;
    SceneFiles f;
    f.cams = ReadJson(sd / "scene_camera.json");
    f.gts = ReadJson(sd / "scene_gt.json");
    f.infos = ReadJson(sd / "scene_gt_info.json");
    f.heap = ReadJson(sd / "heap.json");
    f.coco = ReadJson(sd / "coco.json");
    for (const json& a : f.coco.at("annotations"))
      f.anns[{a.at("image_id").get<int64_t>(), a.at("gt_index").get<int>()}] = &a;
    for (const json& im : f.coco.at("images")) f.coco_images[im.at("id").get<int64_t>()] = &im;
    for (int v = 0; v < views_; ++v) CheckView(f, v);
    for (const auto& [key, a] : f.anns) {
      if (key.first < CocoImageId(scene_, views_, 0) ||
          key.first > CocoImageId(scene_, views_, views_ - 1)) {
        Problem(rel_ + "/coco.json",
                "annotation " + a->at("id").dump() + " names an image outside its scene");
      }
    }
  }

  // one view's images against each other, its camera and its entries
  void CheckView(const SceneFiles& f, int v) {
    const fs::path sd = dir_ / rel_;
    ViewImages view;
    view.v = v;
    view.key = std::to_string(v), view.im = Id6(v);
    view.image_id = CocoImageId(scene_, views_, v);
    const std::string &key = view.key, &im = view.im;
    ++images;
    if (!f.cams.contains(key) || !f.gts.contains(key) || !f.infos.contains(key)) {
      Problem(rel_, "image " + key + " missing from scene_camera/scene_gt/scene_gt_info");
      return;
    }
    if (!f.coco_images.count(view.image_id))
      Problem(rel_ + "/coco.json", "no image entry " + std::to_string(view.image_id));
    const json& c = f.cams.at(key);
    view.K = Matrix3FromJson(c.at("cam_K"));
    view.r_w2c = Matrix3FromJson(c.at("cam_R_w2c"));
    view.t_w2c = Vector3FromJson(c.at("cam_t_w2c")) / 1000.0;
    const cv::Mat depth_mm = Load("depth/" + im + ".png", CV_16UC1);
    view.modal = Load("modal/" + im + ".png", CV_16UC1);
    try {
      view.depth_m = ReadNpy(sd / "depth_m" / (im + ".npy"));
    } catch (const std::exception& e) {
      Problem(rel_ + "/depth_m/" + im + ".npy", e.what());
      return;
    }
    const cv::Mat rgb = Load("rgb/" + im + ".png", CV_8UC3);
    if (view.depth_m.size() != depth_mm.size() || view.modal.size() != depth_mm.size() ||
        rgb.size() != depth_mm.size() || depth_mm.cols != c.value("width", 0) ||
        depth_mm.rows != c.value("height", 0)) {
      Problem(rel_ + "/" + im, "image sizes disagree with each other or with scene_camera.json");
      return;
    }
    CheckDepth(im, depth_mm, view.depth_m);
    // masks of each ground-truth entry
    const json& objects = f.heap.at("objects");
    const json& gl = f.gts.at(key);
    const json& il = f.infos.at(key);
    if (gl.size() != il.size())
      Problem(rel_ + "/scene_gt_info.json",
              "image " + key + ": entry count differs from scene_gt.json");
    std::vector<bool> inst_seen(objects.size() + 1, false);
    for (size_t g = 0; g < gl.size() && g < il.size(); ++g)
      CheckEntry(f, view, static_cast<int>(g), inst_seen);
    // every object in the bin has an entry; no mask id without one
    for (size_t k = 0; k < objects.size(); ++k) {
      if (objects[k].at("in_bin").get<bool>() != inst_seen[k + 1]) {
        Problem(rel_ + "/scene_gt.json", "image " + key + ": object " + std::to_string(k + 1) +
                                             " in_bin and listed disagree");
      }
    }
    double max_id = 0;
    cv::minMaxLoc(view.modal, nullptr, &max_id);
    if (max_id > static_cast<double>(objects.size()))
      Problem(rel_ + "/modal/" + im + ".png",
              "id " + std::to_string(static_cast<int>(max_id)) + " beyond the heap's objects");
  }

  // one ground-truth entry: its masks against the modal image and its pixel counts, its COCO
  // annotation, and its pose
  void CheckEntry(const SceneFiles& f, const ViewImages& view, int gi,
                  std::vector<bool>& inst_seen) {
    const size_t g = static_cast<size_t>(gi);
    const json& objects = f.heap.at("objects");
    const std::string &key = view.key, &im = view.im;
    const json& gt = f.gts.at(key)[g];
    const json& info = f.infos.at(key)[g];
    const int inst = gt.at("inst_id").get<int>();
    const std::string mname = MaskName(view.v, gi);
    if (inst < 1 || inst > static_cast<int>(objects.size())) {
      Problem(rel_ + "/scene_gt.json",
              "image " + key + " entry " + std::to_string(g) + ": inst_id out of range");
      return;
    }
    inst_seen[static_cast<size_t>(inst)] = true;
    const cv::Mat visib = Load("mask_visib/" + mname, CV_8UC1);
    const cv::Mat full = Load("mask/" + mname, CV_8UC1);
    const cv::Mat from_modal = view.modal == inst;
    const int off_modal = cv::countNonZero((visib != 0) != from_modal);
    if (off_modal)
      Problem(rel_ + "/mask_visib/" + mname, std::to_string(off_modal) +
                                                 " pixels disagree with modal/" + im + ".png id " +
                                                 std::to_string(inst));
    const int outside = cv::countNonZero((visib != 0) & (full == 0));
    if (outside)
      Problem(rel_ + "/mask_visib/" + mname,
              std::to_string(outside) + " visible pixels outside the amodal mask");
    const int px_visib = cv::countNonZero(visib), px_all = cv::countNonZero(full);
    if (px_visib != info.at("px_count_visib").get<int>() ||
        px_all != info.at("px_count_all").get<int>()) {
      Problem(rel_ + "/scene_gt_info.json", "image " + key + " entry " + std::to_string(g) +
                                                ": pixel counts disagree with the masks");
    }
    // coco: the visible mask and the amodal mask, decoded
    auto it = f.anns.find({view.image_id, gi});
    if (px_visib > 0 && it == f.anns.end()) {
      Problem(rel_ + "/coco.json", "no annotation for image " + std::to_string(view.image_id) +
                                       " entry " + std::to_string(g));
    } else if (it != f.anns.end()) {
      ++annotations;
      CheckCoco(*it->second, visib, full, "mask_visib/" + mname, "mask/" + mname, inst);
    }
    CheckPose(gt, objects.at(static_cast<size_t>(inst - 1)), view.K, view.r_w2c, view.t_w2c, full,
              view.depth_m, from_modal, key, gi);
  }

  // png millimetres against float metres: same holes, within rounding, plausible range
  void CheckDepth(const std::string& im, const cv::Mat& depth_mm, const cv::Mat& depth_m) {
    int holes = 0, off = 0, valid = 0;
    double sum = 0;
    for (int r = 0; r < depth_mm.rows; ++r) {
      const uint16_t* a = depth_mm.ptr<uint16_t>(r);
      const float* b = depth_m.ptr<float>(r);
      for (int c = 0; c < depth_mm.cols; ++c) {
        const double m = static_cast<double>(b[c]);
        if ((a[c] == 0) != (m <= 0.0 || !std::isfinite(m) || m > 65.535)) {
          ++holes;
          continue;
        }
        if (a[c] == 0) continue;
        ++valid;
        sum += m;
        if (std::abs(a[c] * 1e-3 - m) > 0.5e-3 + 1e-6) ++off;
      }
    }
    if (holes)
      Problem(rel_ + "/depth/" + im + ".png",
              std::to_string(holes) + " pixels where the PNG and the .npy disagree on no return");
    if (off)
      Problem(rel_ + "/depth/" + im + ".png", std::to_string(off) + " pixels differ from depth_m/" +
                                                  im + ".npy by more than 0.5 mm (units?)");
    const double mean = valid ? sum / valid : 0.0;
    if (!valid || mean < 0.1 || mean > 5.0) {
      Problem(rel_ + "/depth_m/" + im + ".npy",
              "mean depth " + std::to_string(mean) + " m is not a bin 0.7-0.9 m away (units?)");
    }
  }

  void CheckCoco(const json& a, const cv::Mat& visib, const cv::Mat& full,
                 const std::string& visib_rel, const std::string& full_rel, int inst) {
    const std::string where = rel_ + "/coco.json annotation " + a.at("id").dump();
    if (a.at("inst_id").get<int>() != inst) Problem(where, "inst_id disagrees with scene_gt.json");
    for (const bool amodal_mask : {false, true}) {
      const json& seg = a.at(amodal_mask ? "amodal_segmentation" : "segmentation");
      const cv::Mat& mask = amodal_mask ? full : visib;
      Rle rle;
      try {
        // the size is checked before anything is decoded at it
        const int rows = seg.at("size").at(0).get<int>(), cols = seg.at("size").at(1).get<int>();
        if (rows != mask.rows || cols != mask.cols) {
          Problem(where, "RLE size differs from the image");
          continue;
        }
        rle = RleFromString(seg.at("counts").get<std::string>(), rows, cols);
        const cv::Mat decoded = DecodeRle(rle);
        if (decoded.size() != mask.size()) {
          Problem(where, "RLE size differs from the image");
          continue;
        }
        const int diff = cv::countNonZero(decoded != (mask != 0));
        if (diff)
          Problem(rel_ + "/" + (amodal_mask ? full_rel : visib_rel),
                  std::to_string(diff) + " pixels disagree with the COCO RLE of annotation " +
                      a.at("id").dump());
      } catch (const std::invalid_argument& e) {
        Problem(where, std::string("bad RLE: ") + e.what());
        continue;
      }
      const int64_t area = RleArea(rle);
      const std::vector<int> box = RleBox(rle);
      const json& jbox = a.at(amodal_mask ? "amodal_bbox" : "bbox");
      if (area != a.at(amodal_mask ? "amodal_area" : "area").get<int64_t>() || jbox != json(box)) {
        Problem(where,
                std::string(amodal_mask ? "amodal " : "") + "area or bbox disagrees with its RLE");
      }
    }
  }

  // the pose must land on the mask: the amodal mask lies within the projected bounding
  // sphere about the pose, and the visible pixels, deprojected with cam_K and depth, lie
  // within the object's radius of it (the point cloud lands on the geometry)
  void CheckPose(const json& gt, const json& object, const Eigen::Matrix3d& K,
                 const Eigen::Matrix3d& r_w2c, const Eigen::Vector3d& t_w2c, const cv::Mat& full,
                 const cv::Mat& depth_m, const cv::Mat& visib, const std::string& key, int g) {
    const std::string where = rel_ + "/scene_gt.json image " + key + " entry " + std::to_string(g);
    const Eigen::Vector3d t = Vector3FromJson(gt.at("cam_t_m2c")) / 1000.0;
    const Eigen::Matrix3d r = Matrix3FromJson(gt.at("cam_R_m2c"));
    // extrinsics and the world pose agree
    const Eigen::Vector3d world = Vector3FromJson(object.at("position_m"));
    if ((r_w2c * world + t_w2c - t).norm() > 1e-6)
      Problem(where, "cam_t_m2c disagrees with cam_R_w2c, cam_t_w2c and heap.json");
    const auto& q = object.at("quaternion_wxyz");
    const Eigen::Quaterniond qw(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(),
                                q.at(3).get<double>());
    if ((r_w2c * qw.toRotationMatrix() - r).norm() > 1e-6)
      Problem(where, "cam_R_m2c disagrees with cam_R_w2c and heap.json");
    if (std::abs(r.determinant() - 1.0) > 1e-6) Problem(where, "cam_R_m2c is not a rotation");

    if (t.z() <= 0) return;
    const Eigen::Vector3d p = K * t;
    const double u = p.x() / p.z(), v = p.y() / p.z();
    // every amodal pixel lies within the image of the object's bounding sphere about the
    // projected centre (true for objects cut by the border too); 1.3 covers off-axis stretch
    const double radius_m = object.at("radius_m").get<double>();
    const double limit = 1.3 * K(0, 0) * radius_m / std::max(t.z() - radius_m, 1e-3) + 2.0;
    double reach2 = -1;
    for (int row = 0; row < full.rows; ++row) {
      const unsigned char* mrow = full.ptr<unsigned char>(row);
      for (int col = 0; col < full.cols; ++col) {
        if (mrow[col]) reach2 = std::max(reach2, (col - u) * (col - u) + (row - v) * (row - v));
      }
    }
    if (reach2 > limit * limit) {
      char buf[200];
      std::snprintf(buf, sizeof(buf),
                    "amodal mask reaches %.0f px from the pose's projection (%.1f, %.1f), more "
                    "than the object's radius allows (%.0f px)",
                    std::sqrt(reach2), u, v, limit);
      Problem(where, buf);
    }
    // the point cloud of the visible pixels lands on the object
    const double radius = object.at("radius_m").get<double>() + 0.003;
    int far = 0, total = 0;
    for (int row = 0; row < visib.rows; ++row) {
      const unsigned char* mrow = visib.ptr<unsigned char>(row);
      const float* drow = depth_m.ptr<float>(row);
      for (int col = 0; col < visib.cols; ++col) {
        if (!mrow[col] || drow[col] <= 0) continue;
        const double z = static_cast<double>(drow[col]);
        const Eigen::Vector3d pt((col - K(0, 2)) * z / K(0, 0), (row - K(1, 2)) * z / K(1, 1), z);
        ++total;
        if ((pt - t).norm() > radius) ++far;
      }
    }
    if (total > 0 && far > total / 100) {
      Problem(where,
              std::to_string(far) + " of " + std::to_string(total) +
                  " visible pixels deproject farther than the object's radius from its pose");
    }
  }

  const fs::path& dir_;
  int scene_, views_;
  std::string rel_;
};

}  // namespace

VerifyReport VerifyDataset(const fs::path& dir, int jobs) {
  VerifyReport report;
  dataset::DatasetInfo info;
  try {
    info = dataset::ReadDatasetInfo(dir);
  } catch (const std::exception& e) {
    report.problems.push_back(e.what());
    return report;
  }
  report.scenes = info.heaps;

  // scenes in parallel, problems reported in scene order
  std::vector<std::vector<std::string>> problems(static_cast<size_t>(info.heaps));
  std::atomic<int> images{0}, annotations{0};
  auto work = [&](int i) {
    {
      SceneChecker checker(dir, i, info.views);
      try {
        checker.Run();
      } catch (const std::exception& e) {
        checker.problems.push_back(SceneRel(i) + ": " + e.what());
      }
      problems[static_cast<size_t>(i)] = std::move(checker.problems);
      images += checker.images;
      annotations += checker.annotations;
    }
  };
  WorkerPoolOptions pool;
  pool.workers = jobs;
  ParallelFor(info.heaps, pool, work);
  for (auto& p : problems) report.problems.insert(report.problems.end(), p.begin(), p.end());
  report.images = images;
  report.annotations = annotations;

  // the global files must be exactly what the scene files assemble to
  dataset::HashOutput expected;
  AssembleResult a;
  try {
    a = dataset::Assemble(dir, expected, true);
  } catch (const std::exception& e) {
    report.problems.push_back(std::string("global files cannot be assembled: ") + e.what());
    return report;
  }
  for (const auto& [rel, hash] : expected.hashes) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / rel, ec)) {
      report.problems.push_back(rel + ": missing (run `mechsearch dataset merge " + dir.string() +
                                "` once every scene is complete)");
    } else if (dataset::HashFile(dir / rel) != hash) {
      report.problems.push_back(
          rel + ": does not match the scene files (stale or edited; `mechsearch dataset merge " +
          dir.string() + "` rebuilds it)");
    }
  }
  return report;
}

nlohmann::json VerifyReportJson(const VerifyReport& r) {
  return {{"scenes", r.scenes},
          {"images", r.images},
          {"annotations", r.annotations},
          {"ok", r.ok()},
          {"problems", r.problems}};
}

}  // namespace mechsearch
