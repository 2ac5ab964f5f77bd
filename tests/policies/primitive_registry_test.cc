// The primitive registry: its built-in entries, its refusals, the planner it makes for each
// planning input, and that the selection follows the registered roles and order.
#include "mechsearch/policies/primitive_registry.h"

#include <map>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "mechsearch/policies/search_policy.h"

namespace mechsearch {
namespace {

// two labelled rectangles, label 1 the target
Observation TwoObjects() {
  Observation obs;
  obs.labels = cv::Mat(384, 512, CV_16UC1, cv::Scalar(0));
  obs.labels(cv::Rect(0, 0, 40, 20)) = 1;
  obs.labels(cv::Rect(60, 0, 30, 20)) = 2;
  obs.depth = cv::Mat(384, 512, CV_32FC1, cv::Scalar(0.8));
  obs.target_label = 1;
  return obs;
}

// a planner of fixed quality on every object; counts its calls and keeps the seeds given
class FixedPlanner final : public ActionPlanner {
 public:
  FixedPlanner(Primitive p, double quality) : p_(p), quality_(quality) {}
  Primitive primitive() const override { return p_; }
  Action Plan(const Observation&, const cv::Mat&, uint64_t seed) const override {
    ++calls;
    seeds.push_back(seed);
    Action a;
    a.primitive = p_;
    a.valid = true;
    a.quality = quality_;
    return a;
  }
  mutable int calls = 0;
  mutable std::vector<uint64_t> seeds;

 private:
  Primitive p_;
  double quality_;
};

PlannerFactory Fixed(Primitive p, double quality) {
  return [p, quality](const PlannerContext&) { return std::make_unique<FixedPlanner>(p, quality); };
}

PlannerContext ImagesContext(const ToolSpec& tools, const PlannerConfig& config,
                             const ApproachCheckConfig& approach) {
  return {PlanningInput::kImages, tools, config, approach, nullptr};
}

TEST(PrimitiveRegistry, BuiltinHasSuctionAndTheJawAsGraspsThenThePushAsAReposition) {
  const PrimitiveRegistry r = PrimitiveRegistry::Builtin();
  ASSERT_EQ(r.entries().size(), 3u);
  EXPECT_EQ(r.entries()[0].primitive, Primitive::kSuction);
  EXPECT_EQ(r.entries()[1].primitive, Primitive::kParallelJaw);
  EXPECT_EQ(r.entries()[2].primitive, Primitive::kPush);
  EXPECT_EQ(r.entries()[0].role, SelectionRole::kGrasp);
  EXPECT_EQ(r.entries()[1].role, SelectionRole::kGrasp);
  EXPECT_EQ(r.entries()[2].role, SelectionRole::kReposition);
  // the grasps have full-state planners (the seed's mode), the push plans on images only
  EXPECT_TRUE(r.entries()[0].state_planner && r.entries()[1].state_planner);
  EXPECT_FALSE(r.entries()[2].state_planner);
  EXPECT_STREQ(SelectionRoleName(SelectionRole::kGrasp), "grasp");
  EXPECT_STREQ(SelectionRoleName(SelectionRole::kReposition), "reposition");
}

TEST(PrimitiveRegistry, AddRefusesATakenPrimitiveAndAMissingImagePlanner) {
  PrimitiveRegistry r = PrimitiveRegistry::Builtin();
  EXPECT_THROW(
      r.Add({Primitive::kPush, SelectionRole::kReposition, Fixed(Primitive::kPush, 1), {}}),
      std::invalid_argument);
  PrimitiveRegistry empty;
  EXPECT_THROW(empty.Add({Primitive::kSuction, SelectionRole::kGrasp, {}, {}}),
               std::invalid_argument);
  EXPECT_TRUE(empty.entries().empty());
  EXPECT_EQ(empty.Find(Primitive::kSuction), nullptr);
}

TEST(PrimitiveRegistry, MakePlannerFollowsThePlanningInputAndNamesWhatIsMissing) {
  const PrimitiveRegistry r = PrimitiveRegistry::Builtin();
  const ToolSpec tools;
  const PlannerConfig config;
  const ApproachCheckConfig approach;
  for (const PrimitiveEntry& e : r.entries())
    EXPECT_EQ(r.MakePlanner(e.primitive, ImagesContext(tools, config, approach))->primitive(),
              e.primitive);
  // the full-state grasp planners need the grasp tables; the push does not
  const PlannerContext state{PlanningInput::kFullState, tools, config, approach, nullptr};
  EXPECT_THROW(r.MakePlanner(Primitive::kSuction, state), std::invalid_argument);
  EXPECT_THROW(r.MakePlanner(Primitive::kParallelJaw, state), std::invalid_argument);
  EXPECT_EQ(r.MakePlanner(Primitive::kPush, state)->primitive(), Primitive::kPush);
  // a primitive not registered
  PrimitiveRegistry grasps_only;
  grasps_only.Add(r.entries()[0]);
  EXPECT_THROW(grasps_only.MakePlanner(Primitive::kPush, ImagesContext(tools, config, approach)),
               std::invalid_argument);
  EXPECT_EQ(PlanningInputOf(SimulatorMode::kPhysical), PlanningInput::kImages);
  EXPECT_EQ(PlanningInputOf(SimulatorMode::kSeed), PlanningInput::kFullState);
}

TEST(PrimitiveRegistry, OwnedPlannersHoldOnePlannerPerEntryInItsOrderAndRole) {
  const ToolSpec tools;
  const PlannerConfig config;
  const ApproachCheckConfig approach;
  const OwnedPlanners builtin;
  ASSERT_EQ(builtin.size(), 3u);
  const PlannerSet view = builtin.view();
  ASSERT_EQ(view.slots.size(), 3u);
  EXPECT_EQ(view.slots[1].planner->primitive(), Primitive::kParallelJaw);
  EXPECT_EQ(view.slots[2].role, SelectionRole::kReposition);
  EXPECT_EQ(view.Find(Primitive::kPush), builtin.Find(Primitive::kPush));
  PrimitiveRegistry no_jaw;
  no_jaw.Add(PrimitiveRegistry::Builtin().entries()[0]);
  const OwnedPlanners suction_only(no_jaw, ImagesContext(tools, config, approach));
  EXPECT_EQ(suction_only.size(), 1u);
  EXPECT_EQ(suction_only.Find(Primitive::kParallelJaw), nullptr);
  EXPECT_EQ(suction_only.view().Find(Primitive::kParallelJaw), nullptr);
}

TEST(PrimitiveRegistry, TheSelectionFollowsTheRegisteredRolesAndOrder) {
  const ToolSpec tools;
  const PlannerConfig config;
  const ApproachCheckConfig approach;
  const PlannerContext context = ImagesContext(tools, config, approach);
  const Observation obs = TwoObjects();
  const std::unique_ptr<SearchPolicy> lf = MakeSearchPolicy("largest-first");
  const std::unique_ptr<SearchPolicy> lf_push = MakeSearchPolicy("largest-first-push");
  // equal qualities: the first registered grasp is kept, whichever it is
  for (bool jaw_first : {false, true}) {
    PrimitiveRegistry r;
    const PrimitiveEntry suction{
        Primitive::kSuction, SelectionRole::kGrasp, Fixed(Primitive::kSuction, 0.6), {}};
    const PrimitiveEntry jaw{
        Primitive::kParallelJaw, SelectionRole::kGrasp, Fixed(Primitive::kParallelJaw, 0.6), {}};
    r.Add(jaw_first ? jaw : suction);
    r.Add(jaw_first ? suction : jaw);
    const OwnedPlanners planners(r, context);
    const Decision d = SelectAction(*lf, SearchConfig{}, obs, {1, 2}, planners.view(), 0, 1);
    ASSERT_TRUE(d.act);
    EXPECT_EQ(d.action.primitive, jaw_first ? Primitive::kParallelJaw : Primitive::kSuction);
  }
  // a reposition is planned only when no grasp qualifies, and only by a policy that pushes
  PrimitiveRegistry r;
  r.Add({Primitive::kSuction, SelectionRole::kGrasp, Fixed(Primitive::kSuction, 0.05), {}});
  r.Add({Primitive::kPush, SelectionRole::kReposition, Fixed(Primitive::kPush, 1.0), {}});
  const OwnedPlanners planners(r, context);
  const Decision stop = SelectAction(*lf, SearchConfig{}, obs, {1, 2}, planners.view(), 0, 1);
  EXPECT_FALSE(stop.act);
  EXPECT_EQ(stop.stop, StopReason::kNoAction);
  EXPECT_EQ(static_cast<const FixedPlanner*>(planners.Find(Primitive::kPush))->calls, 0);
  const Decision push = SelectAction(*lf_push, SearchConfig{}, obs, {1, 2}, planners.view(), 0, 1);
  ASSERT_TRUE(push.act);
  EXPECT_EQ(push.action.primitive, Primitive::kPush);
  EXPECT_EQ(push.label, 1);
  EXPECT_EQ(static_cast<const FixedPlanner*>(planners.Find(Primitive::kPush))->calls, 1);
  // a grasp registered as a reposition is not taken as a grasp, only as a reposition
  PrimitiveRegistry as_reposition;
  as_reposition.Add({Primitive::kParallelJaw,
                     SelectionRole::kReposition,
                     Fixed(Primitive::kParallelJaw, 0.9),
                     {}});
  const OwnedPlanners jaw_reposition(as_reposition, context);
  EXPECT_FALSE(SelectAction(*lf, SearchConfig{}, obs, {1, 2}, jaw_reposition.view(), 0, 1).act);
  const Decision moved =
      SelectAction(*lf_push, SearchConfig{}, obs, {1, 2}, jaw_reposition.view(), 0, 1);
  ASSERT_TRUE(moved.act);
  EXPECT_EQ(moved.action.primitive, Primitive::kParallelJaw);
  EXPECT_EQ(moved.planner_calls, 1);
}

TEST(PrimitiveRegistry, EachPlannerDrawsFromTheSeedsStreamOfItsObjectAndPrimitive) {
  const ToolSpec tools;
  const PlannerConfig config;
  const ApproachCheckConfig approach;
  const Observation obs = TwoObjects();
  // no grasp qualifies (quality 0.1 < t_high on object 2 and < t_thresh on the target)
  PrimitiveRegistry r;
  for (Primitive p : {Primitive::kSuction, Primitive::kParallelJaw})
    r.Add({p, SelectionRole::kGrasp, Fixed(p, 0.1), {}});
  r.Add({Primitive::kPush, SelectionRole::kReposition, Fixed(Primitive::kPush, 1.0), {}});
  const OwnedPlanners planners(r, ImagesContext(tools, config, approach));
  const uint64_t seed = 77;
  const Decision d = SelectAction(*MakeSearchPolicy("largest-first-push"), SearchConfig{}, obs,
                                  {2, 1}, planners.view(), 0, seed);
  ASSERT_TRUE(d.act);
  EXPECT_EQ(d.planner_calls, 5);  // two grasps on each object, then the push on the first
  // the grasps: the object's stream, then the primitive's; the push: a stream of its own
  for (Primitive p : {Primitive::kSuction, Primitive::kParallelJaw}) {
    const auto* planner = static_cast<const FixedPlanner*>(planners.Find(p));
    const uint64_t k = static_cast<uint64_t>(p);
    EXPECT_EQ(planner->seeds, (std::vector<uint64_t>{DeriveSeed(DeriveSeed(seed, 2), k),
                                                     DeriveSeed(DeriveSeed(seed, 1), k)}));
  }
  const auto* push = static_cast<const FixedPlanner*>(planners.Find(Primitive::kPush));
  EXPECT_EQ(push->seeds, std::vector<uint64_t>{DeriveSeed(seed, 1000003 + 2)});
  // a factory that makes another primitive's planner is refused
  PrimitiveRegistry wrong;
  wrong.Add({Primitive::kSuction, SelectionRole::kGrasp, Fixed(Primitive::kPush, 1.0), {}});
  EXPECT_THROW(OwnedPlanners(wrong, ImagesContext(tools, config, approach)), std::logic_error);
}

}  // namespace
}  // namespace mechsearch
