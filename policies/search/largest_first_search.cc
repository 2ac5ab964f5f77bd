// Largest-First Search (seed V-3): the target first when it is visible, then the other
// objects by visible area, largest first (ties to the lower label); with or without pushing.
#include <algorithm>
#include <map>

#include "search_policies.h"

namespace mechsearch::search {
namespace {

class LargestFirstSearch final : public SearchPolicy {
 public:
  explicit LargestFirstSearch(bool pushing) : pushing_(pushing) {}
  bool pushes() const override { return pushing_; }
  std::vector<int> Prioritize(const Observation& obs, Rng& /*rng*/) const override {
    // visible area of every label in one pass
    std::map<int, int> area;
    for (int r = 0; r < obs.labels.rows; ++r) {
      const uint16_t* row = obs.labels.ptr<uint16_t>(r);
      for (int c = 0; c < obs.labels.cols; ++c) {
        if (row[c]) ++area[row[c]];
      }
    }
    std::vector<int> labels;
    for (const auto& [label, pixels] : area) labels.push_back(label);
    std::stable_sort(labels.begin(), labels.end(), [&](int a, int b) { return area[a] > area[b]; });
    TargetFirst(labels, obs.target_label);
    return labels;
  }

 private:
  bool pushing_;
};

}  // namespace

std::unique_ptr<SearchPolicy> MakeLargestFirst() { return std::make_unique<LargestFirstSearch>(false); }
std::unique_ptr<SearchPolicy> MakeLargestFirstPushing() { return std::make_unique<LargestFirstSearch>(true); }

}  // namespace mechsearch::search
