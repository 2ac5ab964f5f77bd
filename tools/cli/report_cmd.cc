// mechsearch report / reproduce: the study's tables, plots and findings
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/report/report.h"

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
  return std::to_string(std::thread::hardware_concurrency()) + " hardware threads, " + model;
}

void Report(const std::string& run_dir, const std::string& out, const std::string& command, const std::string& compare = "") {
  StudyReport r = SummarizeStudy(run_dir);
  std::optional<StudyReport> other, same_heaps;
  if (!compare.empty()) {
    other = SummarizeStudy(compare);
    // like for like: this run restricted to the heaps the other one has
    same_heaps = SummarizeStudy(run_dir, &other->heaps);
  }
  std::printf("%s", FormatTableI(r).c_str());
  for (const Finding& f : r.findings) std::printf("  [%s] %s\n", f.holds ? "holds" : "does not hold", f.claim.c_str());
  std::vector<std::string> provenance = {"machine: " + MachineDescription(), "run folder: `" + run_dir + "`"};
  if (!command.empty()) provenance.insert(provenance.begin(), "command: `" + command + "`");
  if (other) {
    provenance.push_back("compared with: `" + compare + "` (" + other->perception + " perception, " +
                         std::to_string(other->heaps.size()) + " heaps; the side-by-side table uses only those heaps of this run)");
  }
  WriteStudyReport(r, out, provenance, other ? &*other : nullptr, same_heaps ? &*same_heaps : nullptr);
  std::printf("report: %d of %d trials, %.0f s wall -> %s/report.md\n", r.trials_present, r.trials_expected, r.wall_s,
              out.c_str());
}

}  // namespace

void RegisterReportCommands(CLI::App& app) {
  {
    struct Args {
      std::string run, out, command, compare;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "report", "Tables I and II, failure modes, Fig. 4 plots and the seed's findings from a bench run folder");
    cmd->add_option("run", a->run, "Bench run folder")->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--out", a->out, "Report folder (report.md, report.json, PNG plots)")->required();
    cmd->add_option("--command", a->command, "The command line that made the run, for the page's provenance");
    cmd->add_option("--compare", a->compare, "A second run folder of the same heaps (e.g. --perception rgbd): Table I side by side")
        ->check(CLI::ExistingDirectory);
    cmd->callback([a] { Report(a->run, a->out, a->command, a->compare); });
  }
  {
    struct Args {
      StudyArgs study;
      std::string out = "out/reproduce", report;
      bool resume = false;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "reproduce", "The seed's simulation study: every policy x N = 10, 15, 20 x --heaps heaps, then the report");
    AddStudyOptions(cmd, a->study);
    cmd->add_option("--out", a->out, "Run folder")->capture_default_str();
    cmd->add_option("--report", a->report, "Report folder (default: OUT/report)");
    cmd->add_flag("--resume", a->resume, "Continue a killed or partial run in --out");
    cmd->callback([a] {
      const BenchConfig c = StudyConfig(a->study);
      const ObjectSet set = OpenObjectSet(a->study.objects);
      RunStudy(set, c, a->out, a->resume);
      Report(a->out, a->report.empty() ? a->out + "/report" : a->report,
             "mechsearch reproduce --heaps " + std::to_string(c.heaps) + " --jobs " + std::to_string(c.workers) + " --out " + a->out);
    });
  }
}

}  // namespace mechsearch::cli
