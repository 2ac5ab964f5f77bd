// Two study runs compared on the heaps they share: per heap size and policy, the paired
// difference in success and in mean actions (on the heaps both solve), each with its interval
// and p-value, whether it is within noise, and how many trials are identical action for action.
// `mechsearch study compare`, Python's mechsearch.compare_studies and the report share it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/base/statistics.h"

namespace mechsearch {

// what to compare. Value type.
struct CompareConfig {
  // each side's run folders: several join into one side (other heaps, other policies); a
  // trial (heap size, heap, policy) in two folders of one side is an error
  std::vector<std::filesystem::path> a, b;
  // when set: every policy of side b against this policy of side a (e.g. a new policy against
  // Largest-First in the same run); else each policy against itself
  std::string baseline;
  double confidence = kConfidence;
};

// one side of a row over the shared heaps. Value type.
struct CompareSide {
  std::string policy;
  long trials = 0, successes = 0;
  double success_rate = 0;
  Interval success_ci;   // exact (Clopper-Pearson)
  MeanEstimate actions;  // over its successes
};

// one heap size and policy pair. Value type.
struct ComparisonRow {
  int num_objects = 0;
  CompareSide a, b;            // over the heaps both sides ran
  DifferenceEstimate success;  // b - a, paired over those heaps (McNemar's p)
  long both_solve = 0;         // heaps both sides solved
  double actions_a_on_both = 0, actions_b_on_both = 0;
  DifferenceEstimate actions;  // b - a over the heaps both solved (paired t test)
  bool within_noise = false;   // both differences within 2 standard errors
  long identical = 0;          // trials equal action for action, timings aside
};

// the comparison. Value type.
struct ComparisonResult {
  std::vector<ComparisonRow> rows;  // by heap size, then side b's policy order
  long shared_trials = 0, identical_trials = 0;
  double confidence = kConfidence;
  // where the first folders' run.json configurations (and code versions) differ, one
  // "key: a against b" each: what the comparison compares, named so nothing differs unseen
  std::vector<std::string> differences;
};

// reads both sides' trials and compares them; throws std::invalid_argument naming the folder
// for a folder that is not a run, a trial held twice by one side, a heap made from another
// seed on the two sides, or no shared trial
ComparisonResult CompareStudies(const CompareConfig& config);

// the figures as JSON (the CLI's --json, Python)
nlohmann::json ComparisonToJson(const ComparisonResult& result);

// the figures as a markdown table, one row per heap size and policy
std::string FormatComparison(const ComparisonResult& result);

}  // namespace mechsearch
