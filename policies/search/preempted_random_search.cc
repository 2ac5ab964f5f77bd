// Preempted Random Search (seed V-2): the target first when it is visible, then the other
// objects in random order; with or without pushing.
#include "search_policies.h"

namespace mechsearch::search {
namespace {

class PreemptedRandomSearch final : public SearchPolicy {
 public:
  explicit PreemptedRandomSearch(bool pushing) : pushing_(pushing) {}
  bool pushes() const override { return pushing_; }
  std::vector<int> Prioritize(const Observation& obs, Rng& rng) const override {
    std::vector<int> labels = obs.Labels();
    TargetFirst(labels, obs.target_label);
    Shuffle(labels,
            obs.target_label > 0 && !labels.empty() && labels[0] == obs.target_label ? 1 : 0, rng);
    return labels;
  }

 private:
  bool pushing_;
};

}  // namespace

std::unique_ptr<SearchPolicy> MakePreemptedRandom() {
  return std::make_unique<PreemptedRandomSearch>(false);
}
std::unique_ptr<SearchPolicy> MakePreemptedRandomPushing() {
  return std::make_unique<PreemptedRandomSearch>(true);
}

}  // namespace mechsearch::search
