#include "mechsearch/report/compare.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "internal.h"
#include "mechsearch/base/io.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using report_internal::Fmt;
using report_internal::RateText;

// (N, heap index, policy) -> trial, over one side's folders
using Side = std::map<std::tuple<int, int, std::string>, TrialRecord>;

Side LoadSide(const std::vector<fs::path>& folders, std::vector<std::string>& policy_order) {
  if (folders.empty()) throw std::invalid_argument("a side of the comparison has no run folder");
  Side side;
  std::map<std::tuple<int, int, std::string>, fs::path> where;
  for (const fs::path& dir : folders) {
    if (!fs::is_regular_file(dir / "trials.jsonl"))
      throw std::invalid_argument((dir / "trials.jsonl").string() +
                                  ": no trials (not a study run)");
    for (TrialRecord& t : ReadTrials(dir / "trials.jsonl")) {
      if (t.end == TrialEnd::kHeapFailed) continue;
      const auto key = std::tuple(t.num_objects, t.heap_index, t.policy);
      if (side.count(key))
        throw std::invalid_argument(
            dir.string() + ": " + t.policy + " on heap " + std::to_string(t.heap_index) +
            " at N = " + std::to_string(t.num_objects) + " is also in " + where.at(key).string());
      if (std::find(policy_order.begin(), policy_order.end(), t.policy) == policy_order.end())
        policy_order.push_back(t.policy);
      where[key] = dir;
      side.emplace(key, std::move(t));
    }
  }
  return side;
}

// the trials of one policy at one size, by heap index
std::map<int, const TrialRecord*> Cell(const Side& side, int n, const std::string& policy) {
  std::map<int, const TrialRecord*> cell;
  for (const auto& [key, t] : side) {
    if (std::get<0>(key) == n && std::get<2>(key) == policy) cell[std::get<1>(key)] = &t;
  }
  return cell;
}

CompareSide Summarize(const std::string& policy, const std::vector<const TrialRecord*>& trials,
                      double confidence) {
  CompareSide s;
  s.policy = policy;
  s.trials = static_cast<long>(trials.size());
  std::vector<double> actions;
  for (const TrialRecord* t : trials) {
    if (t->success) ++s.successes, actions.push_back(t->num_actions());
  }
  s.success_rate = s.trials ? static_cast<double>(s.successes) / s.trials : 0;
  s.success_ci = ExactInterval(s.successes, s.trials, confidence);
  s.actions = EstimateMean(actions, confidence);
  return s;
}

// one row: policy pa of side a against pb of side b at size n, over their shared heaps
ComparisonRow CompareCell(const Side& a, const Side& b, int n, const std::string& pa,
                          const std::string& pb, double confidence) {
  const auto ca = Cell(a, n, pa), cb = Cell(b, n, pb);
  ComparisonRow row;
  row.num_objects = n;
  std::vector<const TrialRecord*> ta, tb;
  std::vector<char> sa, sb;
  std::vector<double> aa, ab;
  for (const auto& [heap, t] : ca) {
    const auto it = cb.find(heap);
    if (it == cb.end()) continue;
    if (t->heap_seed != it->second->heap_seed)
      throw std::invalid_argument("heap " + std::to_string(heap) + " at N = " + std::to_string(n) +
                                  " was made from another seed on the two sides: not the same "
                                  "heaps");
    ta.push_back(t), tb.push_back(it->second);
    sa.push_back(t->success), sb.push_back(it->second->success);
    if (t->success && it->second->success)
      aa.push_back(t->num_actions()), ab.push_back(it->second->num_actions());
    row.identical += pa == pb && TrialOutcomeJson(*t) == TrialOutcomeJson(*it->second);
  }
  row.a = Summarize(pa, ta, confidence), row.b = Summarize(pb, tb, confidence);
  row.success = PairedRateDifference(sa, sb, confidence);
  row.both_solve = static_cast<long>(aa.size());
  row.actions = PairedDifference(aa, ab, confidence);
  row.actions_a_on_both = EstimateMean(aa).mean, row.actions_b_on_both = EstimateMean(ab).mean;
  row.within_noise = WithinNoise(row.success) && WithinNoise(row.actions);
  return row;
}

// the leaves where two JSON values differ, "path: a against b"
void Differences(const nlohmann::json& a, const nlohmann::json& b, const std::string& path,
                 std::vector<std::string>& out) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items())
      Differences(value, b.contains(key) ? b.at(key) : nlohmann::json(), path + "." + key, out);
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) Differences(nlohmann::json(), value, path + "." + key, out);
    }
    return;
  }
  if (a != b) out.push_back(path.substr(1) + ": " + a.dump() + " against " + b.dump());
}

// a run folder's configuration and code version, null when it has no readable run.json
nlohmann::json IdentityOf(const fs::path& dir) {
  try {
    const nlohmann::json m = ReadRunManifest(dir).recorded;
    return {{"config", m.value("config", nlohmann::json())},
            {"code_version", m.value("code_version", nlohmann::json())}};
  } catch (const std::exception&) {
    return nullptr;
  }
}

nlohmann::json SideJson(const CompareSide& s) {
  return {{"policy", s.policy},
          {"trials", s.trials},
          {"successes", s.successes},
          {"success_rate", s.success_rate},
          {"success_ci", {s.success_ci.low, s.success_ci.high}},
          {"mean_actions", s.actions.mean},
          {"se_actions", s.actions.se},
          {"actions_ci", {s.actions.ci.low, s.actions.ci.high}}};
}

nlohmann::json DifferenceJson(const DifferenceEstimate& d) {
  return {{"n", d.n},
          {"difference", d.difference},
          {"se", d.se},
          {"ci", {d.ci.low, d.ci.high}},
          {"p_value", d.p_value}};
}

}  // namespace

ComparisonResult CompareStudies(const CompareConfig& c) {
  std::vector<std::string> order_a, order_b;
  const Side a = LoadSide(c.a, order_a), b = LoadSide(c.b, order_b);
  std::vector<int> sizes;
  for (const auto& [key, t] : b) {
    if (std::find(sizes.begin(), sizes.end(), std::get<0>(key)) == sizes.end())
      sizes.push_back(std::get<0>(key));
  }
  std::sort(sizes.begin(), sizes.end());
  ComparisonResult r;
  r.confidence = c.confidence;
  for (int n : sizes) {
    for (const std::string& pb : order_b) {
      const std::string pa = c.baseline.empty() ? pb : c.baseline;
      if (!c.baseline.empty() && pb == c.baseline && c.a == c.b) continue;  // itself
      ComparisonRow row = CompareCell(a, b, n, pa, pb, c.confidence);
      if (row.a.trials == 0) continue;
      r.shared_trials += row.a.trials;
      r.identical_trials += row.identical;
      r.rows.push_back(std::move(row));
    }
  }
  if (r.rows.empty())
    throw std::invalid_argument("the two sides share no trial (heap size, heap and " +
                                std::string(c.baseline.empty() ? "policy" : "baseline") + ")");
  Differences(IdentityOf(c.a.front()), IdentityOf(c.b.front()), "", r.differences);
  return r;
}

nlohmann::json ComparisonToJson(const ComparisonResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ComparisonRow& row : r.rows) {
    rows.push_back({{"num_objects", row.num_objects},
                    {"a", SideJson(row.a)},
                    {"b", SideJson(row.b)},
                    {"success_difference", DifferenceJson(row.success)},
                    {"both_solve", row.both_solve},
                    {"mean_actions_a_on_both", row.actions_a_on_both},
                    {"mean_actions_b_on_both", row.actions_b_on_both},
                    {"actions_difference", DifferenceJson(row.actions)},
                    {"within_noise", row.within_noise},
                    {"identical", row.identical}});
  }
  return {{"confidence", r.confidence},
          {"differences", r.differences},
          {"shared_trials", r.shared_trials},
          {"identical_trials", r.identical_trials},
          {"rows", rows}};
}

std::string FormatComparison(const ComparisonResult& r) {
  const std::string level = Fmt("%.0f%%", 100 * r.confidence);
  std::string md = "| N | a | b | heaps | a success | b success | success b - a (points) [" +
                   level +
                   "] | p (McNemar) | heaps both solve | a actions there | b actions there | "
                   "actions b - a [" +
                   level + "] | p (paired t) | within noise |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ComparisonRow& row : r.rows) {
    md += "| " + std::to_string(row.num_objects) + " | " + row.a.policy + " | " + row.b.policy +
          " | " + std::to_string(row.a.trials) + " | " +
          RateText(row.a.success_rate, row.a.success_ci) + " | " +
          RateText(row.b.success_rate, row.b.success_ci) + " | " +
          Fmt("%+.1f [%+.1f, %+.1f]", 100 * row.success.difference, 100 * row.success.ci.low,
              100 * row.success.ci.high) +
          Fmt(" | %.3g | ", row.success.p_value) + std::to_string(row.both_solve) +
          Fmt(" | %.2f | %.2f | ", row.actions_a_on_both, row.actions_b_on_both) +
          Fmt("%+.2f [%+.2f, %+.2f]", row.actions.difference, row.actions.ci.low,
              row.actions.ci.high) +
          Fmt(" | %.3g | ", row.actions.p_value) + (row.within_noise ? "yes" : "no") + " |\n";
  }
  md += Fmt("\n%.0f trials on shared heaps, %.0f identical action for action (timings aside)\n",
            static_cast<double>(r.shared_trials), static_cast<double>(r.identical_trials));
  md += r.differences.empty() ? std::string("the runs' configurations and code are the same\n")
                              : "where the runs' configurations or code differ:\n";
  for (const std::string& d : r.differences) md += "- " + d + "\n";
  return md;
}

}  // namespace mechsearch
