// mechsearch slurm study | dataset | status: a study or a dataset as a Slurm array job of
// shards plus a dependent job that joins them (tools/cluster writes the scripts)
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/cluster/slurm.h"

namespace mechsearch::cli {
namespace {

namespace fs = std::filesystem;

// the flags of the job itself, shared by slurm study and slurm dataset
struct JobArgs {
  int array = 0;
  std::string dir;
  SlurmResources resources;
  bool submit = false;
};

void AddJobOptions(CLI::App* cmd, JobArgs& a) {
  cmd->add_option("--array", a.array, "Array tasks: task i runs shard i/N")
      ->required()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--dir", a.dir,
                  "Job folder on a file system every node sees: slurm/ (scripts), shards/, logs/, "
                  "merged/")
      ->required();
  cmd->add_option("--partition", a.resources.partition, "Partition (default: the cluster's)");
  cmd->add_option("--time", a.resources.time,
                  "Time limit per task, Slurm's format, e.g. 2:00:00 (default: the partition's)");
  cmd->add_option("--mem", a.resources.memory,
                  "Memory per task, e.g. 4G (default: the partition's)");
  cmd->add_option("--cpus-per-task", a.resources.cpus_per_task,
                  "Cores per task, also each shard's worker threads")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--sbatch-option", a.resources.extra,
                  "More sbatch options for both jobs, each as one word (repeatable), e.g. "
                  "--sbatch-option=--account=lab");
  cmd->add_option("--job-name", a.resources.job_name, "Prefix of the jobs' names")
      ->capture_default_str();
  cmd->add_flag("--submit", a.submit,
                "Submit the job (runs DIR/slurm/submit.sh: sbatch must be on PATH); without it "
                "the scripts are only written");
}

// this program, by an absolute path the nodes can run
std::string SelfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw std::runtime_error("cannot find this program's path (/proc/self/exe): " + ec.message());
  return self.string();
}

fs::path AbsoluteDir(const std::string& dir) { return fs::weakly_canonical(fs::absolute(dir)); }

// a job of this kind in the folder and on the resources given
ShardedJob NewJob(const std::string& kind, const JobArgs& a) {
  ShardedJob job;
  job.kind = kind;
  job.dir = AbsoluteDir(a.dir);
  job.shards = a.array;
  job.resources = a.resources;
  return job;
}

// writes the job (refusing a folder that holds another one), then submits it when asked
void WriteAndMaybeSubmit(const ShardedJob& job, const JobArgs& a, const std::string& config_text) {
  const fs::path job_file = job.dir / "slurm" / "job.json";
  std::error_code ec;
  if (fs::exists(job_file, ec)) {
    nlohmann::json old;
    try {
      old = ParseJson(ReadFile(job_file));
    } catch (const std::exception& e) {
      throw std::invalid_argument(job_file.string() + ": unreadable (" + e.what() +
                                  "); choose another --dir");
    }
    const std::string old_config = fs::exists(job.dir / "slurm" / "config.json", ec)
                                       ? ReadFile(job.dir / "slurm" / "config.json")
                                       : "";
    if (old != SlurmJobJson(job) || old_config != config_text) {
      throw std::invalid_argument(job.dir.string() +
                                  " holds another job (its slurm/job.json or slurm/config.json "
                                  "differs): its shards would refuse to resume; choose another "
                                  "--dir");
    }
  }
  // the configuration first: the scripts read it
  fs::create_directories(job.dir / "slurm");
  WriteFileAtomic(job.dir / "slurm" / "config.json", config_text);
  const fs::path scripts = WriteSlurmJob(job);
  std::printf("slurm: %d shards of a %s -> %s\n", job.shards, job.kind.c_str(), job.dir.c_str());
  std::printf("  %s/array.sbatch  (task i: shard i/%d into %s/shards/shard-i)\n", scripts.c_str(),
              job.shards, job.dir.c_str());
  std::printf("  %s/merge.sbatch  (after every task: into %s)\n", scripts.c_str(),
              MergedFolder(job.dir).c_str());
  std::printf("  %s/submit.sh     (submits both)\n", scripts.c_str());
  if (!a.submit) {
    std::printf("submit with: bash %s   (or run this command again with --submit)\n",
                ShellQuote((scripts / "submit.sh").string()).c_str());
    return;
  }
  const SubmittedJob s = SubmitSlurmJob(job.dir);
  std::fputs(s.output.c_str(), stdout);
}

// slurm study: the study as an array job of resumable shards, merged and reported
void RegisterSlurmStudy(CLI::App* slurm) {
  struct Args {
    StudyArgs study;
    JobArgs job;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = slurm->add_subcommand(
      "study",
      "Write (and with --submit, submit) the study as a Slurm array job: task i runs `study run "
      "--shard i/N --resume` into DIR/shards/shard-i; then `study merge --require-complete` "
      "and `study report` into DIR/merged and DIR/report");
  AddStudyOptions(cmd, a->study);
  AddJobOptions(cmd, a->job);
  cmd->callback([a] {
    const BenchConfig c = StudyConfig(a->study);
    const ObjectSet set = OpenObjectSet(a->study.objects);
    // the study is checked here, not on the cluster (unknown policies, bad sizes)
    BenchManifest(c, set);
    ShardedJob job = NewJob("study", a->job);
    const std::string self = SelfPath();
    std::string policies, sizes;
    for (const std::string& p : c.policies) policies += (policies.empty() ? "" : ",") + p;
    for (int n : c.sizes) sizes += (sizes.empty() ? "" : ",") + std::to_string(n);
    const fs::path config = job.dir / "slurm" / "config.json";
    job.shard_command = {self,
                         "study",
                         "run",
                         "--policies",
                         policies,
                         "--num-objects",
                         sizes,
                         "--heaps",
                         std::to_string(c.heaps),
                         "--seed",
                         std::to_string(c.seed),
                         "--objects",
                         fs::absolute(set.dir()).string(),
                         "--config",
                         config.string()};
    const fs::path merged = MergedFolder(job.dir);
    job.merge_commands = {
        {self, "study", "merge", "{shards}", "--out", merged.string(), "--require-complete"},
        {self, "study", "report", merged.string(), "--out", (job.dir / "report").string(),
         "--command",
         "mechsearch slurm study --array " + std::to_string(job.shards) + " --heaps " +
             std::to_string(c.heaps) + " --num-objects " + sizes + " --policies " + policies}};
    const std::string config_text =
        nlohmann::json(SimulationConfig{c.heap, c.trial}).dump(2) + "\n";
    WriteAndMaybeSubmit(job, a->job, config_text);
  });
}

// slurm dataset: a dataset as an array job of shards, merged and verified
void RegisterSlurmDataset(CLI::App* slurm) {
  struct Args {
    DatasetArgs dataset;
    JobArgs job;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = slurm->add_subcommand(
      "dataset",
      "Write (and with --submit, submit) a dataset as a Slurm array job: task i runs `dataset "
      "generate --shard i/N --resume` into DIR/shards/shard-i; then `dataset merge "
      "--require-complete` into DIR/merged and `dataset verify`");
  AddDatasetOptions(cmd, a->dataset);
  AddJobOptions(cmd, a->job);
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->dataset.num_objects);
    MakeDatasetConfig(a->dataset);  // the sizes are checked here, not on the cluster
    const ObjectSet set = OpenObjectSet(a->dataset.objects);
    ShardedJob job = NewJob("dataset", a->job);
    const std::string self = SelfPath();
    const DatasetArgs& d = a->dataset;
    job.shard_command = {self,
                         "dataset",
                         "generate",
                         "--heaps",
                         std::to_string(d.heaps),
                         "--views",
                         std::to_string(d.views),
                         "--num-objects",
                         d.num_objects,
                         "--seed",
                         std::to_string(d.seed),
                         "--test-every",
                         std::to_string(d.test_every),
                         "--objects",
                         fs::absolute(set.dir()).string(),
                         "--config",
                         (job.dir / "slurm" / "config.json").string()};
    const fs::path merged = MergedFolder(job.dir);
    job.merge_commands = {
        {self, "dataset", "merge", "{shards}", "--out", merged.string(), "--require-complete"},
        {self, "dataset", "verify", merged.string()}};
    const std::string config_text = nlohmann::json(LoadCommandConfig(d.config)).dump(2) + "\n";
    WriteAndMaybeSubmit(job, a->job, config_text);
  });
}

// slurm status: each shard's progress, and what the queue says
void RegisterSlurmStatus(CLI::App* slurm) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = slurm->add_subcommand(
      "status",
      "Per-shard progress of a job written by slurm study or slurm dataset, read from "
      "its shard folders");
  cmd->add_option("dir", *dir, "Job folder (--dir of slurm study/dataset)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->callback([dir] {
    const fs::path d = AbsoluteDir(*dir);
    const SlurmJobStatus status = ReadSlurmJobStatus(d);
    std::fputs(FormatSlurmJobStatus(status, d).c_str(), stdout);
    // what Slurm says of the tasks still queued or running
    if (const std::string queue = QuerySlurmQueue(status); !queue.empty())
      std::printf("in the queue (job state reason):\n%s", queue.c_str());
  });
}

}  // namespace

void RegisterSlurmCommands(CLI::App& app) {
  CLI::App* slurm = app.add_subcommand(
      "slurm",
      "Run the study or a dataset on a Slurm cluster: an array job of shards (each resumable) and "
      "a dependent job that merges them; status from the shard folders");
  slurm->require_subcommand(1);
  RegisterSlurmStudy(slurm);
  RegisterSlurmDataset(slurm);
  RegisterSlurmStatus(slurm);
}

}  // namespace mechsearch::cli
