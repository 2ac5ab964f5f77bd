// MJCF compilation: scenes compile from memory, buffers are sized, bad input is an error.
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/models/procedural.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/scene.h"
#include "mechsearch/sim/world.h"

namespace mechsearch {
namespace {

class MjcfTest : public testing::MujocoTest {};

TEST_F(MjcfTest, HeapSceneCompilesWithOneFreeBodyPerObject) {
  std::vector<ObjectModel> models;
  for (int i = 0; i < 13; ++i) models.push_back(GenerateObject(0, i));
  SceneSpec scene;
  scene.tools.include = false;  // objects only: the counts below are the objects'
  for (size_t i = 0; i < models.size(); ++i) {
    scene.objects.push_back({&models[i],
                             Eigen::Vector3d(0.0, 0.0, 0.1 + 0.2 * static_cast<double>(i)),
                             Eigen::Quaterniond::Identity()});
  }
  World world = World::FromXml(BuildMjcf(scene));
  const mjModel* m = world.model();
  EXPECT_EQ(m->njnt, 13);
  EXPECT_EQ(m->nq, 13 * 7);
  // explicit inertia reaches the model unchanged
  for (int k = 0; k < 13; ++k) {
    int body = mj_name2id(m, mjOBJ_BODY, ObjectBodyName(k).c_str());
    ASSERT_GE(body, 0);
    EXPECT_NEAR(m->body_mass[body], models[static_cast<size_t>(k)].mass, 1e-9);
    EXPECT_EQ(ObjectQposAddress(m, k), 7 * k);
  }
  // hull geoms collide, the visual geom does not
  int colliding = 0;
  for (int g = 0; g < m->ngeom; ++g) colliding += m->geom_contype[g] != 0 && m->geom_bodyid[g] > 1;
  int hulls = 0;
  for (const ObjectModel& o : models) hulls += static_cast<int>(o.hulls.size());
  EXPECT_EQ(colliding, hulls);
  // the arena is the scene's own figure (not MuJoCo's default guess), it grows with the heap,
  // and it stays far below what a fixed large arena would cost per world
  auto arena_of = [](const SceneSpec& s) {
    const std::string xml = BuildMjcf(s);
    const size_t at = xml.find("<size memory=\"");
    EXPECT_NE(at, std::string::npos);
    return mjtSize{1024} * std::stol(xml.substr(at + 14));
  };
  EXPECT_EQ(m->narena, arena_of(scene));
  SceneSpec smaller = scene;
  smaller.objects.resize(4);
  EXPECT_LT(arena_of(smaller), arena_of(scene));
  EXPECT_LT(m->narena, mjtSize{64} << 20);
  // with the tools, objects keep their state addresses and the tools add theirs after
  scene.tools.include = true;
  World with_tools = World::FromXml(BuildMjcf(scene));
  EXPECT_EQ(ObjectQposAddress(with_tools.model(), 12), 7 * 12);
  EXPECT_EQ(with_tools.model()->nmocap, 3);
  EXPECT_LT(with_tools.model()->narena, mjtSize{64} << 20);
  // the hull meshes appear where the object model put them (MuJoCo recentres meshes)
  mj_forward(m, world.data());
  int body0 = mj_name2id(m, mjOBJ_BODY, ObjectBodyName(0).c_str());
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body0 || m->geom_contype[g] == 0) continue;
    const int mesh = m->geom_dataid[g];
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int v = m->mesh_vertadr[mesh]; v < m->mesh_vertadr[mesh] + m->mesh_vertnum[mesh]; ++v) {
      mjtNum local[3] = {m->mesh_vert[3 * v], m->mesh_vert[3 * v + 1], m->mesh_vert[3 * v + 2]},
             world_pt[3];
      mju_mulMatVec3(world_pt, world.data()->geom_xmat + 9 * g, local);
      Eigen::Vector3d p(world_pt[0] + world.data()->geom_xpos[3 * g],
                        world_pt[1] + world.data()->geom_xpos[3 * g + 1],
                        world_pt[2] + world.data()->geom_xpos[3 * g + 2]);
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    Aabb expected = BoundsOf(models[0].hulls[0]);
    EXPECT_LT((lo - (expected.min + Eigen::Vector3d(0, 0, 0.1))).norm(), 1e-6);
    EXPECT_LT((hi - (expected.max + Eigen::Vector3d(0, 0, 0.1))).norm(), 1e-6);
  }
}

TEST_F(MjcfTest, BadXmlIsAnErrorWithMujocosReason) {
  try {
    World::FromXml("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does not compile"), std::string::npos) << e.what();
  }
}

TEST_F(MjcfTest, WarningsAreReportedAndCleared) {
  World world = World::FromXml(
      "<mujoco><size memory='2K'/><worldbody><geom type='plane' size='1 1 1'/>"
      "<body pos='0 0 0.01'><freejoint/><geom type='box' size='.1 .1 .1'/></body>"
      "</worldbody></mujoco>");
  mj_step(world.model(), world.data());
  std::vector<std::string> w = world.TakeWarnings();
  ASSERT_EQ(w.size(), 1u);
  // a box on a plane needs more than a 2 KB arena holds
  EXPECT_NE(w[0].find("constraint buffer full"), std::string::npos);
  EXPECT_TRUE(world.TakeWarnings().empty());
  // each warning under its own name: a bad number in qpos
  World other = World::FromXml(
      "<mujoco><worldbody><body><freejoint/><geom type='box' size='.1 .1 .1'/></body>"
      "</worldbody></mujoco>");
  other.data()->qpos[0] = std::numeric_limits<mjtNum>::quiet_NaN();
  mj_step(other.model(), other.data());
  w = other.TakeWarnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("bad number in qpos"), std::string::npos) << w[0];
  testing::WarningLog::Get().Take();  // this test provoked its warning on purpose
}

}  // namespace
}  // namespace mechsearch
