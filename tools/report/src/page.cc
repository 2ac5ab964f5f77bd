// The report's page and files: its sections in order, the plots, report.md and report.json.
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

// how a trial can end, in the order the failure table lists them
const char* kEnds[] = {"no_action",  "push_limit", "target_removed",
                       "step_limit", "sim_error",  "wrong_target"};

// the page's head: where the figures come from
std::string ProvenanceSection(const StudyReport& r, const std::vector<std::string>& provenance) {
  const int heaps = r.run.heaps;
  std::string md;
  const size_t n = r.policies.size();
  md += "# Mechanical search: " +
        (n == 1 ? std::string("one policy") : std::to_string(n) + " policies") +
        " in simulation\n\n";
  for (const std::string& line : provenance) md += "- " + line + "\n";
  md += "- run: " + std::to_string(r.trials_present) + " of " + std::to_string(r.trials_expected) +
        " trials present (" + std::to_string(heaps) + " heaps per size and policy asked), " +
        std::to_string(r.heaps_failed) + " heaps failed to generate, " +
        std::to_string(r.sim_errors) + " trials ended by an unstable simulation step\n";
  if (r.trials_present < r.trials_expected) {
    md +=
        "- **partial**: the figures below are over the trials present; `mechsearch study run "
        "--resume` on the same folder "
        "completes the study\n";
  }
  if (r.sessions == 0) {
    md += "- wall time: not known (the folder keeps no sessions.jsonl)\n";
  } else {
    md += Fmt("- wall time %.0f s over ", r.wall_s) + std::to_string(r.sessions) +
          " invocation(s), workers ";
    for (size_t i = 0; i < r.workers.size(); ++i)
      md += (i ? ", " : "") + std::to_string(r.workers[i]);
    md +=
        Fmt("; throughput %.2f trials/s", r.wall_s > 0 ? r.trials_present / r.wall_s : 0.0) + "\n";
  }
  md += "- code: ";
  for (size_t i = 0; i < r.code_versions.size(); ++i)
    md += (i ? ", " : "") + std::string("`") + r.code_versions[i] + "`";
  const nlohmann::json& search = r.run.search;
  md += "\n- seed parameters: t_thresh = " + Fmt("%.2f", search.at("t_thresh").get<double>()) +
        ", t_high = " + Fmt("%.2f", search.at("t_high").get<double>()) + ", at most " +
        std::to_string(search.at("max_consecutive_pushes").get<int>()) + " consecutive pushes, " +
        std::to_string(search.at("actions_per_object").get<int>()) + "N actions\n";
  md += "- perception: " +
        std::string(r.perception == "rgbd"
                        ? "RGB-D (depth-only segmentation, RGB recognition of the target)"
                        : "oracle masks and target identity") +
        "; simulator: " +
        (r.simulator == "seed"
             ? "the seed's (full-state grasp planners on each object's grasp table, "
               "wrench-space rollouts; pushes planned on rendered depth and simulated)"
             : "physical (planners on rendered depth, grasps by the simulated cup and fingers)") +
        "\n\n";

  return md;
}

// the trials solved within 5 and 10 actions, with the seed's human supervisor for reference
std::string SolvedWithinTable(const StudyReport& r) {
  std::string md = "\n## Heaps solved within 5 and within 10 actions (share of all trials)\n\n";
  md += "| policy |";
  for (int n : r.sizes)
    md += " N=" + std::to_string(n) + " within 5 | N=" + std::to_string(n) + " within 10 |";
  md += "\n|---|";
  for (size_t i = 0; i < r.sizes.size(); ++i) md += "---|---|";
  md += "\n";
  for (const std::string& p : r.policies) {
    md += "| " + TitleOf(p) + " |";
    for (int n : r.sizes) {
      const PolicyStats* s = r.Find(p, n);
      md += s && s->trials ? Fmt(" %.1f%% |", 100 * s->SolvedWithin(5)) +
                                 Fmt(" %.1f%% |", 100 * s->SolvedWithin(10))
                           : std::string(" - | - |");
    }
    md += "\n";
  }
  md +=
      "\nFor reference, the seed's human supervisor choosing the actions on the physical robot "
      "(section VI, its own heaps): " +
      Fmt("%.0f%% success, %.2f mean actions.\n\n", 100 * kHumanSuccess, kHumanMeanActions);
  return md;
}

}  // namespace

namespace {

// "9.33 +- 0.12 [9.10, 9.57]": a mean over successes, its SE and bootstrap interval
std::string MeanText(const PolicyStats& s) {
  if (!s.successes) return "-";
  return Fmt("%.2f +- %.2f", s.mean_actions, s.se_actions) +
         Fmt(" [%.2f, %.2f]", s.actions_ci.low, s.actions_ci.high);
}

// ours against a published figure with its SE: "-3.6 (2.4 SE, outside noise)"
std::string AgainstSeed(double ours, double se_ours, double seed, double se_seed, double scale,
                        const char* format) {
  const DifferenceEstimate d = IndependentDifference(seed, se_seed, ours, se_ours);
  const double z = d.se > 0 ? std::abs(d.difference) / d.se : 0;
  return Fmt(format, scale * d.difference) + Fmt(" (%.1f SE, ", z) +
         (WithinNoise(d) ? "within noise)" : "outside noise)");
}

// the seed's row of a policy, null for a policy the seed did not run
const SeedRow* SeedRowOf(const std::string& policy) {
  for (const SeedRow& row : SeedSimulationTables()) {
    if (TitleOf(policy) == row.title) return &row;
  }
  return nullptr;
}

// Table I: success rate and mean actions with their intervals, beside the seed's
std::string TableI(const StudyReport& r) {
  const bool has15 = std::find(r.sizes.begin(), r.sizes.end(), 15) != r.sizes.end();
  std::string md;
  md +=
      "## Table I: success rate and mean actions\n\nSuccess with its exact (Clopper-Pearson) 95% "
      "interval; mean "
      "actions over successes +- standard error, with the 95% bootstrap interval.";
  if (has15)
    md +=
        " Ours at N = 15 against the seed's: the difference in units of the standard error of "
        "the difference (the seed's own, n = 1000 trials), within noise when within 2.";
  md += "\n\n| policy |";
  for (int n : r.sizes)
    md += " N=" + std::to_string(n) + " success | N=" + std::to_string(n) + " mean actions |";
  md += " seed N=15 success | seed N=15 mean actions |";
  if (has15) md += " N=15 success - seed's | N=15 mean actions - seed's |";
  md += "\n|---|";
  for (size_t i = 0; i < r.sizes.size(); ++i) md += "---|---|";
  md += has15 ? "---|---|---|---|\n" : "---|---|\n";
  for (const std::string& p : r.policies) {
    md += "| " + TitleOf(p) + " |";
    for (int n : r.sizes) {
      const PolicyStats* s = r.Find(p, n);
      if (!s || !s->trials) {
        md += " - | - |";
        continue;
      }
      md += ' ';
      md += RateText(s->success_rate, s->success_ci);
      md += " | ";
      md += MeanText(*s);
      md += " |";
    }
    const SeedRow* row = SeedRowOf(p);
    if (!row) {
      md += has15 ? " - | - | - | - |\n" : " - | - |\n";
      continue;
    }
    md += Fmt(" %.1f%% |", 100 * row->success_rate) +
          Fmt(" %.2f +- %.2f |", row->mean_actions, row->se_actions);
    if (has15) {
      const PolicyStats* s = r.Find(p, 15);
      if (s && s->trials) {
        const double se_seed = std::sqrt(row->success_rate * (1 - row->success_rate) / 1000),
                     // the interval's half-width keeps a rate of 0 or 1 on few trials uncertain
            se_ours = std::max(std::sqrt(s->success_rate * (1 - s->success_rate) / s->trials),
                               s->success_ci.HalfWidth() / NormalCritical());
        md +=
            " " +
            AgainstSeed(s->success_rate, se_ours, row->success_rate, se_seed, 100, "%+.1f points") +
            " |";
        md += s->successes > 1 ? " " +
                                     AgainstSeed(s->mean_actions, s->se_actions, row->mean_actions,
                                                 row->se_actions, 1, "%+.2f") +
                                     " |"
                               : std::string(" - |");
      } else {
        md += " - | - |";
      }
    }
    md += "\n";
  }
  // the seed's human supervisor, for reference (not a simulation, not our heaps)
  md += "| *" + std::string(kHumanTitle) + "* |";
  for (size_t i = 0; i < r.sizes.size(); ++i) md += " - | - |";
  md += Fmt(" *%.0f%%* | *%.2f* |", 100 * kHumanSuccess, kHumanMeanActions) +
        (has15 ? " - | - |\n" : "\n");
  return md;
}

// Table II: actions by primitive beside the seed's
std::string TableII(const StudyReport& r) {
  std::string md;
  md +=
      "\n## Table II: actions by primitive (all trials)\n\n| policy | N | suction | parallel jaw | "
      "push | push share |\n|---|---|---|---|---|---|\n";
  for (const PolicyStats& s : r.stats) {
    const int all = s.suction + s.jaw + s.push;
    md += "| " + s.title + " | " + std::to_string(s.num_objects) + " | " +
          std::to_string(s.suction) + " | " + std::to_string(s.jaw) + " | " +
          std::to_string(s.push) + " | " + Fmt("%.1f%%", all ? 100.0 * s.push / all : 0.0) + " |\n";
  }
  md += "\nThe seed's Table II (N = 15, 1000 trials each): ";
  for (const SeedRow& row : SeedSimulationTables()) {
    md += std::string(row.title) + " " + std::to_string(row.suction) + " / " +
          std::to_string(row.jaw) + " / " + std::to_string(row.push) + "; ";
  }
  md += "(suction / parallel jaw / push).\n\n";
  return md;
}

// how the trials that failed ended
std::string FailureModes(const StudyReport& r) {
  std::string md;
  md +=
      "## Failure modes\n\n| policy | N | trials | no action | push limit | target removed | step "
      "limit | sim error | wrong target |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const PolicyStats& s : r.stats) {
    md += "| " + s.title + " | " + std::to_string(s.num_objects) + " | " +
          std::to_string(s.trials) + " |";
    for (const char* e : kEnds) {
      md += ' ';
      md += std::to_string(s.ends.count(e) ? s.ends.at(e) : 0);
      md += " |";
    }
    md += "\n";
  }
  md +=
      "\nThe seed's modes: (1) no action above threshold (85-90% of its failures; its \"more than "
      "three consecutive "
      "pushes\" is listed here apart as push limit), (2) the target removed by another action, (3) "
      "the 2N step limit "
      "(never reached in the seed). A sim error is a trial ended by an unstable physics step.\n\n";
  return md;
}

// the plots and the seed's findings checked
std::string FiguresAndFindings(const StudyReport& r, const std::string& fig4b) {
  std::string md;
  md +=
      "## Fig. 4\n\n![mean actions against heap size](fig4a_mean_actions.png)\n\n![cumulative "
      "successful extractions](" +
      fig4b + ")\n\n";
  md +=
      "## The seed's findings, checked on its five policies\n\nEach is decided by 95% intervals: "
      "\"holds\" or \"does not hold\" only when the interval of every part is clear of the claim's "
      "threshold, else \"cannot tell with these trials\", with the heaps per policy and size that "
      "would decide it if the figures stayed as measured.\n\n| finding | ours | heaps that would "
      "decide it | evidence (95% intervals) |\n|---|---|---|---|\n";
  for (const Finding& f : r.findings) {
    const std::string heaps =
        f.verdict != Verdict::kCannotTell ? "decided"
        : f.heaps_to_decide > 0 ? Fmt("about %.0f", static_cast<double>(f.heaps_to_decide))
        : f.heaps_to_decide == kNeverDecided ? "none, at a difference measured as none"
        : f.heaps_to_decide == kBeyondHeaps  ? "more than 10^7"
                                             : "too few successes to say";
    md += "| " + f.claim + " | " + VerdictName(f.verdict) + " | " + heaps + " | " + f.evidence +
          " |\n";
  }
  md += "\n";

  return md;
}

// the same figures for scripts
nlohmann::json ReportJson(const StudyReport& r) {
  nlohmann::json stats = nlohmann::json::array();
  for (const PolicyStats& s : r.stats) {
    stats.push_back({{"policy", s.policy},
                     {"title", s.title},
                     {"num_objects", s.num_objects},
                     {"trials", s.trials},
                     {"successes", s.successes},
                     {"success_rate", s.success_rate},
                     {"success_ci", {s.success_ci.low, s.success_ci.high}},
                     {"mean_actions", s.mean_actions},
                     {"se_actions", s.se_actions},
                     {"actions_ci", {s.actions_ci.low, s.actions_ci.high}},
                     {"solved_within_5", s.SolvedWithin(5)},
                     {"solved_within_10", s.SolvedWithin(10)},
                     {"ends", s.ends},
                     {"suction", s.suction},
                     {"jaw", s.jaw},
                     {"push", s.push}});
  }
  nlohmann::json findings = nlohmann::json::array();
  for (const Finding& f : r.findings)
    findings.push_back({{"claim", f.claim},
                        {"verdict", VerdictName(f.verdict)},
                        {"heaps_to_decide", f.heaps_to_decide},
                        {"evidence", f.evidence}});
  return {{"manifest", r.run.recorded},
          {"trials_present", r.trials_present},
          {"trials_expected", r.trials_expected},
          {"heaps_failed", r.heaps_failed},
          {"sim_errors", r.sim_errors},
          {"spin_limited_object_steps", r.spin_limited},
          {"wall_s", r.wall_s},
          {"trials_per_s", r.wall_s > 0 ? r.trials_present / r.wall_s : 0.0},
          {"code_versions", r.code_versions},
          {"stats", stats},
          {"findings", findings}};
}

}  // namespace

void WriteStudyReport(const StudyReport& r, const fs::path& out_dir,
                      const std::vector<std::string>& provenance, const StudyReport* compare,
                      const StudyReport* same_heaps) {
  fs::create_directories(out_dir);
  // the plots
  DrawFig4a(r, out_dir / "fig4a_mean_actions.png");
  const int n_mid = std::find(r.sizes.begin(), r.sizes.end(), 15) != r.sizes.end()
                        ? 15
                        : r.sizes[r.sizes.size() / 2];
  const std::string fig4b = "fig4b_cumulative_n" + std::to_string(n_mid) + ".png";
  DrawFig4b(r, n_mid, out_dir / fig4b);
  // the page, section by section
  std::string md = ProvenanceSection(r, provenance) + TableI(r) + SolvedWithinTable(r) +
                   TableII(r) + FailureModes(r);
  if (compare && compare->simulator != r.simulator) {
    DrawFig4aBoth(same_heaps ? *same_heaps : r, *compare, out_dir / "fig4a_both_simulators.png");
    md += SimulatorComparison(r, compare, same_heaps) +
          "![mean actions against heap size in both simulators](fig4a_both_simulators.png)\n\n";
  } else if (compare) {
    md += PerceptionComparison(r, compare, same_heaps);
  }
  md += FiguresAndFindings(r, fig4b);
  WriteFileAtomic(out_dir / "report.json", ReportJson(r).dump(2) + "\n");
  WriteFileAtomic(out_dir / "report.md", md);
}

}  // namespace mechsearch
