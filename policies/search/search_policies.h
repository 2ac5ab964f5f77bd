// The factories of the registered search policies, one per file in this folder.
#pragma once

#include <map>
#include <memory>

#include "mechsearch/policies/search_policy.h"

namespace mechsearch::search {

// shuffles labels [first, end) of `labels` with rng (Fisher-Yates, platform independent)
void Shuffle(std::vector<int>& labels, size_t first, Rng& rng);
// moves the target's label (if visible) to the front, keeping the others' order
void TargetFirst(std::vector<int>& labels, int target_label);
// whether grasp `a` (planned after `over` on the same object) is executed in its place, under
// the configured preference and the object's threshold
bool Preferred(const Action& a, const Action& over, double threshold, GraspPreference preference);
// Largest-First's order: the visible target, then the others by visible area, largest first
// (ties to the lower label)
std::vector<int> LargestFirstOrder(const Observation& obs);
// Largest-First + Memory's rule: grasps that failed since the last action that changed the
// scene (a grasp that got its object out, or an executed push), counted by the label their
// grasp point falls on now
std::map<int, int> RecentFailures(const Observation& obs);
// reorders labels so that objects with recent failures wait, the fewer the sooner (stable)
void FailedGraspsWait(std::vector<int>& labels, const Observation& obs);

std::unique_ptr<SearchPolicy> MakeRandom();
std::unique_ptr<SearchPolicy> MakePreemptedRandom();
std::unique_ptr<SearchPolicy> MakePreemptedRandomPushing();
std::unique_ptr<SearchPolicy> MakeLargestFirst();
std::unique_ptr<SearchPolicy> MakeLargestFirstPushing();
// beyond the seed (issue 16): Largest-First that does not repeat a failed grasp at once
std::unique_ptr<SearchPolicy> MakeLargestFirstMemory();
std::unique_ptr<SearchPolicy> MakeLargestFirstMemoryPushing();
// beyond the seed (issue 16): what lies on the visible target first, with the memory rule
std::unique_ptr<SearchPolicy> MakeOccludersFirst();
std::unique_ptr<SearchPolicy> MakeOccludersFirstPushing();

}  // namespace mechsearch::search
