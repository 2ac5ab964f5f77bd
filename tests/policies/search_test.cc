// Search policies: priority orders and thresholds on hand-made observations, every
// termination rule of a trial.
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "../support/test_objects.h"
#include "mechsearch/base/io.h"
#include "mechsearch/perception/target_views.h"
#include "mechsearch/policies/oracle.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/policies/search_trial.h"

namespace mechsearch {
namespace {

// an observation of rectangles: label k covers areas[k-1] pixels
Observation Rectangles(const std::vector<int>& widths, int target_label) {
  Observation obs;
  obs.labels = cv::Mat(384, 512, CV_16UC1, cv::Scalar(0));
  int x = 0;
  for (size_t k = 0; k < widths.size(); ++k) {
    obs.labels(cv::Rect(x, 0, widths[k], 20)) = static_cast<int>(k + 1);
    x += widths[k] + 2;
  }
  obs.depth = cv::Mat(384, 512, CV_32FC1, cv::Scalar(0.8));
  obs.target_label = target_label;
  return obs;
}

// a planner that returns fixed qualities per label (absent: no action)
class FakePlanner final : public ActionPlanner {
 public:
  FakePlanner(Primitive p, std::map<int, double> quality, Action proto = {})
      : p_(p), quality_(std::move(quality)), proto_(proto) {}
  Primitive primitive() const override { return p_; }
  Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t) const override {
    std::vector<cv::Point> pts;
    cv::findNonZero(mask, pts);
    Action a = proto_;
    a.primitive = p_;
    const int label = pts.empty() ? 0 : obs.labels.at<uint16_t>(pts[0]);
    const auto it = quality_.find(label);
    a.valid = it != quality_.end();
    a.quality = a.valid ? it->second : 0.0;
    if (!a.valid) a.reason = "fake: none";
    return a;
  }

 private:
  Primitive p_;
  std::map<int, double> quality_;
  Action proto_;
};

// the seed's three planners in the built-in registry's order and roles
PlannerSet SeedPlanners(const ActionPlanner* suction, const ActionPlanner* jaw,
                        const ActionPlanner* push) {
  return {{{suction, SelectionRole::kGrasp},
           {jaw, SelectionRole::kGrasp},
           {push, SelectionRole::kReposition}}};
}

TEST(SearchPolicy, RegistryHasTheFiveSeedPoliciesAndRejectsUnknownNames) {
  const std::vector<std::string> seed = ExpandPolicyNames({"seed"});
  EXPECT_EQ(seed, (std::vector<std::string>{"random", "preempted-random", "preempted-random-push",
                                            "largest-first", "largest-first-push"}));
  EXPECT_EQ(ExpandPolicyNames({"largest-first", "seed", "random"}).size(), 5u);  // no duplicates
  // all: the seed's five, then mechsearch's own
  const std::vector<std::string> all = ExpandPolicyNames({"all"});
  ASSERT_EQ(all.size(), 9u);
  EXPECT_EQ(std::vector<std::string>(all.begin(), all.begin() + 5), seed);
  EXPECT_EQ(all[5], "largest-first-memory");
  try {
    MakeSearchPolicy("largest-last");
    FAIL() << "no error for an unknown policy";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("largest-last"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("largest-first-push"),
              std::string::npos);  // lists the known ones
  }
  EXPECT_FALSE(MakeSearchPolicy("largest-first")->pushes());
  EXPECT_TRUE(MakeSearchPolicy("preempted-random-push")->pushes());
}

// a world point that the observation's camera sees at pixel (u, v)
Eigen::Vector3d PointAt(const Observation& obs, double u, double v) {
  return obs.camera.world_from_camera * obs.camera.Deproject(u, v, 0.8);
}

// a past action at pixel (u, v) of obs
PastAction Past(const Observation& obs, Primitive p, double u, double v, bool success) {
  return {p, obs.labels.at<uint16_t>(static_cast<int>(v), static_cast<int>(u)), PointAt(obs, u, v),
          success};
}

TEST(LargestFirstMemory, WithoutHistoryItIsLargestFirst) {
  Rng rng(1);
  const Observation obs = Rectangles({30, 50, 10, 40}, 0);
  EXPECT_EQ(MakeSearchPolicy("largest-first-memory")->Prioritize(obs, rng),
            MakeSearchPolicy("largest-first")->Prioritize(obs, rng));
  EXPECT_FALSE(MakeSearchPolicy("largest-first-memory")->pushes());
  EXPECT_TRUE(MakeSearchPolicy("largest-first-memory-push")->pushes());
}

TEST(LargestFirstMemory, AFailedGraspIsNotRepeatedAtOnce) {
  // labels 1..4 of widths 30, 50, 10, 40 at x = 0, 32, 84, 96; Largest-First: 2, 4, 1, 3
  Observation obs = Rectangles({30, 50, 10, 40}, 0);
  Rng rng(1);
  const auto policy = MakeSearchPolicy("largest-first-memory");
  obs.history = {Past(obs, Primitive::kSuction, 50, 10, false)};  // on label 2
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{4, 1, 3, 2}));
  // two failures on 2, one on 4: 4 before 2, both after the others
  obs.history.push_back(Past(obs, Primitive::kParallelJaw, 100, 5, false));
  obs.history.push_back(Past(obs, Primitive::kSuction, 40, 15, false));
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{1, 3, 4, 2}));
  // a failed push is no grasp failure
  obs.history = {Past(obs, Primitive::kPush, 50, 10, false)};
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{2, 4, 1, 3}));
}

TEST(LargestFirstMemory, ASuccessClearsTheMemoryAndTheFailedTargetWaitsToo) {
  Observation obs = Rectangles({30, 50, 10, 40}, 3);  // label 3 is the target
  Rng rng(1);
  const auto policy = MakeSearchPolicy("largest-first-memory");
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{3, 2, 4, 1}));
  // the target's grasp failed: the others first, the target next
  obs.history = {Past(obs, Primitive::kSuction, 88, 10, false)};
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{2, 4, 1, 3}));
  // then an object came out: the scene changed, nothing is held against anyone
  obs.history.push_back(Past(obs, Primitive::kSuction, 10, 10, true));
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{3, 2, 4, 1}));
  // a failure that now falls on no object counts for none
  obs.history = {{Primitive::kSuction, 2, PointAt(obs, 300, 300), false}};
  EXPECT_EQ(policy->Prioritize(obs, rng), (std::vector<int>{3, 2, 4, 1}));
}

// a policy of a program's own: the visible labels, highest first
class HighestLabelFirst final : public SearchPolicy {
 public:
  bool pushes() const override { return true; }
  std::vector<int> Prioritize(const Observation& obs, Rng& /*rng*/) const override {
    const std::vector<int> area = obs.LabelAreas();
    std::vector<int> labels;
    for (size_t l = area.size(); l-- > 1;) {
      if (area[l]) labels.push_back(static_cast<int>(l));
    }
    return labels;
  }
};

SearchPolicyEntry HighestLabelFirstEntry() {
  return {"highest-label", "Highest Label", [] { return std::make_unique<HighestLabelFirst>(); }};
}

// the names of a registry's entries, in order
std::vector<std::string> NamesOf(const PolicyRegistry& registry) {
  std::vector<std::string> names;
  for (const SearchPolicyEntry& e : registry.entries()) names.push_back(e.name);
  return names;
}

TEST(PolicyRegistry, BuiltinHasTheFiveSeedPoliciesInTheSeedsOrderThenItsOwn) {
  const PolicyRegistry builtin = PolicyRegistry::Builtin();
  EXPECT_EQ(NamesOf(builtin),
            (std::vector<std::string>{"random", "preempted-random", "preempted-random-push",
                                      "largest-first", "largest-first-push", "largest-first-memory",
                                      "largest-first-memory-push", "occluders-first",
                                      "occluders-first-push"}));
  for (size_t i = 0; i < builtin.entries().size(); ++i)
    EXPECT_EQ(builtin.entries()[i].seed, i < 5) << builtin.entries()[i].name;
  EXPECT_EQ(builtin.Find("largest-first-push").title, "Largest-First + Pushing");
  EXPECT_TRUE(builtin.Make("preempted-random-push")->pushes());
  // the free functions are the built-in registry
  ASSERT_EQ(SearchPolicies().size(), builtin.entries().size());
  for (size_t i = 0; i < SearchPolicies().size(); ++i) {
    EXPECT_EQ(SearchPolicies()[i].name, builtin.entries()[i].name);
    EXPECT_EQ(SearchPolicies()[i].title, builtin.entries()[i].title);
  }
}

TEST(PolicyRegistry, AddAppendsAPolicyThatFindMakeAndExpandSeeAndLeavesBuiltinAlone) {
  PolicyRegistry registry = PolicyRegistry::Builtin();
  registry.Add(HighestLabelFirstEntry());
  ASSERT_EQ(registry.entries().size(), 10u);
  EXPECT_EQ(registry.entries().back().name, "highest-label");
  EXPECT_EQ(registry.Find("highest-label").title, "Highest Label");
  const std::unique_ptr<SearchPolicy> policy = registry.Make("highest-label");
  Rng rng(1);
  EXPECT_EQ(policy->Prioritize(Rectangles({30, 10, 20}, 2), rng), (std::vector<int>{3, 2, 1}));
  EXPECT_EQ(registry.Expand({"highest-label", "random"}),
            (std::vector<std::string>{"highest-label", "random"}));
  EXPECT_EQ(registry.Expand({"all"}).back(), "highest-label");
  EXPECT_EQ(registry.Expand({"all"}).size(), 10u);
  EXPECT_EQ(registry.Expand({"seed"}).size(), 5u);  // not one of the seed's
  // other registries, the built-in one included, do not see it
  EXPECT_EQ(PolicyRegistry::Builtin().entries().size(), 9u);
  EXPECT_EQ(ExpandPolicyNames({"all"}).size(), 9u);
  EXPECT_THROW(FindSearchPolicy("highest-label"), std::invalid_argument);
  EXPECT_TRUE(PolicyRegistry().entries().empty());
}

TEST(PolicyRegistry, AddRefusesATakenEmptyOrReservedNameAndAMissingFactory) {
  PolicyRegistry registry = PolicyRegistry::Builtin();
  registry.Add(HighestLabelFirstEntry());
  EXPECT_THROW(registry.Add(HighestLabelFirstEntry()), std::invalid_argument);
  EXPECT_THROW(registry.Add({"largest-first", "Again", [] { return MakeSearchPolicy("random"); }}),
               std::invalid_argument);
  EXPECT_THROW(registry.Add({"", "Nameless", [] { return MakeSearchPolicy("random"); }}),
               std::invalid_argument);
  EXPECT_THROW(registry.Add({"all", "Everything", [] { return MakeSearchPolicy("random"); }}),
               std::invalid_argument);
  EXPECT_THROW(registry.Add({"seed", "The Seed", [] { return MakeSearchPolicy("random"); }}),
               std::invalid_argument);
  EXPECT_THROW(registry.Add({"no-factory", "No Factory", nullptr}), std::invalid_argument);
  try {
    registry.Add({"random", "Random Again", [] { return MakeSearchPolicy("random"); }});
    FAIL() << "no error for a taken name";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'random'"), std::string::npos);
  }
  EXPECT_EQ(registry.entries().size(), 10u);  // nothing refused was added
}

TEST(PolicyRegistry, FindOfAnUnknownNameNamesTheKnownOnes) {
  PolicyRegistry registry = PolicyRegistry::Builtin();
  registry.Add(HighestLabelFirstEntry());
  try {
    registry.Find("largest-last");
    FAIL() << "no error for an unknown policy";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "unknown policy 'largest-last' (known: random, preempted-random, preempted-random-push, "
        "largest-first, largest-first-push, largest-first-memory, largest-first-memory-push, "
        "occluders-first, occluders-first-push, highest-label, or all, seed)");
  }
  EXPECT_THROW(registry.Make("largest-last"), std::invalid_argument);
  EXPECT_THROW(registry.Expand({"random", "largest-last"}), std::invalid_argument);
  EXPECT_THROW(registry.Expand({}), std::invalid_argument);
  EXPECT_THROW(PolicyRegistry().Find("random"), std::invalid_argument);
}

TEST(SearchPolicy, LargestFirstPutsTheTargetFirstThenTheLargestVisibleArea) {
  Rng rng(1);
  const auto policy = MakeSearchPolicy("largest-first");
  EXPECT_EQ(policy->Prioritize(Rectangles({10, 40, 5, 40}, 3), rng),
            (std::vector<int>{3, 2, 4, 1}));
  // no target visible: by area alone, ties to the lower label
  EXPECT_EQ(policy->Prioritize(Rectangles({10, 40, 5, 40}, 0), rng),
            (std::vector<int>{2, 4, 1, 3}));
}

TEST(SearchPolicy, PreemptedRandomPutsTheTargetFirstAndShufflesTheRest) {
  const auto policy = MakeSearchPolicy("preempted-random");
  const Observation obs = Rectangles({10, 10, 10, 10, 10}, 4);
  std::set<std::vector<int>> orders;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    Rng rng(seed);
    std::vector<int> p = policy->Prioritize(obs, rng);
    ASSERT_EQ(p.front(), 4);
    std::sort(p.begin(), p.end());
    EXPECT_EQ(p, (std::vector<int>{1, 2, 3, 4, 5}));
    Rng again(seed);
    orders.insert(policy->Prioritize(obs, again));
  }
  EXPECT_GT(orders.size(), 10u);
}

TEST(SearchPolicy, RandomHasNoPreferenceForTheTarget) {
  const auto policy = MakeSearchPolicy("random");
  const Observation obs = Rectangles({10, 10, 10, 10}, 2);
  std::map<int, int> first;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    Rng rng(seed);
    ++first[policy->Prioritize(obs, rng).front()];
  }
  ASSERT_EQ(first.size(), 4u);
  for (const auto& [label, count] : first) EXPECT_GT(count, 25) << label;  // about 50 each
}

TEST(SearchPolicy, ThresholdsAreTThreshForTheTargetAndTHighForOthersWhenPushing) {
  const SearchConfig cfg;
  const Observation obs = Rectangles({10, 10}, 2);
  EXPECT_DOUBLE_EQ(GraspThreshold(*MakeSearchPolicy("largest-first"), cfg, obs, 1), 0.15);
  EXPECT_DOUBLE_EQ(GraspThreshold(*MakeSearchPolicy("largest-first"), cfg, obs, 2), 0.15);
  EXPECT_DOUBLE_EQ(GraspThreshold(*MakeSearchPolicy("largest-first-push"), cfg, obs, 1), 0.3);
  EXPECT_DOUBLE_EQ(GraspThreshold(*MakeSearchPolicy("largest-first-push"), cfg, obs, 2), 0.15);
  EXPECT_DOUBLE_EQ(GraspThreshold(*MakeSearchPolicy("random"), cfg, obs, 2), 0.15);
}

TEST(SearchPolicy, SelectionTakesTheBetterGraspOfTheFirstObjectAboveItsThreshold) {
  const Observation obs = Rectangles({10, 10, 10}, 3);
  const FakePlanner suction(Primitive::kSuction, {{1, 0.10}, {2, 0.25}, {3, 0.12}});
  const FakePlanner jaw(Primitive::kParallelJaw, {{1, 0.05}, {2, 0.28}});
  const FakePlanner push(Primitive::kPush, {{1, 1.0}, {2, 1.0}});
  const SearchConfig cfg;
  // without pushing: label 1 is below 0.15, label 2's jaw grasp (0.28) beats its suction
  Decision d = SelectAction(*MakeSearchPolicy("largest-first"), cfg, obs, {1, 2, 3},
                            SeedPlanners(&suction, &jaw, &push), 0, 1);
  ASSERT_TRUE(d.act);
  EXPECT_EQ(d.label, 2);
  EXPECT_EQ(d.action.primitive, Primitive::kParallelJaw);
  EXPECT_DOUBLE_EQ(d.action.quality, 0.28);
  // with pushing, non-targets need 0.3: nothing qualifies, so the first valid push
  d = SelectAction(*MakeSearchPolicy("largest-first-push"), cfg, obs, {2, 1, 3},
                   SeedPlanners(&suction, &jaw, &push), 0, 1);
  ASSERT_TRUE(d.act);
  EXPECT_EQ(d.action.primitive, Primitive::kPush);
  EXPECT_EQ(d.label, 2);
  // the target needs only t_thresh even when pushing
  const FakePlanner target_ok(Primitive::kSuction, {{3, 0.2}});
  d = SelectAction(*MakeSearchPolicy("largest-first-push"), cfg, obs, {3, 1},
                   SeedPlanners(&target_ok, &jaw, &push), 0, 1);
  ASSERT_TRUE(d.act);
  EXPECT_EQ(d.label, 3);
  EXPECT_EQ(d.action.primitive, Primitive::kSuction);
}

TEST(SearchPolicy, TheGraspPreferenceDecidesTiesAndCanPutTheJawFirst) {
  const Observation obs = Rectangles({10, 10}, 0);
  // label 1: a tie at 0.5; label 2: suction 0.9 over a jaw that clears the threshold (0.2)
  const FakePlanner suction(Primitive::kSuction, {{1, 0.5}, {2, 0.9}});
  const FakePlanner jaw(Primitive::kParallelJaw, {{1, 0.5}, {2, 0.2}});
  const FakePlanner low_jaw(Primitive::kParallelJaw, {{2, 0.1}});
  const auto policy = MakeSearchPolicy("largest-first");
  auto chosen = [&](GraspPreference preference, int label, const FakePlanner& j) {
    SearchConfig cfg;
    cfg.grasp_preference = preference;
    const Decision d =
        SelectAction(*policy, cfg, obs, {label}, SeedPlanners(&suction, &j, nullptr), 0, 1);
    EXPECT_TRUE(d.act);
    return d.action.primitive;
  };
  EXPECT_EQ(chosen(GraspPreference::kQuality, 1, jaw), Primitive::kSuction);
  EXPECT_EQ(chosen(GraspPreference::kQualityJawTies, 1, jaw), Primitive::kParallelJaw);
  EXPECT_EQ(chosen(GraspPreference::kQualityJawTies, 2, jaw), Primitive::kSuction);
  EXPECT_EQ(chosen(GraspPreference::kJawFirst, 2, jaw), Primitive::kParallelJaw);
  // a jaw under the threshold is not put first
  EXPECT_EQ(chosen(GraspPreference::kJawFirst, 2, low_jaw), Primitive::kSuction);
  // the names round-trip, and an unknown one is refused
  for (GraspPreference p :
       {GraspPreference::kQuality, GraspPreference::kQualityJawTies, GraspPreference::kJawFirst})
    EXPECT_EQ(ParseGraspPreference(GraspPreferenceName(p)), p);
  EXPECT_THROW(ParseGraspPreference("jaw"), std::invalid_argument);
}

TEST(SearchPolicy, NoQualifyingGraspStopsAPolicyWithoutPushing) {
  const Observation obs = Rectangles({10, 10}, 0);
  const FakePlanner low(Primitive::kSuction,
                        {{1, 0.15}, {2, 0.1}});  // 0.15 does not exceed t_thresh
  const FakePlanner none(Primitive::kParallelJaw, {});
  const FakePlanner push(Primitive::kPush, {{1, 1.0}});
  const Decision d = SelectAction(*MakeSearchPolicy("preempted-random"), SearchConfig{}, obs,
                                  {1, 2}, SeedPlanners(&low, &none, &push), 0, 1);
  EXPECT_FALSE(d.act);
  EXPECT_EQ(d.stop, StopReason::kNoAction);
  EXPECT_FALSE(d.reason.empty());
}

TEST(SearchPolicy, AFourthConsecutivePushStopsThePolicy) {
  const Observation obs = Rectangles({10, 10}, 0);
  const FakePlanner none(Primitive::kSuction, {});
  const FakePlanner push(Primitive::kPush, {{2, 1.0}});
  const auto policy = MakeSearchPolicy("preempted-random-push");
  EXPECT_TRUE(
      SelectAction(*policy, SearchConfig{}, obs, {1, 2}, SeedPlanners(&none, &none, &push), 2, 1)
          .act);
  const Decision d =
      SelectAction(*policy, SearchConfig{}, obs, {1, 2}, SeedPlanners(&none, &none, &push), 3, 1);
  EXPECT_FALSE(d.act);
  EXPECT_EQ(d.stop, StopReason::kPushLimit);
  // no valid push at all: no action
  const FakePlanner no_push(Primitive::kPush, {});
  EXPECT_EQ(
      SelectAction(*policy, SearchConfig{}, obs, {1, 2}, SeedPlanners(&none, &none, &no_push), 0, 1)
          .stop,
      StopReason::kNoAction);
}

TEST(SearchPolicy, TrialEndsAndRecordsRoundTripThroughJson) {
  for (TrialEnd e :
       {TrialEnd::kSuccess, TrialEnd::kNoAction, TrialEnd::kPushLimit, TrialEnd::kTargetRemoved,
        TrialEnd::kStepLimit, TrialEnd::kSimError, TrialEnd::kHeapFailed}) {
    EXPECT_EQ(ParseTrialEnd(TrialEndName(e)), e);
  }
  TrialRecord t;
  t.policy = "random";
  t.num_objects = 10;
  t.heap_index = 3;
  t.heap_seed = 123456789012345ull;
  t.end = TrialEnd::kTargetRemoved;
  ActionRecord a;
  a.primitive = Primitive::kPush;
  a.object = 2;
  a.removed = {1, 2};
  a.removal = {"pushed_out", "fell"};
  t.actions = {a};
  EXPECT_EQ(TrialToJson(TrialFromJson(TrialToJson(t))), TrialToJson(t));
  nlohmann::json broken = TrialToJson(t);
  broken.erase("end");
  try {
    TrialFromJson(broken);
    FAIL() << "no error for a record without its end";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'end'"), std::string::npos);
  }
}

// trials on hand-made scenes, with real physics
class TrialTest : public testing::MujocoTest {
 protected:
  HeapSim Scene(std::vector<ObjectModel> models, std::vector<Eigen::Vector3d> at, int target) {
    HeapScene scene =
        SceneFromPoses(std::move(models), at,
                       std::vector<Eigen::Quaterniond>(at.size(), Eigen::Quaterniond::Identity()));
    scene.heap.target = target;
    HeapSim sim(std::move(scene));
    sim.Settle(1.0);
    return sim;
  }
  Renderer renderer_;
  OwnedPlanners real_;
};

TEST_F(TrialTest, TheStepObserverSeesEveryStepAndChangesNothing) {
  HeapSim a = Scene({testing::BoxObject("box", {0.06, 0.06, 0.04})}, {{0.0, 0.0, 0.05}}, 0);
  HeapSim b = Scene({testing::BoxObject("box", {0.06, 0.06, 0.04})}, {{0.0, 0.0, 0.05}}, 0);
  int seen = 0;
  a.set_step_observer([&] { ++seen; });
  for (int i = 0; i < 30; ++i) a.Step(), b.Step();
  EXPECT_EQ(seen, 30);
  EXPECT_EQ(std::vector<mjtNum>(a.data()->qpos, a.data()->qpos + a.model()->nq),
            std::vector<mjtNum>(b.data()->qpos, b.data()->qpos + b.model()->nq));
}

TEST_F(TrialTest, GraspingTheTargetEndsInSuccess) {
  HeapSim sim = Scene({testing::BoxObject("target", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}}, 0);
  const TrialRecord t =
      RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"), real_.view(), TrialConfig{}, 1);
  EXPECT_EQ(t.end, TrialEnd::kSuccess) << t.reason;
  EXPECT_TRUE(t.success);
  ASSERT_EQ(t.num_actions(), 1);
  EXPECT_TRUE(t.actions[0].on_target);
  EXPECT_EQ(t.num_objects, 1);
}

TEST_F(TrialTest, NoActionEndsTheTrialBeforeAnyAction) {
  HeapSim sim = Scene({testing::BoxObject("target", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}}, 0);
  const FakePlanner none(Primitive::kSuction, {});
  const TrialRecord t = RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"),
                                 SeedPlanners(&none, &none, &none), TrialConfig{}, 1);
  EXPECT_EQ(t.end, TrialEnd::kNoAction);
  EXPECT_EQ(t.num_actions(), 0);
}

TEST_F(TrialTest, MoreThanThreeConsecutivePushesEndTheTrial) {
  // three objects: 2N = 6 actions would allow more than the three pushes
  HeapSim sim = Scene(
      {testing::BoxObject("target", {0.06, 0.06, 0.04}),
       testing::BoxObject("b", {0.05, 0.05, 0.03}), testing::BoxObject("c", {0.05, 0.05, 0.03})},
      {{0.0, 0.0, 0.021}, {-0.15, 0.0, 0.016}, {-0.15, -0.12, 0.016}}, 0);
  // a push through empty floor far from the boxes
  Action proto;
  proto.position = Eigen::Vector3d(0.2, 0.12, 0.012);
  proto.end = Eigen::Vector3d(0.25, 0.12, 0.012);
  proto.direction = Eigen::Vector3d::UnitX();
  const FakePlanner none(Primitive::kSuction, {});
  const FakePlanner push(Primitive::kPush, {{1, 1.0}}, proto);
  const TrialRecord t = RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first-push"),
                                 SeedPlanners(&none, &none, &push), TrialConfig{}, 1);
  EXPECT_EQ(t.end, TrialEnd::kPushLimit) << t.reason;
  ASSERT_EQ(t.num_actions(), 3);
  for (const ActionRecord& a : t.actions) EXPECT_TRUE(a.success) << a.reason;  // executed
}

TEST_F(TrialTest, TwoNActionsWithoutExtractionHitTheStepLimit) {
  HeapSim sim = Scene({testing::BoxObject("target", {0.06, 0.06, 0.04}),
                       testing::BoxObject("other", {0.05, 0.05, 0.03})},
                      {{0.0, 0.0, 0.021}, {0.12, 0.0, 0.016}}, 0);
  // a high-quality suction grasp that lands on bare floor: it fails physically every time
  Action proto;
  proto.position = Eigen::Vector3d(-0.15, -0.1, 0.0);
  proto.direction = Eigen::Vector3d(0, 0, -1);
  const FakePlanner floor(Primitive::kSuction, {{1, 0.9}}, proto);
  const FakePlanner none(Primitive::kParallelJaw, {});
  const TrialRecord t = RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"),
                                 SeedPlanners(&floor, &none, &none), TrialConfig{}, 1);
  EXPECT_EQ(t.end, TrialEnd::kStepLimit) << t.reason;
  EXPECT_EQ(t.num_actions(), 4);  // 2N with N = 2
  for (const ActionRecord& a : t.actions) EXPECT_FALSE(a.success);
}

TEST_F(TrialTest, TheTargetLeavingWithAnotherObjectEndsTheTrial) {
  // the target rides on top of a wide box; the suction grasp on the wide box carries it out
  HeapSim sim = Scene({testing::BoxObject("base", {0.14, 0.10, 0.04}, 150),
                       testing::BoxObject("target", {0.04, 0.04, 0.02}, 200)},
                      {{0.0, 0.0, 0.0201}, {0.04, 0.0, 0.0502}}, 1);
  Action proto;
  proto.position = Eigen::Vector3d(-0.02, 0.0, 0.04);
  proto.direction = Eigen::Vector3d(0, 0, -1);
  const FakePlanner base(Primitive::kSuction, {{1, 0.9}}, proto);
  const FakePlanner none(Primitive::kParallelJaw, {});
  // the target (label 2) gets no grasp, so the policy grasps the base
  const TrialRecord t = RunTrial(sim, renderer_, *MakeSearchPolicy("preempted-random"),
                                 SeedPlanners(&base, &none, &none), TrialConfig{}, 1);
  EXPECT_EQ(t.end, TrialEnd::kTargetRemoved)
      << t.reason << " first action: " << (t.actions.empty() ? "" : t.actions[0].reason);
  ASSERT_EQ(t.num_actions(), 1);
  EXPECT_TRUE(t.actions[0].success) << t.actions[0].reason;
  EXPECT_EQ(t.actions[0].removed, (std::vector<int>{0, 1}));
  EXPECT_EQ(t.actions[0].removal, (std::vector<std::string>{"grasped", "dragged"}));
}

TEST_F(TrialTest, ATargetAlreadyOutOfTheBinEndsTheTrialAtOnce) {
  HeapSim sim = Scene({testing::BoxObject("in", {0.06, 0.06, 0.04}),
                       testing::BoxObject("target", {0.05, 0.05, 0.03})},
                      {{0.0, 0.0, 0.021}, {0.12, 0.0, 0.016}}, 1);
  sim.Park(1);  // taken out of play, as an object that left the bin is
  const TrialRecord t =
      RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"), real_.view(), TrialConfig{}, 1);
  EXPECT_EQ(t.end, TrialEnd::kTargetRemoved);
  EXPECT_EQ(t.num_actions(), 0);
}

TEST_F(TrialTest, SteppingASearchTrialWithTheSeedsRuleIsRunTrial) {
  const std::vector<ObjectModel> models = {testing::BoxObject("a", {0.10, 0.07, 0.04}),
                                           testing::BoxObject("target", {0.05, 0.05, 0.03}),
                                           testing::BoxObject("c", {0.06, 0.05, 0.03})};
  const std::vector<Eigen::Vector3d> at = {
      {0.0, 0.0, 0.021}, {0.13, 0.05, 0.016}, {-0.12, -0.06, 0.016}};
  const std::unique_ptr<SearchPolicy> policy = MakeSearchPolicy("preempted-random");
  HeapSim a = Scene(models, at, 1), b = Scene(models, at, 1);
  const TrialRecord whole = RunTrial(a, renderer_, *policy, real_.view(), TrialConfig{}, 7);
  // the same trial, one decision at a time from outside
  SearchTrial trial(b, renderer_, TrialConfig{}, 7);
  int steps = 0;
  while (!trial.done()) {
    const Observation& obs = trial.observation();
    EXPECT_EQ(&obs, &trial.observation());  // rendered once per action
    const std::vector<int> priority = policy->Prioritize(obs, trial.policy_rng());
    trial.Apply(SelectAction(*policy, SearchConfig{}, obs, priority, real_.view(),
                             trial.consecutive_pushes(), trial.decision_seed()));
    ASSERT_LT(++steps, 10);
  }
  EXPECT_EQ(TrialOutcomeJson(trial.record()), TrialOutcomeJson(whole));
  EXPECT_THROW(trial.observation(), std::logic_error);
  EXPECT_THROW(trial.Apply(Decision{}), std::logic_error);
}

TEST_F(TrialTest, ABadDecisionFromOutsideIsRefusedAndTheTrialGoesOn) {
  HeapSim sim = Scene({testing::BoxObject("target", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}}, 0);
  SearchTrial trial(sim, renderer_, TrialConfig{}, 1);
  const Observation& obs = trial.observation();
  ASSERT_EQ(obs.target_label, 1);
  Decision d;
  d.act = true;
  d.label = 1;
  d.action.primitive = Primitive::kSuction;
  d.action.valid = true;
  d.action.position = Eigen::Vector3d(0, 0, 0.04);
  // a label not in the view, a NaN point, a zero direction: refused, nothing moved
  Decision bad_label = d;
  bad_label.label = 5;
  EXPECT_THROW(trial.Apply(bad_label), std::invalid_argument);
  Decision nan = d;
  nan.action.position.x() = std::nan("");
  EXPECT_THROW(trial.Apply(nan), std::invalid_argument);
  Decision zero = d;
  zero.action.direction.setZero();
  EXPECT_THROW(trial.Apply(zero), std::invalid_argument);
  EXPECT_FALSE(trial.done());
  EXPECT_EQ(trial.actions(), 0);
  EXPECT_EQ(&trial.observation(), &obs);  // the same view: nothing was executed
  // the good one extracts the target
  const ActionRecord* a = trial.Apply(d);
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->on_target);
  EXPECT_TRUE(trial.done());
  EXPECT_EQ(trial.record().end, TrialEnd::kSuccess) << trial.record().reason << " " << a->reason;
}

TEST_F(TrialTest, APushBeyondTheLimitFromOutsideEndsTheTrialUnexecuted) {
  HeapSim sim = Scene(
      {testing::BoxObject("target", {0.06, 0.06, 0.04}),
       testing::BoxObject("b", {0.05, 0.05, 0.03}), testing::BoxObject("c", {0.05, 0.05, 0.03})},
      {{0.0, 0.0, 0.021}, {-0.15, 0.0, 0.016}, {-0.15, -0.12, 0.016}}, 0);
  SearchTrial trial(sim, renderer_, TrialConfig{}, 1);
  Decision push;
  push.act = true;
  push.label = 1;
  push.action.primitive = Primitive::kPush;
  push.action.valid = true;
  push.action.position = Eigen::Vector3d(0.2, 0.12, 0.012);
  push.action.end = Eigen::Vector3d(0.25, 0.12, 0.012);
  push.action.direction = Eigen::Vector3d::UnitX();
  for (int k = 0; k < 3; ++k) {
    trial.observation();
    ASSERT_NE(trial.Apply(push), nullptr);
    EXPECT_EQ(trial.consecutive_pushes(), k + 1);
  }
  trial.observation();
  EXPECT_EQ(trial.Apply(push), nullptr);
  EXPECT_TRUE(trial.done());
  EXPECT_EQ(trial.record().end, TrialEnd::kPushLimit);
  EXPECT_EQ(trial.actions(), 3);
}

TEST_F(TrialTest, EndingATrialFromOutsideRecordsTheEndOnce) {
  HeapSim sim = Scene({testing::BoxObject("target", {0.10, 0.07, 0.04})}, {{0.0, 0.0, 0.021}}, 0);
  SearchTrial trial(sim, renderer_, TrialConfig{}, 1);
  EXPECT_EQ(trial.max_actions(), 2);
  trial.End(TrialEnd::kNoAction, "the caller stopped");
  trial.End(TrialEnd::kSuccess, "ignored");
  EXPECT_TRUE(trial.done());
  EXPECT_EQ(trial.record().end, TrialEnd::kNoAction);
  EXPECT_EQ(trial.record().reason, "the caller stopped");
}

TEST_F(TrialTest, TheTrialTellsThePolicyItsHistory) {
  HeapSim sim = Scene({testing::BoxObject("target", {0.06, 0.06, 0.04}),
                       testing::BoxObject("other", {0.05, 0.05, 0.03})},
                      {{0.0, 0.0, 0.021}, {0.12, 0.0, 0.016}}, 0);
  Action proto;
  proto.position = Eigen::Vector3d(-0.15, -0.1, 0.0);  // bare floor: fails every time
  const FakePlanner floor(Primitive::kSuction, {{1, 0.9}}, proto);
  const FakePlanner none(Primitive::kParallelJaw, {});
  SearchTrial trial(sim, renderer_, TrialConfig{}, 1);
  EXPECT_TRUE(trial.observation().history.empty());
  const auto policy = MakeSearchPolicy("largest-first");
  for (int k = 0; k < 2; ++k) {
    const Observation& obs = trial.observation();
    ASSERT_EQ(obs.history.size(), static_cast<size_t>(k));
    trial.Apply(SelectAction(*policy, SearchConfig{}, obs,
                             policy->Prioritize(obs, trial.policy_rng()),
                             SeedPlanners(&floor, &none, &none), 0, trial.decision_seed()));
  }
  const Observation& obs = trial.observation();
  ASSERT_EQ(obs.history.size(), 2u);
  EXPECT_EQ(obs.history[0].label, 1);
  EXPECT_EQ(obs.history[0].primitive, Primitive::kSuction);
  EXPECT_FALSE(obs.history[0].success);
  EXPECT_TRUE(obs.history[1].position.isApprox(proto.position));
}

TEST_F(TrialTest, RgbdPerceptionSegmentsRecognisesAndExtractsALoneTarget) {
  const ObjectModel target = testing::BoxObject("target", {0.10, 0.07, 0.04});
  HeapSim sim = Scene({target, testing::BoxObject("other", {0.05, 0.05, 0.03})},
                      {{0.0, 0.0, 0.021}, {0.15, 0.08, 0.016}}, 0);
  sim.world().model()->geom_rgba[4 * (sim.model()->ngeom - 1)] =
      0.1f;  // tell the two apart by colour
  TargetViewParams params;
  params.k = 4;
  const TargetRecognizer recognizer(RenderTargetViews(target, params, renderer_));
  TrialConfig config;
  config.perception.mode = PerceptionMode::kRgbd;
  const TrialRecord t = RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"), real_.view(),
                                 config, 1, {}, &recognizer);
  EXPECT_EQ(t.end, TrialEnd::kSuccess) << t.reason;
  EXPECT_GE(t.views_target_recognised, 1);
  EXPECT_EQ(t.views_wrong_target, 0);
  ASSERT_GE(t.num_actions(), 1);
  EXPECT_TRUE(t.actions.back().on_target);
  EXPECT_GT(t.actions.back().perceive_ms, 0.0);
  // without a recogniser RGB-D perception is refused
  EXPECT_THROW(
      RunTrial(sim, renderer_, *MakeSearchPolicy("largest-first"), real_.view(), config, 1),
      std::invalid_argument);
  EXPECT_EQ(ParsePerceptionMode(PerceptionModeName(PerceptionMode::kRgbd)), PerceptionMode::kRgbd);
  EXPECT_THROW(ParsePerceptionMode("lidar"), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
