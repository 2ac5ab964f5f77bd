// The study's report: the seed's Table I (success, mean actions), Table II (actions by
// primitive), the failure modes, Fig. 4 as PNG plots, and the seed's findings checked
// against our figures. Reads a bench run folder; writes a markdown page with its plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/base/statistics.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/study/run_manifest.h"

namespace mechsearch {

// one trial as the statistics see it. Value type.
struct TrialOutcome {
  int heap_index = 0;
  bool success = false;
  int actions = 0, suction = 0, jaw = 0, push = 0;
};

// one policy at one heap size. Value type.
struct PolicyStats {
  std::string policy, title;
  int num_objects = 0;
  int trials = 0;  // trials with a heap (heap failures excluded)
  int successes = 0;
  double success_rate = 0;
  Interval success_ci;                 // its exact (Clopper-Pearson) 95% interval
  double mean_actions = 0;             // over successes
  double se_actions = 0;               // standard error of that mean
  Interval actions_ci;                 // its 95% percentile bootstrap interval (seeded)
  std::map<std::string, int> ends;     // trials by how they ended
  int suction = 0, jaw = 0, push = 0;  // actions by primitive, all trials
  std::vector<int> success_actions;    // actions of each success, ascending
  std::vector<TrialOutcome> outcomes;  // every trial, by heap index
  // the share of trials solved within k actions (a fair measure when success rates differ)
  double SolvedWithin(int k) const;
};

// a claim of the seed and what our figures' 95% intervals say of it. Value type.
struct Finding {
  std::string claim;
  Verdict verdict = Verdict::kCannotTell;
  std::string evidence;
  // when it cannot tell: the heaps per policy and size that would decide it if the figures
  // stayed as measured (the largest over its undecided parts); kNeverDecided when no number
  // would (a difference measured as none), kBeyondHeaps past 10^7, 0 when it is decided or
  // the trials are too few to say
  long heaps_to_decide = 0;
};
inline constexpr long kNeverDecided = -1, kBeyondHeaps = -2;

// the seed's published simulation numbers (Tables I and II, 15-object heaps, 1000 trials)
struct SeedRow {
  const char* title;
  double success_rate, mean_actions, se_actions;
  int suction, jaw, push;
};
const std::vector<SeedRow>& SeedSimulationTables();

struct StudyReport {
  RunManifest run;                    // its run.json (with AddPoliciesOf: the policies of both)
  std::vector<std::string> policies;  // names, manifest order
  std::vector<int> sizes;
  std::vector<PolicyStats> stats;  // per policy and size
  int trials_present = 0, trials_expected = 0, heaps_failed = 0, sim_errors = 0;
  long spin_limited = 0;               // object-steps slowed by the angular-speed cap
  std::string perception = "oracle";   // the run's perception mode
  std::string simulator = "physical";  // the run's simulator mode (physical or seed)
  // RGB-D perception over all observations: target visible (ground truth), a mask taken for
  // the target, and that mask really another object
  long views_target_visible = 0, views_target_recognised = 0, views_wrong_target = 0,
       views_target_missed = 0;
  double wall_s = 0;  // all invocations together
  int sessions = 0;
  std::vector<std::string> code_versions;
  std::vector<int> workers;
  std::vector<Finding> findings;
  std::set<std::pair<int, int>> heaps;                 // (N, heap index) of the trials counted
  std::map<std::pair<int, int>, uint64_t> heap_seeds;  // and the seed each heap was made from

  const PolicyStats* Find(const std::string& policy, int n) const;
};

// reads DIR (run.json, trials.jsonl, sessions.jsonl) and computes everything; throws
// std::invalid_argument naming the file for a folder that is not a bench run
// only_heaps: when given, only trials on these (N, heap index) count (a like-for-like
// comparison with another run over fewer heaps)
StudyReport SummarizeStudy(const std::filesystem::path& run_dir,
                           const std::set<std::pair<int, int>>* only_heaps = nullptr);

// adds the policies of `other`, a run of the same heaps, to `report`: sizes among report's,
// the same heaps per size, seed, shards and object set, the same heap seeds wherever both
// have a trial, the same simulator and perception, and equal values wherever both
// configurations set a key. Returns, for the page's provenance, the keys that
// only one of the two sets (a run made before the key existed) and other's code versions.
// A policy may be in both runs at different heap sizes (e.g. one run per size). Throws
// std::invalid_argument naming what differs, or a policy both runs hold at the same size;
// `report` is left unchanged then.
std::vector<std::string> AddPoliciesOf(StudyReport& report, const StudyReport& other);

// Table I as text (the terminal's summary), with the 95% intervals
std::string FormatTableI(const StudyReport& report);

// the findings as text, one a line with its verdict, the heaps that would decide those that
// cannot be told, and one line on what 1000 heaps would decide
std::string FormatFindings(const StudyReport& report);

// writes out_dir/report.md, report.json, fig4a_mean_actions.png and fig4b_cumulative_nN.png.
// `provenance` lines (command, machine) go at the top of the page.
// `compare`, when given, is a second run of the same heaps (e.g. RGB-D perception against the
// oracle): its Table I goes beside this one's, with its perception failure causes.
// `same_heaps` is this run restricted to the heaps of `compare` (the side-by-side table's left
// half).
void WriteStudyReport(const StudyReport& report, const std::filesystem::path& out_dir,
                      const std::vector<std::string>& provenance,
                      const StudyReport* compare = nullptr,
                      const StudyReport* same_heaps = nullptr);

}  // namespace mechsearch
