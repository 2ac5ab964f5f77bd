// The report's side-by-side tables of two runs on the same heaps: two perceptions, or two
// simulator modes beside the seed.
#include <string>

#include "internal.h"

namespace mechsearch::report_internal {

// two runs' Table I side by side on the same heaps, and perception's own failure causes
std::string PerceptionComparison(const StudyReport& r, const StudyReport* compare,
                                 const StudyReport* same_heaps) {
  std::string md;
  md += "## Table I, " + r.perception + " and " + compare->perception +
        " perception side by side (the same heaps)\n\n";
  md += "| policy | N | " + r.perception + " trials | " + r.perception + " success | " +
        r.perception + " mean actions | " + compare->perception + " trials | " +
        compare->perception + " success | " + compare->perception +
        " mean actions | success gap (points) | mean actions gap |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  const StudyReport& left = same_heaps ? *same_heaps : r;
  for (const PolicyStats& s : left.stats) {
    const PolicyStats* c = compare->Find(s.policy, s.num_objects);
    md += "| " + s.title + " | " + std::to_string(s.num_objects) + " | " +
          std::to_string(s.trials) + " | " + RateText(s.success_rate, s.success_ci) + " |" +
          Fmt(" %.2f +- %.2f |", s.mean_actions, s.se_actions);
    if (!c || !c->trials) {
      md += " 0 | - | - | - | - |\n";
      continue;
    }
    // the second run against the first: success in points, mean actions in percent
    md += Fmt(" %.0f", static_cast<double>(c->trials)) + " | " +
          RateText(c->success_rate, c->success_ci) + " |" +
          Fmt(" %.2f +- %.2f |", c->mean_actions, c->se_actions) +
          Fmt(" %+.1f |", 100 * (c->success_rate - s.success_rate)) +
          (s.mean_actions > 0 && c->successes > 0 && s.successes > 0
               ? Fmt(" %+.0f%% |", 100 * (c->mean_actions / s.mean_actions - 1))
               : std::string(" - |")) +
          "\n";
  }
  const StudyReport& p = compare->perception == "rgbd" ? *compare : left;
  md += "\nPerception's own failure causes (" + p.perception +
        " run, over every observation a policy acted on): the target was visible in " +
        std::to_string(p.views_target_visible) +
        " observations; a mask was taken for the target in " +
        std::to_string(p.views_target_recognised) +
        " (no mask matched: " + std::to_string(p.views_target_missed) +
        " observations with the target visible but not recognised), and that mask was another "
        "object in " +
        std::to_string(p.views_wrong_target) +
        " (wrong mask chosen). Trials ended by lifting a wrong object taken for the target: ";
  int wrong = 0;
  for (const PolicyStats& s : p.stats)
    wrong += s.ends.count("wrong_target") ? s.ends.at("wrong_target") : 0;
  md += std::to_string(wrong) + ".\n\n";
  return md;
}

// two runs of the two simulator modes on the same heaps beside the seed: Table I, the
// primitives and the failure modes
std::string SimulatorComparison(const StudyReport& r, const StudyReport* compare,
                                const StudyReport* same_heaps) {
  const StudyReport& left = same_heaps ? *same_heaps : r;
  const std::string a = "our " + r.simulator + "-mode", b = "our " + compare->simulator + "-mode";
  std::string md;
  md += "## The seed, our " + r.simulator + " simulator and our " + compare->simulator +
        " simulator side by side (the same heaps)\n\n";
  md += "| policy | N | paper success | paper mean actions | " + a + " trials | " + a +
        " success | " + a + " mean actions | " + b + " trials | " + b + " success | " + b +
        " mean actions |\n|---|---|---|---|---|---|---|---|---|---|\n";
  auto cells = [](const PolicyStats* s) {
    return s && s->trials ? Fmt(" %.0f", static_cast<double>(s->trials)) + " | " +
                                RateText(s->success_rate, s->success_ci) + " |" +
                                Fmt(" %.2f +- %.2f |", s->mean_actions, s->se_actions)
                          : std::string(" 0 | - | - |");
  };
  for (const PolicyStats& s : left.stats) {
    std::string seed = " - | - |";
    for (const SeedRow& row : SeedSimulationTables()) {
      if (s.num_objects == 15 && s.title == row.title)
        seed = Fmt(" %.1f%% |", 100 * row.success_rate) +
               Fmt(" %.2f +- %.2f |", row.mean_actions, row.se_actions);
    }
    md += "| " + s.title + " | " + std::to_string(s.num_objects) + " |" + seed + cells(&s) +
          cells(compare->Find(s.policy, s.num_objects)) + "\n";
  }
  md +=
      "\nThe paper (the seed) reports N = 15 only. Actions by primitive (suction / parallel jaw / "
      "push) and "
      "how the failed trials ended (no action / push limit / target removed / step limit), "
      "per mode (the paper's over 1000 trials per policy):\n\n| policy | N | paper actions | " +
      a + " actions | " + b + " actions | " + a + " failures | " + b +
      " failures |\n|---|---|---|---|---|---|---|\n";
  auto primitives = [](const PolicyStats* s) {
    return s ? Fmt(" %.0f", static_cast<double>(s->suction)) + " / " + std::to_string(s->jaw) +
                   " / " + std::to_string(s->push) + " |"
             : std::string(" - |");
  };
  auto failures = [](const PolicyStats* s) {
    if (!s) return std::string(" - |");
    auto end = [&](const char* e) { return std::to_string(s->ends.count(e) ? s->ends.at(e) : 0); };
    std::string cell = " ";
    cell += end("no_action") + " / " + end("push_limit") + " / " + end("target_removed") + " / " +
            end("step_limit") + " |";
    return cell;
  };
  for (const PolicyStats& s : left.stats) {
    std::string seed = " - |";
    for (const SeedRow& row : SeedSimulationTables()) {
      if (s.num_objects == 15 && s.title == row.title)
        seed = Fmt(" %.0f", static_cast<double>(row.suction)) + " / " + std::to_string(row.jaw) +
               " / " + std::to_string(row.push) + " |";
    }
    const PolicyStats* c = compare->Find(s.policy, s.num_objects);
    md += "| " + s.title + " | " + std::to_string(s.num_objects) + " |" + seed + primitives(&s) +
          primitives(c) + failures(&s) + failures(c) + "\n";
  }
  md += "\n";
  return md;
}

}  // namespace mechsearch::report_internal
