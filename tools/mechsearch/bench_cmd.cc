// mechsearch bench / merge: the search-policy study over many heaps, resumable and sharded
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.h"
#include "mechsearch_version.h"
#include "mechsearch/models/io.h"
#include "mechsearch/policies/grasp_eval.h"
#include "mechsearch/policies/search_bench.h"
#include "mechsearch/policies/search_report.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch::cli {

namespace {

// "i/n" into its two numbers
void ParseShard(const std::string& text, int& index, int& count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t used = 0;
    index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("");
    count = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw CLI::ValidationError("--shard", "'" + text + "' is not i/n (for example 0/4)");
  }
  if (count < 1 || index < 0 || index >= count) {
    throw CLI::ValidationError("--shard", "'" + text + "' needs 0 <= i < n");
  }
}

}  // namespace

void AddStudyOptions(CLI::App* cmd, StudyArgs& a) {
  cmd->add_option("--policies", a.policies, "Policies by name, or all: " + PolicyNameList())
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--num-objects", a.sizes, "Heap sizes N")->delimiter(',')->check(CLI::Range(1, 60))->capture_default_str();
  cmd->add_option("--heaps", a.heaps, "Heaps per size (every policy runs on the same heaps)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "Base seed of the heaps and trials")->capture_default_str();
  cmd->add_option("--jobs", a.jobs, "Worker threads (0 = all cores); results do not depend on it")->capture_default_str();
  cmd->add_option("--objects", a.objects, "Object set folder (default: the built-in set)");
  cmd->add_option("--t-thresh", a.t_thresh, "Grasp threshold on the target")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--t-high", a.t_high, "Grasp threshold on other objects, policies that push")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--perception", a.perception,
                  "oracle: ground-truth masks and target identity (the seed's simulation); rgbd: depth-only segmentation "
                  "and RGB recognition of the target from 8 images of it")
      ->check(CLI::IsMember({"oracle", "rgbd"}))
      ->capture_default_str();
}

std::string PolicyNameList() {
  std::string names;
  for (const SearchPolicyEntry& e : SearchPolicies()) names += (names.empty() ? "" : ", ") + std::string(e.name);
  return names;
}

BenchConfig StudyConfig(const StudyArgs& a) {
  BenchConfig c;
  c.policies = ExpandPolicyNames(a.policies);
  c.sizes = a.sizes;
  c.heaps = a.heaps;
  c.seed = a.seed;
  c.workers = ResolveJobs(a.jobs);
  c.trial.search.t_thresh = a.t_thresh;
  c.trial.search.t_high = a.t_high;
  c.code_version = MECHSEARCH_GIT_COMMIT;
  c.trial.perception = ParsePerceptionMode(a.perception);
  return c;
}

BenchResult RunStudy(const ObjectSet& set, const BenchConfig& c, const std::string& out, bool resume) {
  std::printf("bench: %zu policies x N in {", c.policies.size());
  for (size_t i = 0; i < c.sizes.size(); ++i) std::printf("%s%d", i ? ", " : "", c.sizes[i]);
  std::printf("} x %d heaps, shard %d/%d, %d workers -> %s\n", c.heaps, c.shard_index, c.shard_count, c.workers, out.c_str());
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  // rate and ETA over this invocation's trials (a resumed run starts with some done)
  int already = -1;
  BenchResult r = RunBench(set, c, out, resume, [&](int done, int total) {
    if (already < 0) already = done;
    PrintProgress(already > 0 ? "trials (" + std::to_string(already) + " done before)" : std::string("trials"), done - already,
                  total - already, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
  std::printf("bench: %d trials run, %d already done, %d of %d in this shard; %d heaps failed; %.1f s wall, %.2f trials/s\n",
              r.trials_run, r.trials_skipped, r.trials_run + r.trials_skipped, r.trials_total, r.heaps_failed, r.wall_s,
              r.wall_s > 0 ? r.trials_run / r.wall_s : 0.0);
  return r;
}

void RegisterBenchCommands(CLI::App& app) {
  {
    struct Args {
      StudyArgs study;
      std::string out, shard = "0/1";
      bool resume = false;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "bench",
        "Run search policies on the same heaps (oracle or --perception rgbd), one JSON line per finished trial in DIR/trials.jsonl");
    AddStudyOptions(cmd, a->study);
    cmd->add_option("--out", a->out, "Run folder (run.json, trials.jsonl, sessions.jsonl)")->required();
    cmd->add_flag("--resume", a->resume, "Continue a killed or partial run in --out: only missing trials run");
    cmd->add_option("--shard", a->shard, "Run the deterministic slice i of n (every n-th heap of the study from the i-th); join with merge")
        ->capture_default_str();
    cmd->callback([a] {
      BenchConfig c = StudyConfig(a->study);
      ParseShard(a->shard, c.shard_index, c.shard_count);
      const ObjectSet set = OpenObjectSet(a->study.objects);
      RunStudy(set, c, a->out, a->resume);
    });
  }
  {
    struct Args {
      std::vector<std::string> inputs;
      std::string out;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("merge", "Join the run folders of bench shards into one run folder");
    cmd->add_option("inputs", a->inputs, "Run folders of the shards")->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--out", a->out, "Merged run folder")->required();
    cmd->callback([a] {
      std::vector<std::filesystem::path> inputs(a->inputs.begin(), a->inputs.end());
      const MergeResult r = MergeRuns(inputs, a->out);
      std::printf("merge: %d folders, %d trials (%d duplicates dropped), %d missing -> %s\n", r.runs, r.trials, r.duplicates,
                  r.missing, a->out.c_str());
      if (r.missing > 0) std::fprintf(stderr, "merge: warning: %d trials of the study are in no folder\n", r.missing);
    });
  }
}

}  // namespace mechsearch::cli

namespace mechsearch::cli {

void RegisterRolloutCommand(CLI::App& app) {
  struct Args {
    std::string policy = "largest-first";
    int num_objects = 15;
    int heap = 0;
    uint64_t seed = 0;
    std::string objects, out, video;
    int video_every = 5;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "rollout", "Run one policy on one heap of the study and write a picture of every action (what bench runs, shown)");
  cmd->add_option("--policy", a->policy, "Policy: " + PolicyNameList())->capture_default_str();
  cmd->add_option("--num-objects", a->num_objects, "Heap size N")->check(CLI::Range(1, 60))->capture_default_str();
  cmd->add_option("--heap", a->heap, "Heap index within the study (bench's heap_index)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--seed", a->seed, "Base seed of the study")->capture_default_str();
  cmd->add_option("--objects", a->objects, "Object set folder (default: the built-in set)");
  cmd->add_option("--out", a->out, "Folder for action_NN.png and trial.json")->required();
  cmd->add_option("--video", a->video, "Also write the executed motion, seen by the overhead camera, to this .avi (MJPEG)");
  cmd->add_option("--video-every", a->video_every, "Simulated steps per video frame (5 = 50 frames/s of simulated time)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->callback([a] {
    const std::unique_ptr<SearchPolicy> policy = MakeSearchPolicy(a->policy);
    const ObjectSet set = OpenObjectSet(a->objects);
    HeapConfig hc;
    hc.num_objects = a->num_objects;
    HeapGenerator generator(set, hc);
    Renderer renderer;
    const uint64_t heap_seed = BenchHeapSeed(a->seed, a->num_objects, a->heap);
    HeapSim sim(generator.Generate(heap_seed, renderer));
    // the same start as bench: the settled heap restored
    sim.Restore(sim.Save());
    std::filesystem::create_directories(a->out);
    const OwnedPlanners planners;
    // the motion on video: a colour frame every few simulated steps
    cv::VideoWriter video;
    long video_steps = 0;
    const Camera& cam = sim.scene().spec.camera;
    if (!a->video.empty()) {
      const double fps = 1.0 / (a->video_every * sim.model()->opt.timestep);
      if (!video.open(a->video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(cam.width, cam.height))) {
        throw std::runtime_error(a->video + ": cannot open a video writer (MJPEG AVI)");
      }
      sim.set_step_observer([&, every = a->video_every] {
        if (++video_steps % every != 0) return;
        const Frame f = renderer.Render(sim.model(), sim.data(), cam, kRenderRgb);
        cv::Mat bgr;
        cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
        video.write(bgr);
      });
    }
    int step = 0;
    std::printf("%4s %-8s %6s %7s %8s %6s  %s\n", "act", "prim", "object", "quality", "outcome", "steps", "removed / reason");
    TrialRecord t = RunTrial(sim, renderer, *policy, planners.view(), TrialConfig{}, TrialSeed(heap_seed, a->policy),
                             [&](const Observation& obs, const Decision& d, const ActionRecord& r) {
                               ++step;
                               std::string removed;
                               for (size_t i = 0; i < r.removed.size(); ++i) {
                                 removed += std::to_string(r.removed[i]) + ":" + r.removal[i] + " ";
                               }
                               std::printf("%4d %-8s %6d%s %7.2f %8s %6d  %s%s\n", step, PrimitiveName(r.primitive), r.object,
                                           r.on_target ? "*" : " ", r.quality, r.success ? "ok" : "failed", r.sim_steps,
                                           removed.c_str(), r.reason.c_str());
                               char caption[200], name[64];
                               std::snprintf(caption, sizeof(caption), "%s action %d: %s on object %d%s q=%.2f -> %s", a->policy.c_str(),
                                             step, PrimitiveName(r.primitive), r.object, r.on_target ? " (target)" : "", r.quality,
                                             r.success ? "ok" : (r.reason.empty() ? "failed" : r.reason.c_str()));
                               std::snprintf(name, sizeof(name), "action_%02d.png", step);
                               WritePng(std::filesystem::path(a->out) / name, DrawAction(obs, obs.Mask(d.label), d.action, caption));
                             });
    sim.set_step_observer({});
    if (video.isOpened()) video.release();
    t.policy = a->policy;
    t.num_objects = a->num_objects;
    t.heap_index = a->heap;
    t.heap_seed = heap_seed;
    WriteFileAtomic(std::filesystem::path(a->out) / "trial.json", TrialToJson(t).dump(2) + "\n");
    std::printf("rollout: %s after %d actions (%s) target %d, %.2f s wall\n", TrialEndName(t.end), t.num_actions(),
                t.reason.c_str(), t.target, t.wall_s);
  });
}

}  // namespace mechsearch::cli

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
    const std::set<std::pair<int, int>> heaps = HeapsOf(*other);
    same_heaps = SummarizeStudy(run_dir, &heaps);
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
