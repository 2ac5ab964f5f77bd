#include "mechsearch/report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "internal.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/base/random.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/report/plot.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using namespace report_internal;  // the page's sections and figures

}  // namespace

const std::vector<SeedRow>& SeedSimulationTables() {
  // Danielczuk et al., Mechanical Search, appendix Tables I and II (simulation, N = 15)
  static const std::vector<SeedRow> kRows = {
      {"Random", 0.888, 11.26, 0.15, 7015, 4467, 0},
      {"Preempted Random", 0.897, 8.55, 0.16, 6168, 2870, 0},
      {"Preempted Random + Pushing", 0.943, 8.87, 0.15, 6180, 2825, 274},
      {"Largest-First", 0.903, 6.35, 0.14, 5266, 1718, 0},
      {"Largest-First + Pushing", 0.933, 6.51, 0.14, 5116, 1706, 259},
  };
  return kRows;
}

const PolicyStats* StudyReport::Find(const std::string& policy, int n) const {
  for (const PolicyStats& s : stats) {
    if (s.policy == policy && s.num_objects == n) return &s;
  }
  return nullptr;
}

namespace {

// a cell's rate and mean with their intervals; the bootstrap's seed is the cell's own
void SummarizeCell(PolicyStats& s) {
  std::sort(s.success_actions.begin(), s.success_actions.end());
  std::sort(s.outcomes.begin(), s.outcomes.end(), [](const TrialOutcome& a, const TrialOutcome& b) {
    return a.heap_index < b.heap_index;
  });
  s.success_rate = s.trials ? static_cast<double>(s.successes) / s.trials : 0.0;
  s.success_ci = ExactInterval(s.successes, s.trials);
  const std::vector<double> actions(s.success_actions.begin(), s.success_actions.end());
  const MeanEstimate m = EstimateMean(actions);
  s.mean_actions = m.mean, s.se_actions = m.se;
  s.actions_ci = BootstrapMeanInterval(
      actions, 2000, DeriveSeed(report_internal::StableHash(s.policy), s.num_objects));
}

// one trial into its cell and the report's counts
void CountTrial(const TrialRecord& t, PolicyStats& s, StudyReport& r) {
  ++s.trials;
  ++s.ends[TrialEndName(t.end)];
  r.sim_errors += t.end == TrialEnd::kSimError;
  r.spin_limited += t.spin_limited;
  r.views_target_visible += t.views_target_visible;
  r.views_target_recognised += t.views_target_recognised;
  r.views_wrong_target += t.views_wrong_target;
  r.views_target_missed += t.views_target_missed;
  if (t.success) {
    ++s.successes;
    s.success_actions.push_back(t.num_actions());
  }
  TrialOutcome o{t.heap_index, t.success, t.num_actions()};
  for (const ActionRecord& a : t.actions) {
    o.suction += a.primitive == Primitive::kSuction;
    o.jaw += a.primitive == Primitive::kParallelJaw;
    o.push += a.primitive == Primitive::kPush;
  }
  s.suction += o.suction, s.jaw += o.jaw, s.push += o.push;
  s.outcomes.push_back(o);
}

// the invocations: wall time, workers, code versions, from sessions.jsonl and, for one still
// running (or killed and not yet resumed), session.json up to its last heartbeat
void ReadSessions(const fs::path& dir, StudyReport& r) {
  std::error_code ec;
  std::set<std::string> versions;
  std::set<int> workers;
  auto add = [&](const nlohmann::json& j, bool finished) {
    r.wall_s += j.at("wall_s").get<double>();
    ++r.sessions;
    if (!finished)
      versions.insert(j.value("code_version", ""));
    else if (j.contains("code_version"))
      versions.insert(j["code_version"].get<std::string>());
    workers.insert(j.at("workers").get<int>());
  };
  if (fs::exists(dir / "sessions.jsonl", ec)) {
    std::istringstream lines(ReadFile(dir / "sessions.jsonl"));
    std::string line;
    while (std::getline(lines, line)) {
      if (line.empty()) continue;
      try {
        add(ParseJson(line), true);
      } catch (const std::exception&) {
        // a torn line of a killed invocation carries no figures
      }
    }
  }
  if (fs::exists(dir / "session.json", ec)) {
    try {
      add(ParseJson(ReadFile(dir / "session.json")), false);
    } catch (const std::exception&) {
    }
  }
  // a folder without its invocations still names the code that made it
  if (versions.empty() && !r.run.code_version.empty()) versions.insert(r.run.code_version);
  r.code_versions.assign(versions.begin(), versions.end());
  r.workers.assign(workers.begin(), workers.end());
}

}  // namespace

StudyReport SummarizeStudy(const fs::path& dir, const std::set<std::pair<int, int>>* only_heaps) {
  StudyReport r;
  // run.json, whatever layout wrote it (study/run_manifest.h)
  r.run = ReadRunManifest(dir);
  r.policies = r.run.policies;
  r.sizes = r.run.sizes;
  r.perception = r.run.perception;
  r.simulator = r.run.simulator;
  // the shard's trials: units (heap, size) index, index + count, ... (an uneven split too)
  r.trials_expected =
      ShardTrialCount(r.run.heaps, static_cast<int>(r.sizes.size()),
                      static_cast<int>(r.policies.size()), r.run.shard_index, r.run.shard_count);
  std::vector<TrialRecord> trials = ReadTrials(dir / "trials.jsonl");
  SortTrials(trials, r.policies);
  std::set<std::tuple<int, int>> failed_heaps;
  for (const std::string& p : r.policies) {
    for (int n : r.sizes) {
      PolicyStats s;
      s.policy = p;
      s.title = TitleOf(p);
      s.num_objects = n;
      r.stats.push_back(s);
    }
  }
  for (const TrialRecord& t : trials) {
    if (only_heaps && !only_heaps->count({t.num_objects, t.heap_index})) continue;
    ++r.trials_present;
    r.heaps.insert({t.num_objects, t.heap_index});
    r.heap_seeds[{t.num_objects, t.heap_index}] = t.heap_seed;
    auto it = std::find_if(r.stats.begin(), r.stats.end(), [&](const PolicyStats& s) {
      return s.policy == t.policy && s.num_objects == t.num_objects;
    });
    if (it == r.stats.end()) continue;
    if (t.end == TrialEnd::kHeapFailed) {
      failed_heaps.insert({t.num_objects, t.heap_index});
      continue;
    }
    CountTrial(t, *it, r);
  }
  r.heaps_failed = static_cast<int>(failed_heaps.size());
  for (PolicyStats& s : r.stats) SummarizeCell(s);
  ReadSessions(dir, r);
  report_internal::CheckFindings(r);
  return r;
}

namespace {

// the keys set by only one of two configurations; throws for a key both set differently
void CompareConfigs(const nlohmann::json& a, const nlohmann::json& b, const std::string& path,
                    std::vector<std::string>& only_one) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (b.contains(key))
        CompareConfigs(value, b.at(key), path + "." + key, only_one);
      else
        only_one.push_back(path + "." + key + " (only in the first run: " + value.dump() + ")");
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key))
        only_one.push_back(path + "." + key + " (only in the added run: " + value.dump() + ")");
    }
    return;
  }
  if (a != b)
    throw std::invalid_argument("configuration " + path + " differs: " + a.dump() + " against " +
                                b.dump());
}

// `other` ran the same heaps as `r`: its sizes among r's, the same seed per heap, the same
// manifest study fields, simulator and perception; throws std::invalid_argument saying where not
void CheckSameHeaps(const StudyReport& r, const StudyReport& other) {
  for (int n : other.sizes) {
    if (std::find(r.sizes.begin(), r.sizes.end(), n) == r.sizes.end())
      throw std::invalid_argument("heap size " + std::to_string(n) + " is not in the first run");
  }
  for (const auto& [heap, seed] : other.heap_seeds) {
    const auto it = r.heap_seeds.find(heap);
    if (it != r.heap_seeds.end() && it->second != seed)
      throw std::invalid_argument("heap " + std::to_string(heap.second) + " at N = " +
                                  std::to_string(heap.first) + " was made from another seed");
  }
  for (const char* key : {"heaps", "seed", "shard", "objects"}) {
    const nlohmann::json a = r.run.recorded.value(key, nlohmann::json()),
                         b = other.run.recorded.value(key, nlohmann::json());
    if (a != b)
      throw std::invalid_argument(std::string("not the same heaps: ") + key + " is " + a.dump() +
                                  " against " + b.dump());
  }
  if (r.simulator != other.simulator)
    throw std::invalid_argument("simulator " + r.simulator + " against " + other.simulator);
  if (r.perception != other.perception)
    throw std::invalid_argument("perception " + r.perception + " against " + other.perception);
}

}  // namespace

std::vector<std::string> AddPoliciesOf(StudyReport& r, const StudyReport& other) {
  CheckSameHeaps(r, other);
  std::vector<std::string> lines;
  CompareConfigs(r.run.recorded.value("config", nlohmann::json::object()),
                 other.run.recorded.value("config", nlohmann::json::object()), "config", lines);
  // a policy may be in both runs at other heap sizes, never at the same one
  int replaced = 0;
  for (const PolicyStats& s : other.stats) {
    const PolicyStats* mine = r.Find(s.policy, s.num_objects);
    if (!mine) continue;
    if (mine->trials > 0 && s.trials > 0)
      throw std::invalid_argument("policy " + s.policy +
                                  " at N = " + std::to_string(s.num_objects) + " is in both runs");
    ++replaced;  // one of the two is empty: it was expected by both
  }
  // the other's policies, trials and invocations join this report's
  for (const std::string& p : other.policies) {
    if (std::find(r.policies.begin(), r.policies.end(), p) == r.policies.end())
      r.policies.push_back(p);
  }
  for (const PolicyStats& s : other.stats) {
    const auto mine = std::find_if(r.stats.begin(), r.stats.end(), [&](const PolicyStats& m) {
      return m.policy == s.policy && m.num_objects == s.num_objects;
    });
    if (mine == r.stats.end())
      r.stats.push_back(s);
    else if (s.trials > 0)
      *mine = s;  // this run's entry was empty: the other run has the trials
  }
  // listed by policy, then by size
  auto rank = [&](const PolicyStats& s) {
    return std::pair(std::find(r.policies.begin(), r.policies.end(), s.policy) - r.policies.begin(),
                     std::find(r.sizes.begin(), r.sizes.end(), s.num_objects) - r.sizes.begin());
  };
  std::stable_sort(r.stats.begin(), r.stats.end(),
                   [&](const PolicyStats& a, const PolicyStats& b) { return rank(a) < rank(b); });
  r.trials_present += other.trials_present;
  // the replaced entries were expected by both runs
  r.trials_expected += other.trials_expected - replaced * r.run.heaps / r.run.shard_count;
  r.heaps_failed = std::max(r.heaps_failed, other.heaps_failed);
  r.sim_errors += other.sim_errors;
  r.spin_limited += other.spin_limited;
  r.views_target_visible += other.views_target_visible;
  r.views_target_recognised += other.views_target_recognised;
  r.views_wrong_target += other.views_wrong_target;
  r.views_target_missed += other.views_target_missed;
  r.wall_s += other.wall_s;
  r.sessions += other.sessions;
  std::set<std::string> versions(r.code_versions.begin(), r.code_versions.end());
  versions.insert(other.code_versions.begin(), other.code_versions.end());
  r.code_versions.assign(versions.begin(), versions.end());
  std::set<int> workers(r.workers.begin(), r.workers.end());
  workers.insert(other.workers.begin(), other.workers.end());
  r.workers.assign(workers.begin(), workers.end());
  r.heaps.insert(other.heaps.begin(), other.heaps.end());
  r.heap_seeds.insert(other.heap_seeds.begin(), other.heap_seeds.end());
  r.run.policies = r.policies;
  r.run.recorded["policies"] = r.policies;
  report_internal::CheckFindings(r);
  std::string versions_of_other;
  for (const std::string& v : other.code_versions)
    versions_of_other += (versions_of_other.empty() ? "`" : ", `") + v + "`";
  lines.insert(lines.begin(), "its code: " + versions_of_other);
  return lines;
}

std::string FormatTableI(const StudyReport& r) {
  std::string out;
  char line[320];
  std::snprintf(line, sizeof(line), "%-28s %4s %7s %23s %30s  %s\n", "policy", "N", "trials",
                "success [95% interval]", "mean actions +- SE [95%]",
                "failures (no action / push limit / target removed / step limit / sim error / "
                "wrong target)");
  out += line;
  for (const PolicyStats& s : r.stats) {
    auto end = [&](const char* e) { return s.ends.count(e) ? s.ends.at(e) : 0; };
    const std::string rate = RateText(s.success_rate, s.success_ci);
    const std::string mean = s.successes
                                 ? Fmt("%.2f +- %.2f", s.mean_actions, s.se_actions) +
                                       Fmt(" [%.2f, %.2f]", s.actions_ci.low, s.actions_ci.high)
                                 : std::string("-");
    std::snprintf(line, sizeof(line), "%-28s %4d %7d %23s %30s  %d / %d / %d / %d / %d / %d\n",
                  s.title.c_str(), s.num_objects, s.trials, rate.c_str(), mean.c_str(),
                  end("no_action"), end("push_limit"), end("target_removed"), end("step_limit"),
                  end("sim_error"), end("wrong_target"));
    out += line;
  }
  return out;
}

std::string FormatFindings(const StudyReport& r) {
  std::string out;
  int undecided = 0, decided_by_1000 = 0;
  for (const Finding& f : r.findings) {
    out += "  [" + std::string(VerdictName(f.verdict)) + "] " + f.claim;
    if (f.verdict == Verdict::kCannotTell) {
      ++undecided;
      if (f.heaps_to_decide > 0) {
        out += Fmt(" (about %.0f heaps per policy and size would decide it)",
                   static_cast<double>(f.heaps_to_decide));
        decided_by_1000 += f.heaps_to_decide <= 1000;
      } else if (f.heaps_to_decide == kNeverDecided) {
        out += " (the difference measured is none: no number of heaps would decide it)";
      } else if (f.heaps_to_decide == kBeyondHeaps) {
        out += " (more than 10^7 heaps per policy and size would)";
      } else {
        out += " (too few successes per cell to say how many heaps would)";
      }
    }
    out += "\n";
  }
  int most_trials = 0;
  for (const PolicyStats& s : r.stats) most_trials = std::max(most_trials, s.trials);
  if (undecided > 0) {
    out += Fmt("  %.0f of %.0f findings cannot be told from these trials", undecided,
               static_cast<double>(r.findings.size()));
    out += most_trials < 1000
               ? Fmt("; --heaps 1000 would decide %.0f of them if the figures stayed as measured\n",
                     decided_by_1000)
               : std::string("\n");
  }
  return out;
}

double PolicyStats::SolvedWithin(int k) const {
  if (trials <= 0) return 0;
  const auto end = std::upper_bound(success_actions.begin(), success_actions.end(), k);
  return static_cast<double>(end - success_actions.begin()) / trials;
}

}  // namespace mechsearch
