// What the report's files share and the library keeps to itself: text formatting, policy
// titles and the seed's findings.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mechsearch/base/io.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/report/report.h"

namespace mechsearch::report_internal {

// printf-style formatting of up to three numbers
inline std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

// the built-in registry's entry of a policy; null for a policy of a program's own
inline const SearchPolicyEntry* EntryOf(const std::string& name) {
  for (const SearchPolicyEntry& e : SearchPolicies()) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

inline std::string TitleOf(const std::string& name) {
  const SearchPolicyEntry* e = EntryOf(name);
  return e ? e->title : name;
}

// FNV-1a of a name: a seed that is the same on every platform and in every run
inline uint64_t StableHash(const std::string& name) { return Fnv1a(name); }

// "85.2% [82.9, 87.3]": a rate with its interval, in percent
inline std::string RateText(double rate, const Interval& ci) {
  return Fmt("%.1f%% [%.1f, %.1f]", 100 * rate, 100 * ci.low, 100 * ci.high);
}

// the seed's human supervisor choosing the actions on the physical robot (section VI, its own
// heaps): the reference the issue-16 policies are measured against
inline constexpr const char* kHumanTitle = "Human supervisor (seed, physical robot, its own heaps)";
inline constexpr double kHumanSuccess = 0.98, kHumanMeanActions = 3.06;

// the plots (figures.cc): Fig. 4A of one run, of two runs side by side on one scale, and
// Fig. 4B at heap size n
void DrawFig4a(const StudyReport& r, const std::filesystem::path& file);
void DrawFig4aBoth(const StudyReport& a, const StudyReport& b, const std::filesystem::path& file);
void DrawFig4b(const StudyReport& r, int n, const std::filesystem::path& file);

// two runs of the same heaps side by side (side_by_side.cc): two perceptions, or two
// simulator modes beside the seed; same_heaps is the first run on the second's heaps
std::string PerceptionComparison(const StudyReport& r, const StudyReport* compare,
                                 const StudyReport* same_heaps);
std::string SimulatorComparison(const StudyReport& r, const StudyReport* compare,
                                const StudyReport* same_heaps);

// the seed's findings on its five policies, each decided by the 95% intervals of our figures
// (replaces report.findings)
void CheckFindings(StudyReport& report);

}  // namespace mechsearch::report_internal
