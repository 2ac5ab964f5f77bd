// The seed's action-execution criteria (section V), shared by every search policy.
#include <chrono>

#include "search_policies.h"

namespace mechsearch {

namespace search {

void Shuffle(std::vector<int>& labels, size_t first, Rng& rng) {
  for (size_t i = first; i + 1 < labels.size(); ++i) {
    std::swap(labels[i], labels[i + rng.Index(labels.size() - i)]);
  }
}

void TargetFirst(std::vector<int>& labels, int target_label) {
  if (target_label <= 0) return;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != target_label) continue;
    labels.erase(labels.begin() + static_cast<std::ptrdiff_t>(i));
    labels.insert(labels.begin(), target_label);
    return;
  }
}

bool Preferred(const Action& a, const Action& over, double threshold, GraspPreference preference) {
  const bool jaw = a.primitive == Primitive::kParallelJaw;
  if (preference == GraspPreference::kJawFirst && jaw && a.quality > threshold) return true;
  if (preference == GraspPreference::kQualityJawTies && jaw && a.quality == over.quality)
    return true;
  return a.quality > over.quality;
}

}  // namespace search

double GraspThreshold(const SearchPolicy& policy, const SearchConfig& config,
                      const Observation& obs, int label) {
  if (label == obs.target_label && label > 0) return config.t_thresh;
  return policy.raises_threshold_on_others() ? config.t_high : config.t_thresh;
}

Decision SelectAction(const SearchPolicy& policy, const SearchConfig& config,
                      const Observation& obs, const std::vector<int>& priority,
                      const PlannerSet& planners, int consecutive_pushes, uint64_t seed) {
  using Clock = std::chrono::steady_clock;
  Decision d;
  const auto start = Clock::now();
  auto finish = [&](Decision& out) -> Decision& {
    out.plan_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return out;
  };
  // grasps: the preferred of the grasp planners' grasps on each object, executed if above t(o)
  for (int label : priority) {
    const cv::Mat mask = obs.Mask(label);
    const uint64_t object_seed = DeriveSeed(seed, static_cast<uint64_t>(label));
    const double threshold = GraspThreshold(policy, config, obs, label);
    Action best;
    for (const PlannerSlot& slot : planners.slots) {
      if (!slot.planner || slot.role != SelectionRole::kGrasp) continue;
      const ActionPlanner* planner = slot.planner;
      Action a = planner->Plan(
          obs, mask, DeriveSeed(object_seed, static_cast<uint64_t>(planner->primitive())));
      ++d.planner_calls;
      if (a.valid &&
          (!best.valid || search::Preferred(a, best, threshold, config.grasp_preference)))
        best = std::move(a);
    }
    if (best.valid && best.quality > threshold) {
      d.act = true;
      d.action = std::move(best);
      d.label = label;
      return finish(d);
    }
  }
  std::vector<const ActionPlanner*> repositions;
  for (const PlannerSlot& slot : planners.slots)
    if (slot.planner && slot.role == SelectionRole::kReposition)
      repositions.push_back(slot.planner);
  if (!policy.pushes() || repositions.empty()) {
    d.stop = StopReason::kNoAction;
    d.reason = "no grasp above its threshold";
    return finish(d);
  }
  // repositions (pushes): the first valid one along the list, each object's planners in order
  for (int label : priority) {
    const uint64_t object_seed = DeriveSeed(seed, 1000003 + static_cast<uint64_t>(label));
    Action a;
    for (size_t k = 0; k < repositions.size() && !a.valid; ++k) {
      // the first reposition planner draws from the object's stream itself (as the seed's one
      // push planner always has), the others from streams derived from it
      a = repositions[k]->Plan(obs, obs.Mask(label),
                               k == 0 ? object_seed : DeriveSeed(object_seed, k));
      ++d.planner_calls;
      if (a.valid && a.quality <= 0) a.valid = false;
    }
    if (!a.valid) continue;
    if (consecutive_pushes >= config.max_consecutive_pushes) {
      d.stop = StopReason::kPushLimit;
      d.reason =
          "more than " + std::to_string(config.max_consecutive_pushes) + " consecutive pushes";
      return finish(d);
    }
    d.act = true;
    d.action = std::move(a);
    d.label = label;
    return finish(d);
  }
  d.stop = StopReason::kNoAction;
  d.reason = "no grasp above its threshold and no valid push";
  return finish(d);
}

}  // namespace mechsearch
