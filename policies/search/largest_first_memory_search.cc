// Largest-First with memory (issue 16): Largest-First's order, except that an object whose
// grasp failed since the scene last changed (a grasp that got its object out, or an executed
// push) waits behind every object that has not failed; among those that failed, fewer
// failures first. A past grasp's object is found in the current view at the pixel its grasp
// point projects to, so the rule also holds where labels change between views (RGB-D).
#include <algorithm>
#include <map>

#include "search_policies.h"

namespace mechsearch::search {

std::map<int, int> RecentFailures(const Observation& obs) {
  std::map<int, int> failures;
  for (const PastAction& a : obs.history) {
    if (a.success) {
      failures.clear();
      continue;
    }
    if (a.primitive == Primitive::kPush) continue;
    if (const int label = obs.LabelAt(a.position); label > 0) ++failures[label];
  }
  return failures;
}

void FailedGraspsWait(std::vector<int>& labels, const Observation& obs) {
  // what failed waits, the fewer failures the sooner
  const std::map<int, int> failures = RecentFailures(obs);
  auto failed = [&](int label) {
    const auto it = failures.find(label);
    return it == failures.end() ? 0 : it->second;
  };
  std::stable_sort(labels.begin(), labels.end(),
                   [&](int a, int b) { return failed(a) < failed(b); });
}

namespace {

class LargestFirstMemorySearch final : public SearchPolicy {
 public:
  explicit LargestFirstMemorySearch(bool pushing) : pushing_(pushing) {}
  bool pushes() const override { return pushing_; }
  std::vector<int> Prioritize(const Observation& obs, Rng& /*rng*/) const override {
    std::vector<int> labels = LargestFirstOrder(obs);
    FailedGraspsWait(labels, obs);
    return labels;
  }

 private:
  bool pushing_;
};

}  // namespace

std::unique_ptr<SearchPolicy> MakeLargestFirstMemory() {
  return std::make_unique<LargestFirstMemorySearch>(false);
}
std::unique_ptr<SearchPolicy> MakeLargestFirstMemoryPushing() {
  return std::make_unique<LargestFirstMemorySearch>(true);
}

}  // namespace mechsearch::search
