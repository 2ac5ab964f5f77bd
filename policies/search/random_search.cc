// Random Search (seed V-1): every visible object in random order, the target included,
// with no preference for it; grasps only.
#include "search_policies.h"

namespace mechsearch::search {
namespace {

class RandomSearch final : public SearchPolicy {
 public:
  bool pushes() const override { return false; }
  std::vector<int> Prioritize(const Observation& obs, Rng& rng) const override {
    std::vector<int> labels = obs.Labels();
    Shuffle(labels, 0, rng);
    return labels;
  }
};

}  // namespace

std::unique_ptr<SearchPolicy> MakeRandom() { return std::make_unique<RandomSearch>(); }

}  // namespace mechsearch::search
