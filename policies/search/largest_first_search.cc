// Largest-First Search (seed V-3): the target first when it is visible, then the other
// objects by visible area, largest first (ties to the lower label); with or without pushing.
#include <algorithm>

#include "search_policies.h"

namespace mechsearch::search {
namespace {

class LargestFirstSearch final : public SearchPolicy {
 public:
  explicit LargestFirstSearch(bool pushing) : pushing_(pushing) {}
  bool pushes() const override { return pushing_; }
  std::vector<int> Prioritize(const Observation& obs, Rng& /*rng*/) const override {
    return LargestFirstOrder(obs);
  }

 private:
  bool pushing_;
};

}  // namespace

std::vector<int> LargestFirstOrder(const Observation& obs) {
  // visible labels by area, largest first (ties to the lower label)
  const std::vector<int> area = obs.LabelAreas();
  std::vector<int> labels;
  for (size_t l = 1; l < area.size(); ++l) {
    if (area[l]) labels.push_back(static_cast<int>(l));
  }
  std::stable_sort(labels.begin(), labels.end(), [&](int a, int b) {
    return area[static_cast<size_t>(a)] > area[static_cast<size_t>(b)];
  });
  TargetFirst(labels, obs.target_label);
  return labels;
}

std::unique_ptr<SearchPolicy> MakeLargestFirst() {
  return std::make_unique<LargestFirstSearch>(false);
}
std::unique_ptr<SearchPolicy> MakeLargestFirstPushing() {
  return std::make_unique<LargestFirstSearch>(true);
}

}  // namespace mechsearch::search
