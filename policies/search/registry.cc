// The registry of search policies. To add a built-in one: a file in this folder with its
// class and factory, the factory's declaration in search_policies.h, and one line in
// Builtin() below. Other programs add theirs to a copy of Builtin().
#include <stdexcept>
#include <utility>

#include "search_policies.h"

namespace mechsearch {
namespace {

// the registry behind the free functions, made once and never changed
const PolicyRegistry& BuiltinRegistry() {
  static const PolicyRegistry registry = PolicyRegistry::Builtin();
  return registry;
}

}  // namespace

PolicyRegistry PolicyRegistry::Builtin() {
  PolicyRegistry registry;
  // the seed's (section V)
  registry.Add({"random", "Random", search::MakeRandom, true});
  registry.Add({"preempted-random", "Preempted Random", search::MakePreemptedRandom, true});
  registry.Add({"preempted-random-push", "Preempted Random + Pushing",
                search::MakePreemptedRandomPushing, true});
  registry.Add({"largest-first", "Largest-First", search::MakeLargestFirst, true});
  registry.Add(
      {"largest-first-push", "Largest-First + Pushing", search::MakeLargestFirstPushing, true});
  // beyond the seed (issue 16)
  registry.Add({"largest-first-memory", "Largest-First + Memory", search::MakeLargestFirstMemory});
  registry.Add({"largest-first-memory-push", "Largest-First + Memory + Pushing",
                search::MakeLargestFirstMemoryPushing});
  registry.Add({"occluders-first", "Occluders-First", search::MakeOccludersFirst});
  registry.Add(
      {"occluders-first-push", "Occluders-First + Pushing", search::MakeOccludersFirstPushing});
  return registry;
}

void PolicyRegistry::Add(SearchPolicyEntry entry) {
  if (entry.name.empty()) throw std::invalid_argument("a policy needs a name");
  if (entry.name == "all") throw std::invalid_argument("'all' is reserved: it names every policy");
  if (entry.name == "seed")
    throw std::invalid_argument("'seed' is reserved: it names the seed's five policies");
  if (!entry.make) throw std::invalid_argument("policy '" + entry.name + "' has no factory");
  for (const SearchPolicyEntry& e : entries_) {
    if (e.name == entry.name) {
      throw std::invalid_argument("policy '" + entry.name + "' is already registered");
    }
  }
  entries_.push_back(std::move(entry));
}

const SearchPolicyEntry& PolicyRegistry::Find(const std::string& name) const {
  std::string known;
  for (const SearchPolicyEntry& e : entries_) {
    if (name == e.name) return e;
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw std::invalid_argument("unknown policy '" + name + "' (known: " + known + ", or all, seed)");
}

std::unique_ptr<SearchPolicy> PolicyRegistry::Make(const std::string& name) const {
  return Find(name).make();
}

std::vector<std::string> PolicyRegistry::Expand(const std::vector<std::string>& names) const {
  std::vector<std::string> out;
  auto add = [&](const std::string& n) {
    for (const std::string& have : out) {
      if (have == n) return;
    }
    out.push_back(n);
  };
  for (const std::string& n : names) {
    if (n == "all" || n == "seed") {
      for (const SearchPolicyEntry& e : entries_) {
        if (n == "all" || e.seed) add(e.name);
      }
    } else {
      add(Find(n).name);
    }
  }
  if (out.empty())
    throw std::invalid_argument("no policy given (known: all, seed, or a list of names)");
  return out;
}

// the free functions: the built-in registry
const std::vector<SearchPolicyEntry>& SearchPolicies() { return BuiltinRegistry().entries(); }

const SearchPolicyEntry& FindSearchPolicy(const std::string& name) {
  return BuiltinRegistry().Find(name);
}

std::unique_ptr<SearchPolicy> MakeSearchPolicy(const std::string& name) {
  return BuiltinRegistry().Make(name);
}

std::vector<std::string> ExpandPolicyNames(const std::vector<std::string>& names) {
  return BuiltinRegistry().Expand(names);
}

}  // namespace mechsearch
