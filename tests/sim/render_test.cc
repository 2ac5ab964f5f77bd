// Rendering contracts: metric depth, camera model, deprojection, masks of a known scene.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/perception/depth.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/sim/renderer.h"
#include "mechsearch/sim/scene.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {
namespace {

// a box object with its centre of mass at the origin
ObjectModel BoxObject(const Eigen::Vector3d& size) {
  ObjectModel o;
  o.name = "box";
  o.family = "box";
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                         (i & 4 ? 0.5 : -0.5) * size.z());
  }
  o.hulls = {corners};
  o.visual = ConvexHullMesh(corners);
  SetMassFromHulls(o, 500);
  return o;
}

// distance from a world point to the surface of a box of the given pose and size
double DistanceToBoxSurface(const Eigen::Vector3d& p, const Eigen::Isometry3d& pose,
                            const Eigen::Vector3d& size) {
  Eigen::Vector3d q = pose.inverse() * p;
  Eigen::Vector3d h = size / 2;
  Eigen::Vector3d outside = (q.cwiseAbs() - h).cwiseMax(0.0);
  if (outside.norm() > 0) return outside.norm();
  return (h - q.cwiseAbs()).minCoeff();  // inside: distance to the nearest face
}

class RenderTest : public testing::MujocoTest {
 protected:
  void Build(const Camera& camera) {
    scene_.camera = camera;
    scene_.objects = {{&box_, pose_.translation(), Eigen::Quaterniond(pose_.linear())}};
    world_.emplace(World::FromXml(BuildMjcf(scene_)));
  }
  ObjectModel box_ = BoxObject({0.10, 0.08, 0.05});
  Eigen::Isometry3d pose_ = [] {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translate(Eigen::Vector3d(0.05, -0.03, 0.025));
    p.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
    return p;
  }();
  SceneSpec scene_;
  std::optional<World> world_;
  Renderer renderer_;
};

TEST_F(RenderTest, BoxTopDepthWithinOneMillimetre) {
  Build(OverheadCamera(0.8));
  Frame f =
      renderer_.Render(world_->model(), world_->data(), scene_.camera, kRenderDepth | kRenderModal);
  // the box's top face projects around its centre
  Eigen::Vector3d top =
      scene_.camera.world_from_camera.inverse() * Eigen::Vector3d(0.05, -0.03, 0.05);
  Eigen::Vector2d uv = scene_.camera.Project(top);
  int checked = 0;
  for (int dv = -10; dv <= 10; ++dv) {
    for (int du = -10; du <= 10; ++du) {
      const float z =
          f.depth.at<float>(static_cast<int>(uv.y()) + dv, static_cast<int>(uv.x()) + du);
      EXPECT_NEAR(z, 0.75, 1e-3);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 441);
  // the bare floor far from the box reads the camera height
  Eigen::Vector2d floor_uv = scene_.camera.Project(scene_.camera.world_from_camera.inverse() *
                                                   Eigen::Vector3d(-0.2, 0.15, 0));
  EXPECT_NEAR(f.depth.at<float>(static_cast<int>(floor_uv.y()), static_cast<int>(floor_uv.x())),
              0.8, 1e-3);
}

TEST_F(RenderTest, DeprojectedPixelsLandOnTheBoxFromAnObliqueCamera) {
  Camera cam = OverheadCamera();
  cam.cx = 240.0;  // an off-centre principal point must be honoured too
  cam.cy = 200.0;
  cam.world_from_camera = LookAt({0.35, -0.3, 0.55}, {0.05, -0.03, 0.02}, {0, 0, 1});
  Build(cam);
  Frame f = renderer_.Render(world_->model(), world_->data(), cam, kRenderDepth | kRenderModal);
  cv::Mat mask = f.modal == 1;
  std::vector<Eigen::Vector3d> pts = DeprojectToWorld(f.depth, cam, mask);
  ASSERT_GT(pts.size(), 1000u);
  double worst = 0;
  for (const Eigen::Vector3d& p : pts)
    worst = std::max(worst, DistanceToBoxSurface(p, pose_, {0.10, 0.08, 0.05}));
  EXPECT_LT(worst, 2e-3) << "a box pixel deprojects " << worst * 1000 << " mm off the surface";
}

TEST_F(RenderTest, ModalInsideAmodalAndIdsMapToTheBody) {
  Build(OverheadCamera());
  Frame f =
      renderer_.Render(world_->model(), world_->data(), scene_.camera, kRenderModal | kRenderRgb);
  std::vector<cv::Mat> amodal =
      renderer_.RenderAmodal(world_->model(), world_->data(), scene_.camera);
  ASSERT_EQ(amodal.size(), 1u);
  cv::Mat modal = f.modal == 1;
  EXPECT_GT(cv::countNonZero(modal), 4000);  // about 74 x 59 px at 0.75 m
  EXPECT_EQ(cv::countNonZero(modal & ~amodal[0]), 0);
  // alone in the bin, the box is fully visible: modal equals amodal
  EXPECT_EQ(cv::countNonZero(modal ^ amodal[0]), 0);
  EXPECT_EQ(f.rgb.type(), CV_8UC3);
}

TEST_F(RenderTest, ANewModelAtTheAddressOfTheLastOneIsRenderedAsItself) {
  // two heaps' models of the same sizes: a box, then the same box 1.5 times as large (its
  // mesh, bounding volumes and buffer sizes alike, its vertices elsewhere)
  Build(OverheadCamera(0.8));
  mjModel* model = mj_copyModel(nullptr, world_->model());
  box_ = BoxObject({0.15, 0.12, 0.075});
  world_.reset();
  Build(OverheadCamera(0.8));
  mjData* data = mj_makeData(model);
  mj_forward(model, data);
  renderer_.Render(model, data, scene_.camera, kRenderDepth);
  // the second heap's model takes the first one's place at the same address (as the next
  // heap's may, once the last is freed)
  mj_copyModel(model, world_->model());
  mj_resetData(model, data);
  mj_forward(model, data);
  const Frame reused = renderer_.Render(model, data, scene_.camera, kRenderDepth | kRenderModal);
  const std::vector<cv::Mat> amodal = renderer_.RenderAmodal(model, data, scene_.camera);
  Renderer fresh;
  const Frame clean = fresh.Render(model, data, scene_.camera, kRenderDepth | kRenderModal);
  const std::vector<cv::Mat> amodal_clean = fresh.RenderAmodal(model, data, scene_.camera);
  EXPECT_EQ(cv::norm(reused.depth, clean.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(reused.modal != clean.modal), 0);
  ASSERT_EQ(amodal.size(), amodal_clean.size());
  for (size_t k = 0; k < amodal.size(); ++k)
    EXPECT_EQ(cv::countNonZero(amodal[k] != amodal_clean[k]), 0);
  mj_deleteData(data);
  mj_deleteModel(model);
}

TEST_F(RenderTest, RejectsNonSquarePixelsAndOversizedImages) {
  Build(OverheadCamera());
  Camera bad = scene_.camera;
  bad.fy = 500;
  EXPECT_THROW(renderer_.Render(world_->model(), world_->data(), bad, kRenderDepth),
               std::invalid_argument);
  bad = scene_.camera;
  bad.width = 4096;
  EXPECT_THROW(renderer_.Render(world_->model(), world_->data(), bad, kRenderDepth),
               std::invalid_argument);
}

TEST(DepthImages, MillimetrePngRoundTrip) {
  cv::Mat depth(4, 5, CV_32FC1, cv::Scalar(0.7534f));
  depth.at<float>(0, 0) = 0.0f;
  depth.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(2, 2) = 70.0f;  // beyond 16-bit millimetres
  auto dir = testing::TempDir("depthpng");
  WritePng(dir / "d.png", DepthToMillimetres(depth));
  cv::Mat back = MillimetresToDepth(ReadPng(dir / "d.png"));
  EXPECT_EQ(back.at<float>(0, 0), 0.0f);
  EXPECT_EQ(back.at<float>(1, 1), 0.0f);
  EXPECT_EQ(back.at<float>(2, 2), 0.0f);
  EXPECT_NEAR(back.at<float>(3, 3), 0.753f, 1e-6);
  WriteNpy(dir / "d.npy", depth);
  cv::Mat npy = ReadNpy(dir / "d.npy");
  EXPECT_EQ(npy.at<float>(3, 4), depth.at<float>(3, 4));
}

TEST(ImageFiles, WritingAnRgbPngLeavesTheImageUnchanged) {
  cv::Mat rgb(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat before = rgb.clone();
  auto dir = testing::TempDir("rgbpng");
  WritePng(dir / "c.png", rgb);
  EXPECT_EQ(cv::norm(rgb, before, cv::NORM_INF), 0.0);
  cv::Mat back = ReadPng(dir / "c.png");
  EXPECT_EQ(back.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));  // RGB order survives the round trip
}

}  // namespace
}  // namespace mechsearch
