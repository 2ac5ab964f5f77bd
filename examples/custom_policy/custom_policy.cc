// A sixth search policy from outside mechsearch: Smallest-First (the target first when it
// is visible, then the other objects by visible area, smallest first), registered in a copy
// of the built-in registry and run against Largest-First on the same heaps.
//
// usage: custom_policy OUT_DIR [OBJECT_SET_DIR]
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mechsearch/models/object_set.h"
#include "mechsearch/models/procedural.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/study/study.h"

namespace {

namespace fs = std::filesystem;
using mechsearch::Observation;
using mechsearch::Rng;
using mechsearch::SearchPolicy;

// the policy: stateless, so one instance may serve every thread
class SmallestFirstSearch final : public SearchPolicy {
 public:
  bool pushes() const override { return false; }
  std::vector<int> Prioritize(const Observation& obs, Rng& /*rng*/) const override {
    // every visible label (area above zero)
    const std::vector<int> area = obs.LabelAreas();
    std::vector<int> labels;
    for (size_t label = 1; label < area.size(); ++label) {
      if (area[label] > 0) labels.push_back(static_cast<int>(label));
    }
    // the target first, then by area, smallest first (ties to the lower label)
    auto rank = [&](int label) {
      return std::make_pair(label != obs.target_label, area[static_cast<size_t>(label)]);
    };
    std::stable_sort(labels.begin(), labels.end(), [&](int a, int b) { return rank(a) < rank(b); });
    return labels;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s OUT_DIR [OBJECT_SET_DIR]\n", argv[0]);
    return 2;
  }
  try {
    // the given object set, or the built-in one (generated into the user cache on first use)
    const fs::path out_dir = argv[1];
    const mechsearch::ObjectSet objects = mechsearch::ObjectSet::Open(
        argc > 2 ? fs::path(argv[2]) : mechsearch::BuiltinObjectSetDir());

    // the built-in policies and ours, in this program's registry only
    mechsearch::PolicyRegistry registry = mechsearch::PolicyRegistry::Builtin();
    registry.Add({"smallest-first", "Smallest-First",
                  [] { return std::make_unique<SmallestFirstSearch>(); }});

    // a small study: both policies on the same two heaps of five objects
    mechsearch::BenchConfig config;
    config.policies = registry.Expand({"smallest-first", "largest-first"});
    config.sizes = {5};
    config.heaps = 2;
    config.workers = 2;
    // resume: a second run into the same folder only reports what is there
    const mechsearch::BenchResult result =
        mechsearch::RunBench(objects, config, out_dir, /*resume=*/true, {}, registry);
    std::printf("%d trials run, %d already there, %d heaps failed, %.1f s\n", result.trials_run,
                result.trials_skipped, result.heaps_failed, result.wall_s);

    // every trial of the folder
    int ours = 0;
    for (const mechsearch::TrialRecord& trial : mechsearch::ReadTrials(out_dir / "trials.jsonl")) {
      std::printf("%-16s N=%d heap %d: %s after %d actions (%s)\n", trial.policy.c_str(),
                  trial.num_objects, trial.heap_index, trial.success ? "success" : "failure",
                  trial.num_actions(), mechsearch::TrialEndName(trial.end));
      if (trial.policy == "smallest-first") ++ours;
    }
    if (ours == 0) {
      std::fprintf(stderr, "no trial of smallest-first in %s\n", out_dir.c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "custom_policy: %s\n", e.what());
    return 1;
  }
}
