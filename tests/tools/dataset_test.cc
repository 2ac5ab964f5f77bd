// Dataset contracts: COCO RLE, depth units, resume, shard merge, verify, I/O errors.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../support/mujoco_test.h"
#include "mechsearch/base/io.h"
#include "mechsearch/dataset/dataset.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

// every regular file under dir, relative path -> bytes
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = ReadFile(e.path());
  }
  return out;
}

// equal trees, naming the first file that differs
void ExpectSameTree(const fs::path& a, const fs::path& b) {
  const auto ta = Tree(a), tb = Tree(b);
  for (const auto& [rel, bytes] : ta) {
    auto it = tb.find(rel);
    if (it == tb.end()) {
      ADD_FAILURE() << rel << " only in " << a;
    } else if (it->second != bytes) {
      ADD_FAILURE() << rel << " differs between " << a << " and " << b;
    }
  }
  for (const auto& [rel, bytes] : tb) {
    if (!ta.count(rel)) ADD_FAILURE() << rel << " only in " << b;
  }
  EXPECT_GT(ta.size(), 20u);
}

bool Mentions(const VerifyReport& r, const std::string& a, const std::string& b) {
  return std::any_of(r.problems.begin(), r.problems.end(), [&](const std::string& p) {
    return p.find(a) != std::string::npos && p.find(b) != std::string::npos;
  });
}

// ---------------------------------------------------------------- COCO RLE

TEST(CocoRle, KnownCountsAndStrings) {
  // column-major: in a 2x3 mask, (row 0, col 1) is pixel 2
  cv::Mat m(2, 3, CV_8UC1, cv::Scalar(0));
  m.at<uint8_t>(0, 1) = 1;
  EXPECT_EQ(EncodeRle(m).counts, (std::vector<uint32_t>{2, 1, 3}));
  // pycocotools strings: deltas from the fourth count on, negative ones sign-extended
  Rle r{1, 7, {1, 2, 3, 1}};
  EXPECT_EQ(RleToString(r), "123O");
  EXPECT_EQ(RleFromString("123O", 1, 7).counts, r.counts);
  EXPECT_EQ(RleToString(Rle{2, 2, {4}}), "4");
  EXPECT_EQ(RleToString(Rle{2, 2, {0, 4}}), "04");
  // a mask starting inside begins with an empty run
  cv::Mat full(3, 4, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(EncodeRle(full).counts, (std::vector<uint32_t>{0, 12}));
  EXPECT_THROW(RleFromString("1\x7f", 2, 2), std::invalid_argument);
}

TEST(CocoRle, DecodingRejectsCountsThatDoNotFillTheImage) {
  EXPECT_THROW(DecodeRle(Rle{2, 2, {3}}), std::invalid_argument);
}

TEST(CocoRle, RoundTripOfRandomMasksAreaAndBox) {
  Rng rng(42);
  for (int trial = 0; trial < 40; ++trial) {
    const int h = 1 + static_cast<int>(rng.Index(60)), w = 1 + static_cast<int>(rng.Index(80));
    cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
    // blobs, single pixels, and sometimes an empty or full mask
    if (trial == 1) mask.setTo(255);
    for (int b = 0; trial > 1 && b < static_cast<int>(rng.Index(5)); ++b) {
      cv::circle(mask,
                 {static_cast<int>(rng.Index(static_cast<uint64_t>(w))),
                  static_cast<int>(rng.Index(static_cast<uint64_t>(h)))},
                 static_cast<int>(rng.Index(20)), cv::Scalar(255), -1);
    }
    if (trial > 1 && rng.Index(2))
      mask.at<uint8_t>(static_cast<int>(rng.Index(static_cast<uint64_t>(h))), 0) = 7;
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Rle rle = EncodeRle(mask);
    const Rle back = RleFromString(RleToString(rle), h, w);
    EXPECT_EQ(back.counts, rle.counts);
    cv::Mat decoded = DecodeRle(back);
    EXPECT_EQ(cv::countNonZero(decoded != (mask != 0)), 0);
    EXPECT_EQ(RleArea(rle), cv::countNonZero(mask));
    // the box by brute force (cv::boundingRect misses pixels of tiny masks in OpenCV 4.6)
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        if (!mask.at<uint8_t>(r, c)) continue;
        x0 = std::min(x0, c), y0 = std::min(y0, r), x1 = std::max(x1, c), y1 = std::max(y1, r);
      }
    }
    const std::vector<int> box =
        x1 < 0 ? std::vector<int>{0, 0, 0, 0} : std::vector<int>{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
    EXPECT_EQ(RleBox(rle), box);
  }
  // a full-size image mask with long runs (multi-character counts)
  cv::Mat big(384, 512, CV_8UC1, cv::Scalar(0));
  cv::rectangle(big, {100, 50, 300, 200}, cv::Scalar(255), -1);
  EXPECT_EQ(
      cv::countNonZero(DecodeRle(RleFromString(RleToString(EncodeRle(big)), 384, 512)) != big), 0);
}

// ---------------------------------------------------------------- cameras

TEST(DatasetViews, CamerasStayInTheGeneratorRanges) {
  ViewRanges ranges;
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Camera cam = SampleView(ranges, rng);
    EXPECT_EQ(cam.fx, cam.fy);
    EXPECT_GE(cam.fx, 535.0);
    EXPECT_LE(cam.fx, 560.0);
    EXPECT_LE(std::abs(cam.cx - 255.5), 2.5);
    EXPECT_LE(std::abs(cam.cy - 191.5), 2.5);
    const Eigen::Vector3d eye = cam.world_from_camera.translation();
    EXPECT_GE(eye.z(), 0.7 - 1e-12);
    EXPECT_LE(eye.z(), 0.9 + 1e-12);
    // the optical axis looks down, at most 10 degrees off, at a point near the bin centre
    const Eigen::Vector3d axis = cam.world_from_camera.linear().col(2);
    EXPECT_GE(-axis.z(), std::cos(10.0 * std::numbers::pi / 180.0) - 1e-9);
    const Eigen::Vector3d hit = eye + axis * (-eye.z() / axis.z());
    EXPECT_LE(std::abs(hit.x()), 0.05 + 1e-9);
    EXPECT_LE(std::abs(hit.y()), 0.05 + 1e-9);
  }
}

// ---------------------------------------------------------------- rendered datasets

class DatasetTest : public testing::MujocoTest {
 protected:
  static DatasetConfig SmallConfig() {
    DatasetConfig c;
    c.heaps = 2;
    c.views = 2;
    c.min_objects = c.max_objects = 5;
    c.seed = 3;
    c.test_every = 2;  // heap 1 is the test split
    return c;
  }
  static DatasetRunStats Render(const fs::path& dir, int jobs = 1, int shard = 0, int shards = 1,
                                bool resume = false) {
    DatasetRunOptions o;
    o.jobs = jobs;
    o.shard_index = shard;
    o.shard_count = shards;
    o.resume = resume;
    return RenderDataset(testing::SmallObjectSet(), SmallConfig(), dir, o);
  }
  // one run of the small dataset, rendered once per test binary
  static const fs::path& Reference() {
    static const fs::path dir = [] {
      fs::path d = testing::TempDir("dataset_reference");
      DatasetRunStats s = Render(d);
      EXPECT_TRUE(s.assembled);
      return d;
    }();
    return dir;
  }
  static fs::path CopyOf(const fs::path& from, const std::string& name) {
    fs::path to = testing::TempDir(name);
    fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return to;
  }
};

TEST_F(DatasetTest, WritesEveryFileAndVerifiesClean) {
  const fs::path& dir = Reference();
  for (const char* f :
       {"dataset.json", "camera.json", "coco/instances_train.json", "coco/instances_test.json",
        "splits/train.txt", "splits/test.txt", "scenes/000001/scene_gt_info.json",
        "scenes/000001/mask_visib/000001_000004.png", "scenes/000000/depth_m/000001.npy"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  }
  EXPECT_EQ(ReadFile(dir / "splits/test.txt"),
            "scenes/000001/rgb/000000.png\nscenes/000001/rgb/000001.png\n");
  const nlohmann::json coco = nlohmann::json::parse(ReadFile(dir / "coco/instances_train.json"));
  ASSERT_EQ(coco.at("images").size(), 2u);
  EXPECT_GT(coco.at("annotations").size(), 4u);
  const VerifyReport r = VerifyDataset(dir);
  EXPECT_TRUE(r.ok()) << r.problems.front();
  EXPECT_EQ(r.images, 4);
}

TEST_F(DatasetTest, DepthPngToMetresAndBack) {
  const fs::path scene = Reference() / "scenes/000000";
  const cv::Mat png = ReadPng(scene / "depth/000000.png");
  const cv::Mat metres = ReadNpy(scene / "depth_m/000000.npy");
  ASSERT_EQ(png.type(), CV_16UC1);
  ASSERT_EQ(metres.type(), CV_32FC1);
  // millimetres to metres lands within rounding; metres to millimetres gives the PNG back
  cv::Mat back = MillimetresToDepth(png);
  cv::Mat diff = cv::abs(back - metres);
  double worst = 0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 0.0005 + 1e-6);
  EXPECT_EQ(cv::countNonZero(DepthToMillimetres(metres) != png), 0);
  // the bin floor is 0.7-0.9 m below the camera: metres, not millimetres
  EXPECT_GT(cv::mean(metres, metres > 0)[0], 0.6);
  EXPECT_LT(cv::mean(metres, metres > 0)[0], 1.0);
  // the written intrinsics put the deprojected floor at world z = 0
  const nlohmann::json cam = nlohmann::json::parse(ReadFile(scene / "scene_camera.json")).at("0");
  const double fx = cam["cam_K"][0], cx = cam["cam_K"][2], fy = cam["cam_K"][4],
               cy = cam["cam_K"][5];
  Eigen::Matrix3d r_w2c;
  for (int i = 0; i < 9; ++i) r_w2c(i / 3, i % 3) = cam["cam_R_w2c"][static_cast<size_t>(i)];
  const Eigen::Vector3d t_w2c(cam["cam_t_w2c"][0].get<double>() / 1000,
                              cam["cam_t_w2c"][1].get<double>() / 1000,
                              cam["cam_t_w2c"][2].get<double>() / 1000);
  const cv::Mat modal = ReadPng(scene / "modal/000000.png");
  int floor = 0, on_plane = 0;
  for (int v = 150; v < 234; v += 4) {
    for (int u = 200; u < 312; u += 4) {
      const double z = static_cast<double>(metres.at<float>(v, u));
      if (modal.at<uint16_t>(v, u) != 0 || z <= 0) continue;
      const Eigen::Vector3d p((u - cx) * z / fx, (v - cy) * z / fy, z);
      const Eigen::Vector3d w = r_w2c.transpose() * (p - t_w2c);
      ++floor;
      on_plane += std::abs(w.z()) < 0.002;
    }
  }
  ASSERT_GT(floor, 20);
  EXPECT_GT(on_plane, floor * 9 / 10);
}

TEST_F(DatasetTest, SameBytesForTwoWorkers) {
  const fs::path dir = testing::TempDir("dataset_jobs2");
  Render(dir, 2);
  ExpectSameTree(Reference(), dir);
}

TEST_F(DatasetTest, ResumeSkipsFinishedScenesAndRedoesATornOne) {
  const fs::path dir = CopyOf(Reference(), "dataset_resume");
  // scene 1 torn: no marker, a file missing, a leftover temp file
  fs::remove(dir / "scenes/000001/complete.json");
  fs::remove(dir / "scenes/000001/mask/000001_000002.png");
  WriteFileAtomic(dir / "scenes/000001/rgb/000001.png.tmp.123", "torn");
  const auto before = fs::last_write_time(dir / "scenes/000000/rgb/000000.png");
  EXPECT_FALSE(VerifyDataset(dir).ok());
  const DatasetRunStats s = Render(dir, 1, 0, 1, true);
  EXPECT_EQ(s.heaps_skipped, 1);
  EXPECT_EQ(s.heaps_rendered, 1);
  EXPECT_EQ(s.images, 2);
  EXPECT_EQ(fs::last_write_time(dir / "scenes/000000/rgb/000000.png"), before);
  ExpectSameTree(Reference(), dir);
}

TEST_F(DatasetTest, ShardsMergeToTheSingleRunBytes) {
  // shards in their own folders, merged
  const fs::path a = testing::TempDir("dataset_shard0"), b = testing::TempDir("dataset_shard1");
  const DatasetRunStats s0 = Render(a, 1, 0, 2);
  EXPECT_FALSE(s0.assembled);
  EXPECT_EQ(s0.scenes_missing, 1);
  EXPECT_FALSE(fs::exists(a / "coco/instances_train.json"));
  Render(b, 1, 1, 2);
  const fs::path merged = testing::TempDir("dataset_merged");
  const AssembleResult m = MergeDatasets({a, b}, merged);
  EXPECT_TRUE(m.written);
  ExpectSameTree(Reference(), merged);
  // the second shard into the first one's folder completes it in place
  const DatasetRunStats s1 = Render(a, 1, 1, 2);
  EXPECT_TRUE(s1.assembled);
  ExpectSameTree(Reference(), a);
  // assembling again changes nothing
  AssembleDataset(a);
  ExpectSameTree(Reference(), a);
}

TEST_F(DatasetTest, VerifyCatchesACorruptedMask) {
  const fs::path dir = CopyOf(Reference(), "dataset_corrupt");
  ASSERT_TRUE(VerifyDataset(dir).ok());
  // a visible mask grown by a few pixels, rewritten as a valid PNG
  const fs::path mask = dir / "scenes/000000/mask_visib/000001_000002.png";
  cv::Mat m = ReadPng(mask);
  cv::dilate(m, m, cv::Mat::ones(5, 5, CV_8UC1));
  WritePng(mask, m);
  const VerifyReport r = VerifyDataset(dir);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(Mentions(r, "mask_visib/000001_000002.png", "COCO RLE"))
      << ::testing::PrintToString(r.problems);
  EXPECT_TRUE(Mentions(r, "mask_visib/000001_000002.png", "modal"));
}

TEST_F(DatasetTest, VerifyCatchesDepthInTheWrongUnits) {
  const fs::path dir = CopyOf(Reference(), "dataset_units");
  const fs::path npy = dir / "scenes/000001/depth_m/000000.npy";
  WriteNpy(npy, ReadNpy(npy) * 1000.0);  // millimetres where metres belong
  const VerifyReport r = VerifyDataset(dir);
  EXPECT_TRUE(Mentions(r, "depth", "units")) << ::testing::PrintToString(r.problems);
}

TEST_F(DatasetTest, VerifyCatchesAStaleCocoFile) {
  const fs::path dir = CopyOf(Reference(), "dataset_stale");
  std::string coco = ReadFile(dir / "coco/instances_test.json");
  coco.replace(coco.find("\"iscrowd\":0"), 11, "\"iscrowd\":1");
  WriteFileAtomic(dir / "coco/instances_test.json", coco);
  EXPECT_TRUE(Mentions(VerifyDataset(dir), "coco/instances_test.json", "does not match"));
}

TEST_F(DatasetTest, UnwritableOutputGivesAClearError) {
  // a regular file where a folder must go: fails for root too
  const fs::path base = testing::TempDir("dataset_unwritable");
  WriteFileAtomic(base / "file", "x");
  const fs::path dir = base / "file" / "ds";
  try {
    Render(dir);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir.string()), std::string::npos) << what;
    EXPECT_NE(what.find("cannot create folder"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST_F(DatasetTest, RefusesAFolderOfOtherSettingsOrCodeNamingTheFirstDifference) {
  // the error of rendering `c` into a copy of the reference, which must stay as it was
  auto RefusalOf = [](const DatasetConfig& c, const std::string& name) {
    const fs::path dir = CopyOf(Reference(), name);
    std::string what = "(no error)";
    try {
      RenderDataset(testing::SmallObjectSet(), c, dir, {});
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    ExpectSameTree(Reference(), dir);
    return what;
  };
  DatasetConfig views = SmallConfig();
  views.views = 3;
  const std::string what = RefusalOf(views, "dataset_other_views");
  EXPECT_NE(what.find("'views' (2 there, 3 now)"), std::string::npos) << what;
  // a tool parameter of the heap configuration, and the code version
  DatasetConfig tools = SmallConfig();
  tools.heap.tools.finger_damping = 100;
  const std::string tools_what = RefusalOf(tools, "dataset_other_tools");
  EXPECT_NE(tools_what.find("'config.heap.tools.finger_damping' (150.0 there, 100.0 now)"),
            std::string::npos)
      << tools_what;
  DatasetConfig code = SmallConfig();
  code.code_version = "0.0.0+other";
  EXPECT_NE(RefusalOf(code, "dataset_other_code").find("'code_version'"), std::string::npos);
}

}  // namespace
}  // namespace mechsearch
