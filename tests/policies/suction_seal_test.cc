// The physical mode's suction seal on singulated objects with known answers: a compliant
// bellows cup whose vacuum, bending and friction limits decide, and the robot's pose error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/sim/executor.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

using testing::BoxObject;

class SuctionSealTest : public testing::MujocoTest {
 protected:
  // settled boxes at the given centres
  static HeapSim Scene(std::vector<ObjectModel> models, std::vector<Eigen::Vector3d> at) {
    std::vector<Eigen::Quaterniond> q(models.size(), Eigen::Quaterniond::Identity());
    HeapSim sim(SceneFromPoses(std::move(models), at, q));
    sim.Settle(1.0);
    return sim;
  }
  // a straight-down suction on the top face of object `k` at (x, y)
  static Action Down(const HeapSim& sim, int k, double x, double y) {
    Action a;
    a.primitive = Primitive::kSuction;
    a.valid = true;
    a.quality = 1.0;
    a.position = {x, y, sim.ObjectBox(k).max().z()};
    a.direction = {0, 0, -1};
    return a;
  }
  static double Weight(const HeapSim& sim, int k) {
    return sim.model()->body_mass[sim.ObjectBody(k)] * 9.81;
  }
};

TEST_F(SuctionSealTest, TheVacuumForceIsThePressureOverTheCupsArea) {
  ExecutionConfig c;
  // 60 kPa over a 15 mm cup: about 10.6 N
  EXPECT_NEAR(SuctionVacuumForce(c, 0.0075), 60000.0 * M_PI * 0.0075 * 0.0075, 1e-9);
  EXPECT_NEAR(SuctionVacuumForce(c, 0.0075), 10.60, 0.01);
  c.suction_force = 25.0;  // an explicit force wins
  EXPECT_DOUBLE_EQ(SuctionVacuumForce(c, 0.0075), 25.0);
}

TEST_F(SuctionSealTest, ACupOnABoxsCentreLiftsItLevel) {
  HeapSim sim = Scene({BoxObject("box", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}});
  const ActionOutcome out = Execute(sim, Down(sim, 0, 0.0, 0.0), 0);
  ASSERT_TRUE(out.success) << out.reason;
  ASSERT_TRUE(out.seal.measured);
  EXPECT_EQ(out.seal.limit, SealLimit::kNone);
  // the seal carries the box's weight (and the lift's acceleration), level
  EXPECT_GT(out.seal.pull, 0.8 * Weight(sim, 0));
  EXPECT_LT(out.seal.pull, 1.6 * Weight(sim, 0));
  EXPECT_LT(out.seal.tilt, 0.05);
  EXPECT_LT(out.seal.lever, 0.005);
  EXPECT_LT(out.seal.utilisation, 0.5);
}

TEST_F(SuctionSealTest, OffTheCentreTheBoxTiltsAndStillLifts) {
  // a long light bar sealed 5 cm from its centre: gravity's moment (0.04 N m) is within the
  // bending limit (0.083 N m); the bellows gives and the bar hangs tilted
  HeapSim sim = Scene({BoxObject("bar", {0.16, 0.04, 0.03}, 400)}, {{0.0, 0.0, 0.016}});
  const ActionOutcome out = Execute(sim, Down(sim, 0, 0.05, 0.0), 0);
  ASSERT_TRUE(out.success) << out.reason;
  EXPECT_GT(out.seal.lever, 0.03);
  EXPECT_GT(out.seal.tilt, 0.05) << "a bellows lets the bar tilt";
  // within the limit the spring's tilt stays under the tilt at which it reaches the limit
  EXPECT_LT(out.seal.tilt, ExecutionConfig{}.bellows_tilt);
  EXPECT_EQ(out.seal.limit, SealLimit::kNone);
}

TEST_F(SuctionSealTest, WithoutObjectDampingTheBarStillHangsWithinTheLimit) {
  // the objects' own damping off (heap.physics.object_damping 0): the seal still carries the
  // bar of the tilt test, tilted and within its limits (the seal keeps the damping on the
  // object at least stiffness x dt, the bound a one-step-behind spring needs; over one lift
  // this bar stays put even without that floor, so this checks the contract, not the floor)
  HeapConfig undamped;
  undamped.physics.object_damping = 0.0;
  std::vector<Eigen::Quaterniond> q(1, Eigen::Quaterniond::Identity());
  HeapSim sim(SceneFromPoses({BoxObject("bar", {0.16, 0.04, 0.03}, 400)}, {{0.0, 0.0, 0.016}}, q,
                             undamped));
  sim.Settle(1.0);
  const ActionOutcome out = Execute(sim, Down(sim, 0, 0.05, 0.0), 0);
  ASSERT_TRUE(out.success) << out.reason;
  EXPECT_GT(out.seal.tilt, 0.05);
  EXPECT_LT(out.seal.tilt, ExecutionConfig{}.bellows_tilt);
  EXPECT_EQ(out.seal.limit, SealLimit::kNone);
}

TEST_F(SuctionSealTest, AMomentBeyondTheBendingLimitBreaksTheSeal) {
  // a heavy bar (0.6 kg, under the vacuum force) sealed 7 cm off its centre: 0.4 N m
  HeapSim sim = Scene({BoxObject("bar", {0.18, 0.04, 0.03}, 2800)}, {{0.0, 0.0, 0.016}});
  ASSERT_LT(Weight(sim, 0), SuctionVacuumForce(ExecutionConfig{}, 0.0075));
  const ActionOutcome out = Execute(sim, Down(sim, 0, 0.07, 0.0), 0);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.seal.limit, SealLimit::kBending) << out.reason;
  // it broke while hanging from the cup, not at the seal's onset
  EXPECT_GT(out.seal.lift_height, 0.002);
  EXPECT_GT(out.seal.tilt, 0.8 * ExecutionConfig{}.bellows_tilt);
}

TEST_F(SuctionSealTest, TheSealLeavesNothingSwitchedOnAfterAHoldOrABreak) {
  // held (the swing of the lift peaks at about 0.7 of the bending limit; at 400 kg/m^3 it
  // reaches 1.02 on MuJoCo 4.2, 0.051 N m static), then broken on bending
  for (const double density : {300.0, 2800.0}) {
    HeapSim sim = Scene({BoxObject("bar", {0.18, 0.04, 0.03}, density)}, {{0.0, 0.0, 0.016}});
    const ToolIndex& t = sim.tools();
    const int contype = sim.model()->geom_contype[t.cup_geom];
    const ActionOutcome out = Execute(sim, Down(sim, 0, 0.07, 0.0), 0);
    ASSERT_TRUE(out.seal.measured) << out.reason;
    EXPECT_EQ(out.seal.limit == SealLimit::kNone, density < 1000) << out.reason;
    for (int e = 0; e < sim.model()->neq; ++e) {
      if (sim.data()->eq_active[e]) {
        EXPECT_STRNE(mj_id2name(sim.model(), mjOBJ_EQUALITY, e), "seal_0");
      }
    }
    EXPECT_EQ(sim.model()->geom_contype[t.cup_geom], contype);
    const mjtNum* f = sim.data()->xfrc_applied + 6 * sim.ObjectBody(0);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(f[i], 0.0) << "density " << density;
  }
}

TEST_F(SuctionSealTest, AnObjectHeavierThanTheVacuumCanHoldStays) {
  // 1.4 kg: 13.7 N against 10.6 N
  HeapSim sim = Scene({BoxObject("heavy", {0.10, 0.07, 0.04}, 5000)}, {{0.0, 0.0, 0.021}});
  const ActionOutcome out = Execute(sim, Down(sim, 0, 0.0, 0.0), 0);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.seal.limit, SealLimit::kVacuum) << out.reason;
  EXPECT_LT(sim.ObjectPosition(0).z(), 0.05) << "the box stayed in the bin";
}

TEST_F(SuctionSealTest, AnObjectPinnedUnderAHeavyBoxIsNotLifted) {
  // a light box whose far half lies under a 2.6 kg steel plate; the cup seals on its free half
  HeapSim sim =
      Scene({BoxObject("small", {0.08, 0.06, 0.03}), BoxObject("plate", {0.16, 0.14, 0.015}, 7800)},
            {{0.0, 0.0, 0.016}, {-0.09, 0.0, 0.04}});
  const ActionOutcome out = Execute(sim, Down(sim, 0, 0.025, 0.0), 0);
  ASSERT_TRUE(out.seal.measured) << out.reason;
  EXPECT_FALSE(out.success);
  EXPECT_NE(out.seal.limit, SealLimit::kNone);
  // held down by the plate: the pull beyond the box's own weight
  EXPECT_GT(out.seal.pull, 2.0 * Weight(sim, 0));
  EXPECT_GE(out.seal.neighbours, 1);
  EXPECT_GT(out.seal.neighbour_force, 1.0);
}

TEST_F(SuctionSealTest, TheFormerRigidWeldIsKeptBehindItsSwitch) {
  ExecutionConfig rigid;
  rigid.compliant_seal = false;
  rigid.suction_force = 12.0;
  // a box lifted at its centre comes up level
  HeapSim box = Scene({BoxObject("box", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}});
  const ActionOutcome level = Execute(box, Down(box, 0, 0.0, 0.0), 0, rigid);
  ASSERT_TRUE(level.success) << level.reason;
  EXPECT_LT(level.seal.tilt, 0.03);
  // the weld's defect that the diagnosis found: the bar of the tilt test breaks the weld
  // before it rises, pressed down by its own floor contact rebounding from the cup's push
  // (the weld holds it; the moment of that push about the centre of mass passes F x r)
  HeapSim bar = Scene({BoxObject("bar", {0.16, 0.04, 0.03}, 400)}, {{0.0, 0.0, 0.016}});
  const ActionOutcome out = Execute(bar, Down(bar, 0, 0.05, 0.0), 0, rigid);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.seal.limit, SealLimit::kBending) << out.reason;
  EXPECT_LT(out.seal.lift_height, 0.002);
  EXPECT_LT(out.seal.pull, 0.0) << "the seal pressed, not pulled";
}

TEST(PoseErrorTest, PerturbsGraspsByTheGivenErrorsAndIsAPureFunctionOfItsSeed) {
  Action a;
  a.valid = true;
  a.primitive = Primitive::kSuction;
  a.position = {0.1, -0.05, 0.03};
  a.direction = {0, 0, -1};
  const PoseError e{0.005, 0.1};
  // the same seed, the same action; no error, no change; pushes are executed as planned
  const Action p1 = PerturbAction(a, e, 7), p2 = PerturbAction(a, e, 7);
  EXPECT_EQ(p1.position, p2.position);
  EXPECT_EQ(p1.direction, p2.direction);
  EXPECT_NE(PerturbAction(a, e, 8).position, p1.position);
  EXPECT_EQ(PerturbAction(a, {}, 7).position, a.position);
  Action push = a;
  push.primitive = Primitive::kPush;
  EXPECT_EQ(PerturbAction(push, e, 7).position, a.position);
  // over many seeds: the point's error per axis and the approach's angle have the given sigmas
  double sx = 0, sa = 0;
  const int n = 4000;
  for (int s = 0; s < n; ++s) {
    const Action p = PerturbAction(a, e, static_cast<uint64_t>(s));
    sx += std::pow(p.position.x() - a.position.x(), 2);
    sa += std::pow(std::acos(std::clamp(p.direction.dot(a.direction), -1.0, 1.0)), 2);
    EXPECT_NEAR(p.direction.norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(std::sqrt(sx / n), 0.005, 0.0003);
  EXPECT_NEAR(std::sqrt(sa / n), 0.1, 0.006);
  // the jaw turns about the vertical: its axis stays in the table plane
  Action jaw = a;
  jaw.primitive = Primitive::kParallelJaw;
  jaw.direction = {1, 0, 0};
  double yaw = 0;
  for (int s = 0; s < n; ++s) {
    const Action pj = PerturbAction(jaw, e, static_cast<uint64_t>(s));
    EXPECT_NEAR(pj.direction.z(), 0.0, 1e-12);
    EXPECT_NEAR(pj.approach.z(), -1.0, 1e-12);
    yaw += std::pow(std::atan2(pj.direction.y(), pj.direction.x()), 2);
  }
  EXPECT_NEAR(std::sqrt(yaw / n), 0.1, 0.006);
}

}  // namespace
}  // namespace mechsearch
