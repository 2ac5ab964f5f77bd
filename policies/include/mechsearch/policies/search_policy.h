// Search policies (seed section V): each orders the visible objects into a priority list;
// one shared rule then executes the first grasp above its object's threshold, or a push.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/base/random.h"
#include "mechsearch/policies/observation.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/policies/primitive_registry.h"

namespace mechsearch {

// which of the two grasps planned on one object is executed. The seed executes "the
// returned action with the highest quality metric among the two grasping policies" (section
// V-C) and says nothing of ties; its qualities are fractions of samples, so ties are common
enum class GraspPreference {
  kQuality,  // the higher quality; a tie goes to the first registered grasp, suction (today's rule)
  kQualityJawTies,  // the higher quality; a tie goes to the jaw
  // the jaw whenever it clears the object's threshold: not the seed's rule, a bound on how
  // often a jaw grasp was there to take (issue 38)
  kJawFirst,
};
GraspPreference ParseGraspPreference(const std::string& name);  // throws std::invalid_argument
std::string GraspPreferenceName(GraspPreference preference);    // "quality", ...
void to_json(nlohmann::json& j, const GraspPreference& preference);
void from_json(const nlohmann::json& j, GraspPreference& preference);

// the seed's action-execution criteria; defaults are its simulation parameters (IX-D)
struct SearchConfig {
  double t_thresh = 0.15;  // grasp threshold on the target (and all objects without pushing)
  double t_high = 0.3;     // grasp threshold on other objects, policies that push
  int max_consecutive_pushes = 3;  // selecting one more push in a row ends the trial
  int actions_per_object = 2;      // at most this x N actions (the seed's 2N)
  GraspPreference grasp_preference = GraspPreference::kQuality;
};
MECHSEARCH_DECLARE_JSON(SearchConfig);

// a search policy: how it ranks the objects and whether it may push. Implementations are
// stateless and thread-safe; randomness comes only from the rng passed in.
class SearchPolicy {
 public:
  virtual ~SearchPolicy() = default;
  // true for the "+ Pushing" variants: pushes when no grasp qualifies, and grasps other
  // objects only above t_high
  virtual bool pushes() const = 0;
  // whether objects other than the target need t_high rather than t_thresh: the seed's rule
  // for the policies that push (a push is then tried before a weak grasp of another object)
  virtual bool raises_threshold_on_others() const { return pushes(); }
  // every label visible in obs, in the order the policy tries them
  virtual std::vector<int> Prioritize(const Observation& obs, Rng& rng) const = 0;
};

enum class StopReason { kNone, kNoAction, kPushLimit };

// one decision of a policy. Value type.
struct Decision {
  bool act = false;  // false: the policy stops, see stop and reason
  StopReason stop = StopReason::kNone;
  std::string reason;
  Action action;  // the action to execute
  int label = 0;  // the object it acts on
  int planner_calls = 0;
  double plan_ms = 0;  // wall time spent in the planners
};

// the grasp threshold t(o) of an object
double GraspThreshold(const SearchPolicy& policy, const SearchConfig& config,
                      const Observation& obs, int label);

// the seed's rule: walk the priority list, plan every grasp (the planners of role kGrasp,
// suction and the parallel jaw) on each object and execute the preferred one if its quality
// exceeds t(o); failing that, a policy that pushes executes the first valid reposition (role
// kReposition, the push) along the list, unless that would be push number
// max_consecutive_pushes + 1 in a row. A pure function of its inputs and seed.
Decision SelectAction(const SearchPolicy& policy, const SearchConfig& config,
                      const Observation& obs, const std::vector<int>& priority,
                      const PlannerSet& planners, int consecutive_pushes, uint64_t seed);

// one registered policy: its names and how to make it
struct SearchPolicyEntry {
  std::string name;   // command-line name, e.g. "largest-first-push"
  std::string title;  // the seed's name, e.g. "Largest-First + Pushing"
  std::function<std::unique_ptr<SearchPolicy>()> make;
  bool seed = false;  // one of the seed's five (the group "seed")
};

// a set of policies in the order reports list them. Value type: a program copies
// Builtin() and adds its own policies; nothing global changes. Const methods are
// thread-safe when the factories are.
class PolicyRegistry {
 public:
  // empty; see Builtin() for the seed's policies
  PolicyRegistry() = default;
  // the five policies of the seed, in the seed's order, then mechsearch's own
  static PolicyRegistry Builtin();

  // appends a policy; throws std::invalid_argument for an empty or taken name, the
  // reserved names "all" and "seed", or a missing factory
  void Add(SearchPolicyEntry entry);
  const std::vector<SearchPolicyEntry>& entries() const { return entries_; }
  // the entry of a name; throws std::invalid_argument naming the known policies
  const SearchPolicyEntry& Find(const std::string& name) const;
  std::unique_ptr<SearchPolicy> Make(const std::string& name) const;
  // "all" expands to every registered policy, "seed" to the seed's five; other names are
  // checked; duplicates dropped
  std::vector<std::string> Expand(const std::vector<std::string>& names) const;

 private:
  std::vector<SearchPolicyEntry> entries_;
};

// the built-in registry's entries and lookups (PolicyRegistry::Builtin())
const std::vector<SearchPolicyEntry>& SearchPolicies();
const SearchPolicyEntry& FindSearchPolicy(const std::string& name);
std::unique_ptr<SearchPolicy> MakeSearchPolicy(const std::string& name);
std::vector<std::string> ExpandPolicyNames(const std::vector<std::string>& names);

}  // namespace mechsearch
