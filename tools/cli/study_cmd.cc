// mechsearch study run | merge | report | compare | reproduce: the search-policy study over many
// heaps
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/report/compare.h"
#include "mechsearch/report/report.h"
#include "mechsearch/study/study.h"

namespace mechsearch::cli {

namespace {

// "N x CPU model" from /proc/cpuinfo, for the report's provenance
std::string MachineDescription() {
  std::string model = "unknown CPU";
  try {
    std::istringstream lines(ReadFile("/proc/cpuinfo"));
    std::string line;
    while (std::getline(lines, line)) {
      if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
        model = line.substr(line.find(':') + 2);
        break;
      }
    }
  } catch (const std::exception&) {
  }
  return std::to_string(HardwareWorkers()) + " hardware threads, " + model;
}

// a run with the policies of other runs of the same heaps added (their provenance in `lines`)
StudyReport RunWithOthers(const std::string& run_dir, const std::vector<std::string>& with,
                          const std::set<std::pair<int, int>>* only_heaps,
                          std::vector<std::string>* lines) {
  StudyReport r = SummarizeStudy(run_dir, only_heaps);
  for (const std::string& dir : with) {
    std::vector<std::string> added;
    try {
      added = AddPoliciesOf(r, SummarizeStudy(dir, only_heaps));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(dir + " cannot join " + run_dir + ": " + e.what());
    }
    if (!lines) continue;
    std::string line = "added to `" + run_dir + "`: `" + dir + "`";
    for (const std::string& a : added) line += "; " + a;
    lines->push_back(line);
  }
  return r;
}

void Report(const std::string& run_dir, const std::string& out, const std::string& command,
            const std::string& compare = "", const std::vector<std::string>& with = {},
            const std::vector<std::string>& compare_with = {}) {
  std::vector<std::string> joined;
  StudyReport r = RunWithOthers(run_dir, with, nullptr, &joined);
  std::optional<StudyReport> other, same_heaps;
  if (!compare.empty()) {
    other = RunWithOthers(compare, compare_with, nullptr, &joined);
    // like for like: this run restricted to the heaps the other one has
    same_heaps = RunWithOthers(run_dir, with, &other->heaps, nullptr);
  }
  std::printf("Table I (%s simulator, %s perception):\n%s", r.simulator.c_str(),
              r.perception.c_str(), FormatTableI(r).c_str());
  std::printf("The seed's findings (95%% intervals):\n%s", FormatFindings(r).c_str());
  std::vector<std::string> provenance = {"machine: " + MachineDescription(),
                                         "run folder: `" + run_dir + "`"};
  if (!command.empty()) provenance.insert(provenance.begin(), "command: `" + command + "`");
  if (other) {
    provenance.push_back(
        "compared with: `" + compare + "` (" + other->simulator + " simulator, " +
        other->perception + " perception, " + std::to_string(other->heaps.size()) +
        " heaps of all sizes; the side-by-side table uses only those heaps of this run)");
  }
  provenance.insert(provenance.end(), joined.begin(), joined.end());
  WriteStudyReport(r, out, provenance, other ? &*other : nullptr,
                   same_heaps ? &*same_heaps : nullptr);
  std::printf("report: %d of %d trials, %.0f s wall -> %s/report.md\n", r.trials_present,
              r.trials_expected, r.wall_s, out.c_str());
}

}  // namespace

void AddStudyOptions(CLI::App* cmd, StudyArgs& a) {
  a.cmd = cmd;
  cmd->add_option("--policies", a.policies,
                  "Policies by name, seed (the seed's five) or all (those and mechsearch's own): " +
                      PolicyNameList())
      ->delimiter(',')
      ->capture_default_str();
  AddSizesOption(cmd, a.sizes, "every size is studied");
  cmd->add_option("--heaps", a.heaps, "Heaps per size (every policy runs on the same heaps)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "Base seed of the heaps and trials")->capture_default_str();
  AddJobsOption(cmd, a.jobs);
  AddObjectsOption(cmd, a.objects);
  AddConfigOption(cmd, a.config);
  cmd->add_option("--t-thresh", a.t_thresh,
                  "Grasp threshold on the target (overrides trial.search.t_thresh)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option(
         "--t-high", a.t_high,
         "Grasp threshold on other objects, policies that push (overrides trial.search.t_high)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option(
         "--perception", a.perception,
         "oracle: ground-truth masks and target identity (the seed's simulation); rgbd: depth-only "
         "segmentation "
         "and RGB recognition of the target from images of it (overrides trial.perception.mode)")
      ->check(CLI::IsMember({"oracle", "rgbd"}))
      ->capture_default_str();
  AddSimulatorOption(cmd, a.simulator);
  cmd->add_option("--heap-store", a.heap_store,
                  "Keep settled heaps in this folder and load them on the next run of the same "
                  "heaps (same object set, heap configuration, seeds, code version, build, MuJoCo "
                  "and GL driver) instead of dropping them again; the trials are the same bit "
                  "for bit. Needs a build from a committed tree; a stored file that cannot be "
                  "read is generated again, a store that cannot be written is warned of once "
                  "and the heaps are generated");
}

std::string PolicyNameList() {
  std::string names;
  for (const SearchPolicyEntry& e : SearchPolicies())
    names += (names.empty() ? "" : ", ") + std::string(e.name);
  return names;
}

BenchConfig StudyConfig(const StudyArgs& a) {
  BenchConfig c;
  c.policies = ExpandPolicyNames(a.policies);
  std::string sizes = a.sizes;
  if (a.cmd) ResolveSizesText(a.cmd, sizes);
  c.sizes = ParseSizes(sizes);
  c.heaps = a.heaps;
  c.seed = a.seed;
  c.workers = ResolveJobs(a.jobs);
  c.heap_store = a.heap_store;
  // the configuration file, then the flags that were given
  const SimulationConfig config = LoadCommandConfig(a.config);
  c.heap = config.heap;
  c.trial = config.trial;
  auto given = [&](const char* flag) { return a.cmd && a.cmd->count(flag) > 0; };
  if (given("--t-thresh")) c.trial.search.t_thresh = a.t_thresh;
  if (given("--t-high")) c.trial.search.t_high = a.t_high;
  if (given("--perception")) c.trial.perception.mode = ParsePerceptionMode(a.perception);
  if (given("--simulator") || a.simulator_default_applies)
    c.trial.simulator = ParseSimulatorMode(a.simulator);
  return c;
}

BenchResult RunStudy(const ObjectSet& set, const BenchConfig& c, const std::string& out,
                     bool resume) {
  std::printf("study: %zu policies x N in {", c.policies.size());
  for (size_t i = 0; i < c.sizes.size(); ++i) std::printf("%s%d", i ? ", " : "", c.sizes[i]);
  std::printf("} x %d heaps, shard %d/%d, %d workers -> %s\n", c.heaps, c.shard_index,
              c.shard_count, c.workers, out.c_str());
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  // rate and ETA over this invocation's trials (a resumed run starts with some done)
  int already = -1;
  BenchResult r = RunBench(set, c, out, resume, [&](int done, int total) {
    if (already < 0) already = done;
    PrintProgress(already > 0 ? "trials (" + std::to_string(already) + " done before)"
                              : std::string("trials"),
                  done - already, total - already,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
  std::printf(
      "study: %d trials run, %d already done, %d of %d in this shard; %d heaps failed; %.1f s "
      "wall, %.2f trials/s\n",
      r.trials_run, r.trials_skipped, r.trials_run + r.trials_skipped, r.trials_total,
      r.heaps_failed, r.wall_s, r.wall_s > 0 ? r.trials_run / r.wall_s : 0.0);
  if (!c.heap_store.empty()) {
    std::printf("study: heap store %s: %d heaps loaded, %d generated and stored\n",
                c.heap_store.string().c_str(), r.heaps_loaded, r.heaps_generated);
  }
  return r;
}

namespace {

// study run: the policies on the same heaps, a line per trial
void RegisterStudyRun(CLI::App* study) {
  struct Args {
    StudyArgs study;
    std::string out, shard = "0/1";
    bool resume = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = study->add_subcommand("run",
                                        "Run search policies on the same heaps (oracle or "
                                        "--perception rgbd), one JSON line per finished trial in "
                                        "OUT/trials.jsonl");
  AddStudyOptions(cmd, a->study);
  cmd->add_option("--out", a->out, "Run folder (run.json, trials.jsonl, sessions.jsonl)")
      ->required();
  cmd->add_flag("--resume", a->resume,
                "Continue a killed or partial run in --out: only missing trials run; refused "
                "when the folder's run.json "
                "(configuration, object set, code version) differs");
  cmd->add_option("--shard", a->shard,
                  "Run the deterministic slice i of n (every n-th heap of the study from the "
                  "i-th); join with study merge")
      ->capture_default_str();
  cmd->callback([a] {
    BenchConfig c = StudyConfig(a->study);
    ParseShard(a->shard, c.shard_index, c.shard_count);
    const ObjectSet set = OpenObjectSet(a->study.objects);
    RunStudy(set, c, a->out, a->resume);
  });
}

// study merge: shards joined into one run folder
void RegisterStudyMerge(CLI::App* study) {
  struct Args {
    std::vector<std::string> inputs;
    std::string out;
    bool require_complete = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      study->add_subcommand("merge",
                            "Join the run folders of study shards into one run folder (refused "
                            "when their run.json differ but for the shard)");
  cmd->add_option("inputs", a->inputs, "Run folders of the shards")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "Merged run folder")->required();
  cmd->add_flag("--require-complete", a->require_complete,
                "Refuse, writing nothing, when a trial of the study is in no folder (names the "
                "incomplete and absent shards)");
  cmd->callback([a] {
    std::vector<std::filesystem::path> inputs(a->inputs.begin(), a->inputs.end());
    const MergeResult r = MergeRuns(inputs, a->out, {.require_complete = a->require_complete});
    std::printf("merge: %d folders, %d trials (%d duplicates dropped), %d missing -> %s\n", r.runs,
                r.trials, r.duplicates, r.missing, a->out.c_str());
    if (r.missing > 0)
      std::fprintf(stderr, "merge: warning: %d trials of the study are in no folder\n", r.missing);
  });
}

// study report: the tables, failure modes, plots and findings of a run
void RegisterStudyReport(CLI::App* study) {
  struct Args {
    std::string run, out, command, compare;
    std::vector<std::string> with, compare_with;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = study->add_subcommand("report",
                                        "Tables I and II, failure modes, Fig. 4 plots and the "
                                        "seed's findings from a study run folder");
  cmd->add_option("run", a->run, "Study run folder")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "Report folder (report.md, report.json, PNG plots)")->required();
  cmd->add_option("--command", a->command,
                  "The command line that made the run, for the page's provenance");
  cmd->add_option(
         "--compare", a->compare,
         "A second run folder of the same heaps (e.g. --perception rgbd): Table I side by side")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--with", a->with,
                  "Run folders of other policies on the same heaps (same sizes, heaps, seed, "
                  "objects, simulator, perception; equal wherever both configurations set a "
                  "key), reported beside the run's own; each folder's code version and "
                  "configuration keys set by only one run go in the page's provenance")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--compare-with", a->compare_with, "Like --with, for the --compare run")
      ->check(CLI::ExistingDirectory);
  cmd->callback([a] { Report(a->run, a->out, a->command, a->compare, a->with, a->compare_with); });
}

}  // namespace

void RegisterStudyCommands(CLI::App& app) {
  CLI::App* study = app.add_subcommand(
      "study", "The search-policy study: run, merge shards, report, reproduce the seed's");
  study->require_subcommand(1);
  RegisterStudyRun(study);
  RegisterStudyMerge(study);
  RegisterStudyReport(study);
  RegisterCompareCommand(*study);
  RegisterReproduceCommand(*study, "reproduce");
}

void RegisterCompareCommand(CLI::App& study) {
  struct Args {
    CompareConfig config;
    std::string a, b, json;
    std::vector<std::string> a_also, b_also;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = study.add_subcommand(
      "compare",
      "Two runs on the heaps they share: per heap size and policy, the paired difference in "
      "success (Agresti-Min interval, McNemar's p) and in actions on the heaps both solve "
      "(paired t), within noise or not, and the trials identical action for action");
  cmd->add_option("a", a->a, "First run folder (the before, or the baseline's)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("b", a->b, "Second run folder (the after)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--a-also", a->a_also,
                  "Run folders whose trials join the first side (other heaps or policies)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--b-also", a->b_also, "Run folders whose trials join the second side")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--baseline", a->config.baseline,
                  "Compare every policy of the second side against this policy of the first "
                  "(default: each policy against itself)");
  cmd->add_option("--confidence", a->config.confidence, "Confidence of the intervals")
      ->check(CLI::Range(0.5, 0.9999))
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Also write the figures to this file (JSON)");
  cmd->callback([a] {
    a->config.a = {a->a}, a->config.b = {a->b};
    a->config.a.insert(a->config.a.end(), a->a_also.begin(), a->a_also.end());
    a->config.b.insert(a->config.b.end(), a->b_also.begin(), a->b_also.end());
    const ComparisonResult r = CompareStudies(a->config);
    std::printf("%s", FormatComparison(r).c_str());
    if (!a->json.empty()) {
      WriteFileAtomic(a->json, ComparisonToJson(r).dump(1) + "\n");
      std::printf("compare: figures -> %s\n", a->json.c_str());
    }
  });
}

void RegisterReproduceCommand(CLI::App& parent, const std::string& name) {
  struct Args {
    StudyArgs study;
    std::string out = "out/reproduce", report;
    bool resume = false;
  };
  auto a = std::make_shared<Args>();
  // the seed's simulator unless --simulator physical
  a->study.simulator = "seed";
  a->study.simulator_default_applies = true;
  CLI::App* cmd = parent.add_subcommand(name,
                                        "The seed's simulation study: every policy x N = 10, 15, "
                                        "20 x --heaps heaps in the seed's simulator (unless "
                                        "--simulator physical), then the report");
  AddStudyOptions(cmd, a->study);
  cmd->add_option("--out", a->out, "Run folder")->capture_default_str();
  cmd->add_option("--report", a->report, "Report folder (default: OUT/report)");
  cmd->add_flag("--resume", a->resume, "Continue a killed or partial run in --out");
  cmd->callback([a] {
    const BenchConfig c = StudyConfig(a->study);
    const ObjectSet set = OpenObjectSet(a->study.objects);
    RunStudy(set, c, a->out, a->resume);
    Report(a->out, a->report.empty() ? a->out + "/report" : a->report,
           "mechsearch study reproduce --heaps " + std::to_string(c.heaps) + " --simulator " +
               SimulatorModeName(c.trial.simulator) + " --jobs " + std::to_string(c.workers) +
               " --out " + a->out);
  });
}

}  // namespace mechsearch::cli
