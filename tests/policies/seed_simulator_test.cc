// The seed's simulator as a mode: the full-state planners on the grasp tables, the trial's
// rollouts, and the mode's configuration.
#include "mechsearch/policies/seed_simulator.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/sim/heap.h"

namespace mechsearch {
namespace {

class SeedSimulatorTest : public testing::MujocoTest {
 protected:
  // an object set on disk holding `models` (the tables are looked up by name)
  static ObjectSet SetOf(const std::vector<ObjectModel>& models, const std::string& name) {
    const std::filesystem::path dir = testing::TempDir(name);
    std::vector<ObjectSummary> summaries;
    for (const ObjectModel& m : models) {
      SaveObject(dir, m);
      summaries.push_back(Summarize(m));
    }
    WriteIndex(dir, summaries);
    return ObjectSet::Open(dir);
  }
  static HeapSim Scene(std::vector<ObjectModel> models, std::vector<Eigen::Vector3d> at,
                       std::vector<Eigen::Quaterniond> orientation, int target) {
    HeapScene scene = SceneFromPoses(std::move(models), at, orientation);
    scene.heap.target = target;
    HeapSim sim(std::move(scene));
    sim.Settle(1.0);
    return sim;
  }
  static Observation Observe(HeapSim& sim, Renderer& renderer) {
    Observation obs = OracleObservation(sim, renderer);
    obs.state = &sim;
    return obs;
  }
  static double DegreesFromDown(const Eigen::Vector3d& v) {
    return std::acos(std::clamp(-v.normalized().z(), -1.0, 1.0)) * 180 / std::numbers::pi;
  }
  Renderer renderer_;
};

TEST_F(SeedSimulatorTest, PlannersReturnTheBestReachableTableGraspInTheWorld) {
  const ObjectModel box = testing::BoxObject("seedbox", {0.045, 0.035, 0.03});
  const ObjectSet set = SetOf({box}, "seed_planner_set");
  const GraspTableStore tables(set, SeedGraspOptions({}, ToolSpec{}));
  const GraspTable& table = tables.Get("seedbox");
  ASSERT_FALSE(table.suction.empty());
  ASSERT_FALSE(table.jaw.empty());
  // turned 40 degrees about z, in the middle of the bin
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  HeapSim sim = Scene({box}, {{0.0, 0.0, 0.016}}, {turn}, 0);
  const Observation obs = Observe(sim, renderer_);
  const PlannerConfig config;
  for (Primitive p : {Primitive::kSuction, Primitive::kParallelJaw}) {
    SCOPED_TRACE(PrimitiveName(p));
    const auto planner = p == Primitive::kSuction ? MakeFullStateSuctionPlanner(tables, config, {})
                                                  : MakeFullStateJawPlanner(tables, config, {});
    const Action a = planner->Plan(obs, obs.Mask(1), 0);
    ASSERT_TRUE(a.valid) << a.reason;
    // within the approach limit, clear, and no better grasp of the table was both
    const Eigen::Vector3d approach = p == Primitive::kSuction ? a.direction : a.approach;
    EXPECT_LE(DegreesFromDown(approach), config.max_approach_angle + 1e-9);
    EXPECT_EQ(ApproachCollision(sim, a, 0), "");
    const double best =
        p == Primitive::kSuction ? table.suction.front().quality : table.jaw.front().quality;
    EXPECT_LE(a.quality, best);
    EXPECT_GT(a.quality, 0.5) << "a small box has good grasps from above";
    // the grasp lies on the box as it stands: within its box in the world
    Eigen::AlignedBox3d around = sim.ObjectBox(0);
    around.extend(around.min() - Eigen::Vector3d::Constant(0.002));
    around.extend(around.max() + Eigen::Vector3d::Constant(0.002));
    EXPECT_TRUE(around.contains(a.position)) << a.position.transpose();
    // the picture's pixel is where the point shows
    EXPECT_GE(a.pixel_u, 0);
    EXPECT_GE(a.pixel_v, 0);
    // a pure function of the state
    const Action again = planner->Plan(obs, obs.Mask(1), 99);
    EXPECT_EQ(again.position, a.position);
    EXPECT_EQ(again.quality, a.quality);
  }
}

TEST_F(SeedSimulatorTest, AnObjectCoveredByAnotherHasNoClearGrasp) {
  // a small box under a wide slab resting on two pillars: every approach from above meets
  // the slab
  const ObjectModel small = testing::BoxObject("seedsmall", {0.03, 0.03, 0.03});
  const ObjectModel pillar = testing::BoxObject("seedpillar", {0.03, 0.16, 0.06});
  const ObjectModel slab = testing::BoxObject("seedslab", {0.24, 0.2, 0.01});
  const ObjectSet set = SetOf({small, pillar, slab}, "seed_covered_set");
  const GraspTableStore tables(set, SeedGraspOptions({}, ToolSpec{}));
  HeapSim sim = Scene({small, pillar, pillar, slab},
                      {{0, 0, 0.016}, {-0.09, 0, 0.031}, {0.09, 0, 0.031}, {0, 0, 0.067}},
                      std::vector<Eigen::Quaterniond>(4, Eigen::Quaterniond::Identity()), 0);
  Observation obs = Observe(sim, renderer_);
  // the covered box shows no pixel; plan on a mask of it anyway (labels are the oracle's)
  cv::Mat mask = cv::Mat::zeros(obs.labels.size(), CV_8U);
  obs.labels = obs.labels.clone();
  obs.labels.at<uint16_t>(obs.labels.rows / 2, obs.labels.cols / 2) = 1;
  mask.at<unsigned char>(obs.labels.rows / 2, obs.labels.cols / 2) = 255;
  for (Primitive p : {Primitive::kSuction, Primitive::kParallelJaw}) {
    const auto planner = p == Primitive::kSuction ? MakeFullStateSuctionPlanner(tables, {}, {})
                                                  : MakeFullStateJawPlanner(tables, {}, {});
    const Action a = planner->Plan(obs, mask, 0);
    EXPECT_FALSE(a.valid);
    EXPECT_NE(a.reason.find("collides on approach"), std::string::npos) << a.reason;
  }
}

TEST_F(SeedSimulatorTest, PlannersNeedTheStateAndTrialPlannersNeedTheTables) {
  const ObjectSet set = SetOf({testing::BoxObject("seedlone", {0.04, 0.04, 0.04})}, "seed_need");
  const GraspTableStore tables(set, SeedGraspOptions({}, ToolSpec{}));
  HeapSim sim = Scene({testing::BoxObject("seedlone", {0.04, 0.04, 0.04})}, {{0, 0, 0.021}},
                      {Eigen::Quaterniond::Identity()}, 0);
  Observation obs = OracleObservation(sim, renderer_);
  EXPECT_THROW(MakeFullStateSuctionPlanner(tables, {}, {})->Plan(obs, obs.Mask(1), 0),
               std::invalid_argument);
  TrialConfig seed;
  seed.simulator = SimulatorMode::kSeed;
  EXPECT_THROW(MakeTrialPlanners({}, seed, nullptr), std::invalid_argument);
  EXPECT_THROW(tables.Get("not-in-the-set"), std::invalid_argument);
  // a mass cap is the physical mode's: the tables were computed at the set's masses
  HeapConfig capped;
  capped.max_object_mass = 0.5;
  EXPECT_THROW(MakeTrialPlanners(capped, seed, &tables), std::invalid_argument);
  EXPECT_NO_THROW(MakeTrialPlanners(capped, TrialConfig{}, nullptr));
  EXPECT_NO_THROW(MakeTrialPlanners(HeapConfig{}, seed, &tables));
}

TEST_F(SeedSimulatorTest, ATrialInTheSeedsSimulatorLiftsTheTargetOutByARollout) {
  const ObjectModel target = testing::BoxObject("seedtarget", {0.05, 0.04, 0.03});
  const ObjectModel other = testing::BoxObject("seedother", {0.08, 0.06, 0.04});
  const ObjectSet set = SetOf({target, other}, "seed_trial_set");
  TrialConfig config;
  config.simulator = SimulatorMode::kSeed;
  const GraspTableStore tables(set, SeedGraspOptions(config.seed_simulator, ToolSpec{}));
  const OwnedPlanners planners = MakeTrialPlanners(HeapConfig{}, config, &tables);
  HeapSim sim = Scene({target, other}, {{0.05, 0, 0.016}, {-0.1, 0, 0.021}},
                      std::vector<Eigen::Quaterniond>(2, Eigen::Quaterniond::Identity()), 0);
  const TrialRecord t =
      RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"), planners.view(), config, 1);
  EXPECT_EQ(t.end, TrialEnd::kSuccess) << t.reason;
  ASSERT_EQ(t.num_actions(), 1);
  const ActionRecord& a = t.actions[0];
  EXPECT_TRUE(a.on_target);
  EXPECT_GE(a.quality, config.seed_simulator.rollout.quality_threshold);
  // a rollout: lifted by the force (no approach, no grip), then the heap settles
  EXPECT_GT(a.phases.lift, 0);
  EXPECT_EQ(a.phases.approach, 0);
  EXPECT_EQ(a.phases.grip, 0);
  ASSERT_EQ(a.removed, std::vector<int>{0});
  EXPECT_EQ(a.removal[0], "grasped");
  EXPECT_TRUE(sim.InBin(1));
}

TEST(SeedSimulatorConfig, TheModeAndItsParametersRoundTripAndBadValuesAreNamed) {
  SimulationConfig c;
  c.trial.simulator = SimulatorMode::kSeed;
  c.trial.seed_simulator.rollout.quality_threshold = 0.4;
  c.trial.seed_simulator.rollout.execution_samples = 10;
  c.trial.seed_simulator.grasps.cup.bending_stiffness = 2.0;
  const nlohmann::json j = c;
  EXPECT_EQ(j.at("trial").at("simulator"), "seed");
  const SimulationConfig back = ConfigFromJson(j);
  EXPECT_EQ(back.trial.simulator, SimulatorMode::kSeed);
  EXPECT_EQ(back.trial.seed_simulator.rollout.quality_threshold, 0.4);
  EXPECT_EQ(back.trial.seed_simulator.rollout.execution_samples, 10);
  EXPECT_EQ(back.trial.seed_simulator.grasps.cup.bending_stiffness, 2.0);
  EXPECT_EQ(nlohmann::json(back), j);
  // the default is the physical simulator
  EXPECT_EQ(SimulationConfig{}.trial.simulator, SimulatorMode::kPhysical);
  for (const auto& [bad, key] :
       {std::pair{R"({"trial": {"simulator": "bullet"}})", "trial.simulator"},
        std::pair{R"({"trial": {"seed_simulator": {"rollout": {"quality_threshold": 2}}}})",
                  "trial.seed_simulator.rollout.quality_threshold"},
        std::pair{R"({"trial": {"seed_simulator": {"rollout": {"execution_samples": -1}}}})",
                  "trial.seed_simulator.rollout.execution_samples"},
        std::pair{R"({"trial": {"seed_simulator": {"grasps": {"jaw": {"opening": 0.1}}}}})",
                  "trial.seed_simulator.grasps.jaw.opening"}}) {
    try {
      ConfigFromJson(nlohmann::json::parse(bad));
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  // the tables take the opening and the cup from the tools
  ToolSpec tools;
  tools.jaw_opening = 0.07;
  tools.cup_radius = 0.01;
  const GraspTableOptions o = SeedGraspOptions({}, tools);
  EXPECT_EQ(o.jaw.opening, 0.07);
  EXPECT_EQ(o.cup.radius, 0.01);
}

}  // namespace
}  // namespace mechsearch
