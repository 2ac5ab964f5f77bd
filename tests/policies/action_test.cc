// Action primitives: planners on hand-made scenes, executed physically in MuJoCo.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/models/procedural.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

ObjectModel Box(const std::string& name, const Eigen::Vector3d& size, double density = 400) {
  ObjectModel o;
  o.name = name;
  o.family = "box";
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i) {
    c.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(), (i & 4 ? 0.5 : -0.5) * size.z());
  }
  o.hulls = {c};
  o.visual = ConvexHullMesh(c);
  o.rgba = {0.8f, 0.3f, 0.2f, 1.0f};
  SetMassFromHulls(o, density);
  return o;
}

ObjectModel LyingCylinder(double radius, double length) {
  ObjectModel o;
  o.name = "cylinder";
  o.family = "cylinder";
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) {
    const double a = 2 * M_PI * i / 20;
    for (double x : {-length / 2, length / 2}) pts.emplace_back(x, radius * std::cos(a), radius * std::sin(a));
  }
  o.hulls = {pts};
  o.visual = ConvexHullMesh(pts);
  SetMassFromHulls(o, 500);
  return o;
}

class ActionTest : public testing::MujocoTest {
 protected:
  // a settled scene of the given objects at the given poses
  HeapSim Scene(std::vector<ObjectModel> models, std::vector<Eigen::Vector3d> positions,
                std::vector<Eigen::Quaterniond> rotations = {}) {
    if (rotations.empty()) rotations.assign(models.size(), Eigen::Quaterniond::Identity());
    HeapSim sim(SceneFromPoses(std::move(models), positions, rotations));
    sim.Settle(1.0);
    return sim;
  }
  Renderer renderer_;
};

TEST_F(ActionTest, SuctionOnALoneFlatBoxScoresHighAndSucceeds) {
  HeapSim sim = Scene({Box("box", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}});
  Observation obs = OracleObservation(sim, renderer_);
  Action a = MakeSuctionPlanner()->Plan(obs, obs.Mask(1), 1);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_GT(a.quality, 0.8);
  EXPECT_NEAR(a.position.z(), 0.04, 0.003);
  ActionOutcome out = Execute(sim, a, 0);
  EXPECT_TRUE(out.executed) << out.reason;
  EXPECT_TRUE(out.success) << out.reason;
  ASSERT_EQ(out.removed.size(), 1u);
  EXPECT_EQ(out.removal_kind[0], Removal::kGrasped);
}

}  // namespace
}  // namespace mechsearch
