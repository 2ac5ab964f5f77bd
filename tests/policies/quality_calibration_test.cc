// The planners' quality calibration: the map, its fit (pool adjacent violators), its JSON
// form's checks, and the planners applying it.
#include <cmath>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/base/random.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/policies/quality_calibration.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {
namespace {

TEST(QualityCalibration, NoKnotsIsTheIdentity) {
  const QualityCalibration c;
  EXPECT_TRUE(c.identity());
  for (double q : {0.0, 0.123, 0.5, 1.0}) EXPECT_EQ(c(q), q);
}

TEST(QualityCalibration, InterpolatesBetweenKnotsAndHoldsBeyondThem) {
  const QualityCalibration c{{0.2, 0.6}, {0.1, 0.9}};
  EXPECT_DOUBLE_EQ(c(0.0), 0.1);
  EXPECT_DOUBLE_EQ(c(0.2), 0.1);
  EXPECT_DOUBLE_EQ(c(0.4), 0.5);
  EXPECT_DOUBLE_EQ(c(0.6), 0.9);
  EXPECT_DOUBLE_EQ(c(1.0), 0.9);
  // one knot: a constant
  const QualityCalibration flat{{0.3}, {0.8}};
  EXPECT_DOUBLE_EQ(flat(0.0), 0.8);
  EXPECT_DOUBLE_EQ(flat(1.0), 0.8);
}

TEST(QualityCalibration, FitPoolsAdjacentViolators) {
  // held: 0.1 no, 0.2 yes, 0.3 no (pools with 0.2), 0.4-0.6 yes (equal rates pool)
  const std::vector<GraspOutcome> o = {{0.3, false}, {0.1, false}, {0.2, true},
                                       {0.5, true},  {0.4, true},  {0.6, true}};
  const QualityCalibration c = FitQualityCalibration(o, 1);
  ASSERT_EQ(c.quality.size(), 3u);
  EXPECT_DOUBLE_EQ(c.quality[0], 0.1);
  EXPECT_DOUBLE_EQ(c.success[0], 0.0);
  EXPECT_DOUBLE_EQ(c.quality[1], 0.25);
  EXPECT_DOUBLE_EQ(c.success[1], 0.5);
  EXPECT_DOUBLE_EQ(c.quality[2], 0.5);
  EXPECT_DOUBLE_EQ(c.success[2], 1.0);
}

TEST(QualityCalibration, EqualQualitiesShareAKnot) {
  const std::vector<GraspOutcome> o = {{0.5, true}, {0.5, false}, {0.5, true}, {0.9, true}};
  const QualityCalibration c = FitQualityCalibration(o, 1);
  ASSERT_EQ(c.quality.size(), 2u);
  EXPECT_DOUBLE_EQ(c.quality[0], 0.5);
  EXPECT_NEAR(c.success[0], 2.0 / 3.0, 1e-12);
}

TEST(QualityCalibration, TiedQualitiesArePooledBeforeAnythingElseInAnyOrder) {
  // 0.1: one of two held, 0.2: three of four; the isotonic fit is those two rates, whichever
  // order the tied grasps come in
  for (const std::vector<GraspOutcome>& o :
       {std::vector<GraspOutcome>{
            {0.1, true}, {0.1, false}, {0.2, false}, {0.2, true}, {0.2, true}, {0.2, true}},
        std::vector<GraspOutcome>{
            {0.2, true}, {0.2, true}, {0.2, true}, {0.2, false}, {0.1, false}, {0.1, true}}}) {
    const QualityCalibration c = FitQualityCalibration(o, 1);
    ASSERT_EQ(c.quality.size(), 2u);
    EXPECT_DOUBLE_EQ(c.quality[0], 0.1);
    EXPECT_DOUBLE_EQ(c.success[0], 0.5);
    EXPECT_DOUBLE_EQ(c.quality[1], 0.2);
    EXPECT_DOUBLE_EQ(c.success[1], 0.75);
  }
}

TEST(QualityCalibration, ASmallBlockJoinsTheNeighbourOfCloserRate) {
  // blocks 0.1-0.2 (0 of 4), 0.3 (1 of 2, too small), 0.4-0.5 (3 of 4): the middle rate 0.5
  // is closer to 0.75 than to 0, so it joins the upper block
  std::vector<GraspOutcome> o;
  for (double q : {0.1, 0.12, 0.15, 0.2}) o.push_back({q, false});
  o.push_back({0.3, true});
  o.push_back({0.31, false});
  for (double q : {0.4, 0.45, 0.48}) o.push_back({q, true});
  o.push_back({0.5, false});
  const QualityCalibration c = FitQualityCalibration(o, 3);
  ASSERT_EQ(c.quality.size(), 2u);
  EXPECT_DOUBLE_EQ(c.success[0], 0.0);
  EXPECT_NEAR(c.success[1], 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(c.quality[1], (0.3 + 0.31 + 0.4 + 0.45 + 0.48 + 0.5) / 6, 1e-12);
}

TEST(QualityCalibration, NotANumberPassesThrough) {
  const QualityCalibration c{{0.2, 0.6}, {0.1, 0.9}};
  EXPECT_TRUE(std::isnan(c(std::nan(""))));
}

TEST(QualityCalibration, FitRecoversAKnownSuccessCurveAndKeepsBlocksLarge) {
  // grasps that hold with probability q^2
  Rng rng(7);
  std::vector<GraspOutcome> o;
  for (int i = 0; i < 20000; ++i) {
    const double q = rng.Uniform(0.0, 1.0);
    o.push_back({q, rng.Uniform(0.0, 1.0) < q * q});
  }
  const QualityCalibration c = FitQualityCalibration(o, 200);
  EXPECT_LE(c.quality.size(), 100u);  // at least 200 grasps behind each knot
  for (size_t k = 1; k < c.quality.size(); ++k) {
    EXPECT_GT(c.quality[k], c.quality[k - 1]);
    EXPECT_GT(c.success[k], c.success[k - 1]);
  }
  for (double q : {0.2, 0.5, 0.8}) EXPECT_NEAR(c(q), q * q, 0.05) << q;
  // one block as large as the data: its overall rate, about 1/3
  const QualityCalibration one = FitQualityCalibration(o, 20000);
  ASSERT_EQ(one.quality.size(), 1u);
  EXPECT_NEAR(one.success[0], 1.0 / 3.0, 0.02);
}

TEST(QualityCalibration, FitRefusesWhatItCannotFit) {
  EXPECT_THROW(FitQualityCalibration({}, 10), std::invalid_argument);
  EXPECT_THROW(FitQualityCalibration({{std::nan(""), true}}, 10), std::invalid_argument);
  EXPECT_THROW(FitQualityCalibration({{0.5, true}}, 0), std::invalid_argument);
}

TEST(QualityCalibration, JsonRoundTripsAndRefusesKnotsThatAreNotAMonotoneMap) {
  const QualityCalibration c{{0.1, 0.4, 0.7}, {0.05, 0.3, 0.9}};
  const QualityCalibration back = nlohmann::json(c).get<QualityCalibration>();
  EXPECT_EQ(back.quality, c.quality);
  EXPECT_EQ(back.success, c.success);
  auto config_error = [](const char* text) {
    try {
      ConfigFromJson(nlohmann::json::parse(text));
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(config_error(R"({"trial": {"planner": {"suction_calibration":
                {"quality": [0.1, 0.2], "success": [0.5]}}}})"),
            "trial.planner.suction_calibration.success");
  EXPECT_EQ(config_error(R"({"trial": {"planner": {"jaw_calibration":
                {"quality": [0.2, 0.1], "success": [0.1, 0.5]}}}})"),
            "trial.planner.jaw_calibration.quality");
  EXPECT_EQ(config_error(R"({"trial": {"planner": {"jaw_calibration":
                {"quality": [0.1, 0.2], "success": [0.6, 0.5]}}}})"),
            "trial.planner.jaw_calibration.success");
  EXPECT_EQ(config_error(R"({"trial": {"planner": {"jaw_calibration":
                {"quality": [0.1], "success": [1.5]}}}})"),
            "trial.planner.jaw_calibration.success");
  // one list alone is refused, naming the missing one
  EXPECT_EQ(config_error(R"({"trial": {"planner": {"jaw_calibration": {"quality": [0.1]}}}})"),
            "trial.planner.jaw_calibration.success");
  // knots made in code are checked when a planner is made with them
  PlannerConfig bad;
  bad.suction_calibration = {{0.1, 0.2}, {0.5}};
  EXPECT_THROW(MakeSuctionPlanner({}, bad), ConfigError);
  bad = {};
  bad.jaw_calibration = {{0.2, 0.1}, {0.5, 0.6}};
  EXPECT_THROW(MakeParallelJawPlanner({}, bad), ConfigError);
  // empty lists: the planner's own quality
  const SimulationConfig off = ConfigFromJson(nlohmann::json::parse(
      R"({"trial": {"planner": {"suction_calibration": {"quality": [], "success": []}}}})"));
  EXPECT_TRUE(off.trial.planner.suction_calibration.identity());
}

class CalibratedPlannerTest : public testing::MujocoTest {
 protected:
  Renderer renderer_;
};

TEST_F(CalibratedPlannerTest, PlannersReportTheCalibratedQualityOfTheSameGrasp) {
  HeapSim sim(SceneFromPoses(
      {testing::BoxObject("box", {0.10, 0.07, 0.04}, 400), testing::LyingCylinder(0.018, 0.12)},
      {{-0.08, 0.0, 0.021}, {0.08, 0.02, 0.0185}},
      {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()}));
  sim.Settle(1.0);
  const Observation obs = OracleObservation(sim, renderer_);
  PlannerConfig own;
  own.suction_calibration = {};
  own.jaw_calibration = {};
  PlannerConfig calibrated = own;
  calibrated.suction_calibration = {{0.0, 1.0}, {0.0, 0.5}};  // halves it
  calibrated.jaw_calibration = {{0.5}, {0.9}};                // a constant
  const ToolSpec tools;
  for (int label : {1, 2}) {
    const Action s0 = MakeSuctionPlanner(tools, own)->Plan(obs, obs.Mask(label), 5);
    const Action s1 = MakeSuctionPlanner(tools, calibrated)->Plan(obs, obs.Mask(label), 5);
    ASSERT_EQ(s0.valid, s1.valid);
    // the box's top seals
    if (label == 1) {
      ASSERT_TRUE(s0.valid) << s0.reason;
    }
    if (s0.valid) {
      EXPECT_EQ(s1.position, s0.position);
      EXPECT_DOUBLE_EQ(s1.quality, 0.5 * s0.quality);
    }
  }
  const Action j0 = MakeParallelJawPlanner(tools, own)->Plan(obs, obs.Mask(2), 3);
  const Action j1 = MakeParallelJawPlanner(tools, calibrated)->Plan(obs, obs.Mask(2), 3);
  ASSERT_TRUE(j0.valid) << j0.reason;
  EXPECT_EQ(j1.position, j0.position);
  EXPECT_DOUBLE_EQ(j1.quality, 0.9);
}

}  // namespace
}  // namespace mechsearch
