// The registry of search policies. To add one: a file in this folder with its class and
// factory, the factory's declaration in search_policies.h, and one line in the table below.
#include <stdexcept>

#include "search_policies.h"

namespace mechsearch {

const std::vector<SearchPolicyEntry>& SearchPolicies() {
  static const std::vector<SearchPolicyEntry> kPolicies = {
      {"random", "Random", search::MakeRandom},
      {"preempted-random", "Preempted Random", search::MakePreemptedRandom},
      {"preempted-random-push", "Preempted Random + Pushing", search::MakePreemptedRandomPushing},
      {"largest-first", "Largest-First", search::MakeLargestFirst},
      {"largest-first-push", "Largest-First + Pushing", search::MakeLargestFirstPushing},
  };
  return kPolicies;
}

const SearchPolicyEntry& FindSearchPolicy(const std::string& name) {
  std::string known;
  for (const SearchPolicyEntry& e : SearchPolicies()) {
    if (name == e.name) return e;
    known += (known.empty() ? "" : ", ") + std::string(e.name);
  }
  throw std::invalid_argument("unknown policy '" + name + "' (known: " + known + ", or all)");
}

std::unique_ptr<SearchPolicy> MakeSearchPolicy(const std::string& name) { return FindSearchPolicy(name).make(); }

std::vector<std::string> ExpandPolicyNames(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  auto add = [&](const std::string& n) {
    for (const std::string& have : out) {
      if (have == n) return;
    }
    out.push_back(n);
  };
  for (const std::string& n : names) {
    if (n == "all") {
      for (const SearchPolicyEntry& e : SearchPolicies()) add(e.name);
    } else {
      add(FindSearchPolicy(n).name);
    }
  }
  if (out.empty()) throw std::invalid_argument("no policy given (known: all, or a list of names)");
  return out;
}

}  // namespace mechsearch
