// The executor's speed-ups (docs/throughput.md): a skipped free-space approach and a lift
// with the heap held must decide what the full simulation decides.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

class ExecutionSpeedupsTest : public testing::MujocoTest {
 protected:
  // a scene of boxes at the given positions, upright, as placed
  HeapSim Unsettled(const std::vector<Eigen::Vector3d>& sizes,
                    const std::vector<Eigen::Vector3d>& positions) {
    std::vector<ObjectModel> models;
    for (size_t i = 0; i < sizes.size(); ++i)
      models.push_back(testing::BoxObject("box" + std::to_string(i), sizes[i], 400));
    return HeapSim(SceneFromPoses(
        std::move(models), positions,
        std::vector<Eigen::Quaterniond>(sizes.size(), Eigen::Quaterniond::Identity())));
  }
  // the same, settled
  HeapSim Boxes(const std::vector<Eigen::Vector3d>& sizes,
                const std::vector<Eigen::Vector3d>& positions) {
    HeapSim sim = Unsettled(sizes, positions);
    sim.Settle(1.0);
    return sim;
  }
  // the suction action the planner picks on object k
  Action Suction(HeapSim& sim, int k) {
    Observation obs = OracleObservation(sim, renderer_);
    return MakeSuctionPlanner()->Plan(obs, obs.Mask(k + 1), 1);
  }
  Renderer renderer_;
};

ExecutionConfig Speedups(bool skip, bool hold, bool sleep = false) {
  ExecutionConfig c;
  c.skip_free_approach = skip;
  c.hold_clear_heap = hold;
  c.sleep_at_rest = sleep;
  return c;
}

TEST_F(ExecutionSpeedupsTest, ObjectBoxIsTheHullsExtent) {
  HeapSim sim = Boxes({{0.10, 0.07, 0.04}}, {{0.03, -0.02, 0.021}});
  const Eigen::AlignedBox3d box = sim.ObjectBox(0);
  const Eigen::Vector3d p = sim.ObjectPosition(0);
  EXPECT_LT((box.center() - p).norm(), 1e-3);
  EXPECT_LT((box.sizes() - Eigen::Vector3d(0.10, 0.07, 0.04)).norm(), 2e-3);
  // resting on the floor
  EXPECT_NEAR(box.min().z(), 0.0, 2e-3);
}

TEST_F(ExecutionSpeedupsTest, HeldObjectsKeepPoseAndVelocityAndGetTheirContactsBack) {
  HeapSim sim = Boxes({{0.05, 0.05, 0.05}, {0.05, 0.05, 0.05}}, {{-0.1, 0, 0.026}, {0.1, 0, 0.2}});
  const mjModel* m = sim.model();
  const int body = sim.ObjectBody(1);
  // box 1 is falling: held, it stays where it is, still falling
  const int qpos = m->jnt_qposadr[m->body_jntadr[body]], dof = m->jnt_dofadr[m->body_jntadr[body]];
  sim.data()->qvel[dof + 2] = -1.0;
  const std::vector<mjtNum> q0(sim.data()->qpos + qpos, sim.data()->qpos + qpos + 7);
  const std::vector<mjtNum> v0(sim.data()->qvel + dof, sim.data()->qvel + dof + 6);
  std::vector<int> contype;
  for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g)
    contype.push_back(m->geom_contype[g]);
  sim.HoldHeap(0);
  EXPECT_TRUE(sim.holding_heap());
  for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g)
    EXPECT_EQ(m->geom_contype[g], 0);
  for (int s = 0; s < 20; ++s) sim.Step();
  EXPECT_EQ(std::vector<mjtNum>(sim.data()->qpos + qpos, sim.data()->qpos + qpos + 7), q0);
  EXPECT_EQ(std::vector<mjtNum>(sim.data()->qvel + dof, sim.data()->qvel + dof + 6), v0);
  // the object not held moves on (gravity acts; it rests on the floor)
  EXPECT_NEAR(sim.ObjectBox(0).min().z(), 0.0, 2e-3);
  sim.ReleaseHeld();
  EXPECT_FALSE(sim.holding_heap());
  std::vector<int> after;
  for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g)
    after.push_back(m->geom_contype[g]);
  EXPECT_EQ(after, contype);
  // released, it falls and lands on the floor
  sim.Settle(1.0);
  EXPECT_NEAR(sim.ObjectBox(1).min().z(), 0.0, 2e-3);
}

TEST_F(ExecutionSpeedupsTest, RestingObjectsSleepAndAMovingOneWakesWhatItTouches) {
  // two boxes at rest, a third falling onto the second from 15 cm
  HeapSim drop = Unsettled({{0.05, 0.05, 0.05}, {0.05, 0.05, 0.05}, {0.04, 0.04, 0.04}},
                           {{-0.1, 0, 0.026}, {0.1, 0, 0.026}, {0.1, 0, 0.2}});
  drop.set_sleeping({true, 0.005, 0.1, 10});
  int woke = 0;
  bool slept = false;
  for (int s = 0; s < 200; ++s) {
    const bool was = drop.asleep(1), far_was = drop.asleep(0);
    drop.Step();
    slept |= drop.asleep(1);
    woke += was && !drop.asleep(1);
    // asleep through a step, an object has no contact with the floor or a sleeping object
    if (far_was && drop.asleep(0)) {
      for (int c = 0; c < drop.data()->ncon; ++c) {
        const int b1 = drop.model()->geom_bodyid[drop.data()->contact[c].geom1];
        const int b2 = drop.model()->geom_bodyid[drop.data()->contact[c].geom2];
        EXPECT_TRUE(b1 != drop.ObjectBody(0) && b2 != drop.ObjectBody(0)) << "step " << s;
      }
    }
  }
  EXPECT_TRUE(slept);
  EXPECT_GE(woke, 1) << "the falling box did not wake the one it landed on";
  // the far box never moved; the pair stands stacked on the floor
  EXPECT_TRUE(drop.asleep(0));
  EXPECT_NEAR(drop.ObjectBox(1).min().z(), 0.0, 2e-3);
  EXPECT_NEAR(drop.ObjectBox(2).min().z(), drop.ObjectBox(1).max().z(), 3e-3);
  // disabled, every object wakes with its contacts back
  std::vector<int> bits(drop.model()->geom_contype,
                        drop.model()->geom_contype + drop.model()->ngeom);
  drop.set_sleeping({});
  EXPECT_FALSE(drop.asleep(0));
  int differ = 0;
  for (int g = 0; g < drop.model()->ngeom; ++g)
    differ += drop.model()->geom_contype[g] != bits[static_cast<size_t>(g)];
  EXPECT_GT(differ, 0);  // the sleeping ones changed back
  for (int g = 0; g < drop.model()->ngeom; ++g) {
    if (drop.model()->geom_group[g] == kHullGeomGroup) {
      EXPECT_EQ(drop.model()->geom_contype[g], 1);
    }
  }
}

TEST_F(ExecutionSpeedupsTest, SleepingThatNeverSleepsChangesNothing) {
  HeapConfig config;
  config.num_objects = 8;
  HeapGenerator generator(testing::SmallObjectSet(), config);
  HeapSim a(generator.Generate(5, renderer_)), b(generator.Generate(5, renderer_));
  // thresholds no object can be under: the bookkeeping runs, nobody sleeps
  b.set_sleeping({true, 0.0, 0.0, 10});
  a.data()->qvel[a.model()->jnt_dofadr[a.model()->body_jntadr[a.ObjectBody(0)]]] = 0.3;
  b.data()->qvel[b.model()->jnt_dofadr[b.model()->body_jntadr[b.ObjectBody(0)]]] = 0.3;
  for (int s = 0; s < 100; ++s) a.Step(), b.Step();
  EXPECT_EQ(std::vector<mjtNum>(a.data()->qpos, a.data()->qpos + a.model()->nq),
            std::vector<mjtNum>(b.data()->qpos, b.data()->qpos + b.model()->nq));
}

TEST_F(ExecutionSpeedupsTest, SkippedApproachTouchesWhereTheFullApproachTouches) {
  HeapSim sim = Boxes({{0.10, 0.07, 0.04}}, {{0.0, 0.0, 0.021}});
  const SimSnapshot start = sim.Save();
  const Action a = Suction(sim, 0);
  ASSERT_TRUE(a.valid) << a.reason;
  const ActionOutcome full = Execute(sim, a, 0, Speedups(false, false));
  sim.Restore(start);
  const ActionOutcome fast = Execute(sim, a, 0, Speedups(true, false));
  ASSERT_TRUE(full.success) << full.reason;
  ASSERT_TRUE(fast.success) << fast.reason;
  EXPECT_EQ(full.phases.skipped, 0);
  // most of the 13 cm approach is free space; the simulated part starts within the margin
  EXPECT_GT(fast.phases.skipped, full.phases.approach / 2);
  EXPECT_LT(fast.phases.approach, full.phases.approach);
  // the cup touches at the same point of its path, give or take a step
  EXPECT_NEAR(fast.phases.skipped + fast.phases.approach, full.phases.approach, 1);
}

TEST_F(ExecutionSpeedupsTest, ApproachIsNotSkippedPastAnObstacleInThePath) {
  // a thin plate bridging two posts 4 cm above the target box, across the cup's path: the
  // cup must be simulated from before the plate, so it lands on the plate, as in full
  HeapSim sim = Boxes({{0.10, 0.07, 0.04}}, {{0.0, 0.0, 0.021}});
  const Action a = Suction(sim, 0);
  ASSERT_TRUE(a.valid) << a.reason;
  ASSERT_LT(std::abs(a.position.x()), 0.01) << "the plate would not cover the cup's path";
  ASSERT_LT(std::abs(a.position.y()), 0.03);
  HeapSim bridged =
      Boxes({{0.10, 0.07, 0.04}, {0.03, 0.03, 0.08}, {0.03, 0.03, 0.08}, {0.04, 0.16, 0.004}},
            {{0.0, 0.0, 0.021}, {0.0, 0.06, 0.041}, {0.0, -0.06, 0.041}, {0.0, 0.0, 0.0835}});
  ASSERT_GT(bridged.ObjectBox(3).min().z(), 0.075) << "the plate fell off its posts";
  const SimSnapshot start = bridged.Save();
  const ActionOutcome full = Execute(bridged, a, 0, Speedups(false, false));
  bridged.Restore(start);
  const ActionOutcome fast = Execute(bridged, a, 0, Speedups(true, false));
  EXPECT_FALSE(full.success);
  EXPECT_FALSE(fast.success);
  EXPECT_EQ(fast.reason, full.reason);
  EXPECT_GT(fast.phases.skipped, 0);
  EXPECT_NEAR(fast.phases.skipped + fast.phases.approach, full.phases.approach, 1);
}

TEST_F(ExecutionSpeedupsTest, HeldLiftDecidesAsTheFullLiftAndSimulatesLess) {
  // the lifted box beside a tall neighbour, 3 mm apart (closer than clear_gap) or 4 cm apart,
  // and one box further away
  for (const double neighbour_x : {0.058, 0.095}) {
    SCOPED_TRACE("neighbour at x = " + std::to_string(neighbour_x));
    HeapSim sim = Boxes({{0.06, 0.06, 0.03}, {0.05, 0.05, 0.09}, {0.05, 0.05, 0.05}},
                        {{0.0, 0.0, 0.016}, {neighbour_x, 0.0, 0.046}, {-0.15, 0.1, 0.026}});
    const SimSnapshot start = sim.Save();
    const Action a = Suction(sim, 0);
    ASSERT_TRUE(a.valid) << a.reason;
    const ActionOutcome full = Execute(sim, a, 0, Speedups(false, false));
    const Eigen::Vector3d neighbour = sim.ObjectPosition(1), far = sim.ObjectPosition(2);
    sim.Restore(start);
    const ActionOutcome fast = Execute(sim, a, 0, Speedups(false, true));
    ASSERT_TRUE(full.success) << full.reason;
    ASSERT_TRUE(fast.success) << fast.reason;
    EXPECT_EQ(fast.removed, full.removed);
    EXPECT_EQ(full.phases.held, 0);
    EXPECT_GT(fast.phases.held, 0);
    EXPECT_EQ(fast.phases.lift + fast.phases.held, full.phases.lift);
    // close, the heap is held only once the box has risen above the neighbour (9 cm: more
    // than 40 steps at the lift's peak speed); apart, almost at once
    if (neighbour_x < 0.06) {
      EXPECT_GT(fast.phases.lift, 40);
    } else {
      EXPECT_LT(fast.phases.lift, 20);
    }
    // the rest of the heap ends where it ended in full
    EXPECT_LT((sim.ObjectPosition(1) - neighbour).norm(), 1e-3);
    EXPECT_LT((sim.ObjectPosition(2) - far).norm(), 1e-3);
  }
}

}  // namespace
}  // namespace mechsearch
