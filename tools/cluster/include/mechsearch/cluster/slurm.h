// Slurm batch scripts for a sharded job: an array job whose task i runs shard i/N with
// --resume into its own folder, and a job that joins the shards once every task succeeded.
// The scripts are plain files under DIR/slurm/ that a user can read, edit and submit alone;
// nothing is hidden in the command that wrote them.
//
//   DIR/slurm/array.sbatch   the array job (task i: shard i/N into DIR/shards/shard-00i)
//   DIR/slurm/merge.sbatch   the join (merge, report or verify) into DIR/merged
//   DIR/slurm/submit.sh      submits both, the second with afterok on the first
//   DIR/slurm/job.json       what was written: kind, shards, folders, commands
//   DIR/slurm/submitted.json the job ids, once submit.sh ran
//   DIR/logs/                one log per task (appended across requeues) and the merge's
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mechsearch {

// what each task asks of the cluster; empty strings leave the cluster's defaults
struct SlurmResources {
  std::string partition;
  std::string time;                // per task, in Slurm's format (e.g. 2:00:00, 1-00:00:00)
  std::string memory;              // per task (e.g. 4G)
  int cpus_per_task = 2;           // also the workers of each shard (--jobs)
  std::vector<std::string> extra;  // more sbatch options, each as given (--account=lab)
  std::string job_name = "mechsearch";
};

// one sharded job: a command run once per shard, then the commands that join them
struct ShardedJob {
  std::string kind;           // "study" or "dataset": how status reads the shard folders
  std::filesystem::path dir;  // absolute; holds slurm/, shards/, logs/ and merged/
  int shards = 1;             // array tasks; task i runs shard i/shards
  // argv of one shard's command without the shard flags; each task appends
  // --shard i/N --resume --out DIR/shards/shard-i --jobs CPUS
  std::vector<std::string> shard_command;
  // argv of each joining command, run in order; an argument "{shards}" stands for every
  // shard folder, in shard order
  std::vector<std::vector<std::string>> merge_commands;
  SlurmResources resources;
};

// the folder of shard i: DIR/shards/shard-000, shard-001, ...
std::filesystem::path ShardFolder(const std::filesystem::path& dir, int index);
// every shard's folder, in shard order
std::vector<std::string> ShardFolders(const ShardedJob& job);
// the joined result: DIR/merged
std::filesystem::path MergedFolder(const std::filesystem::path& dir);

// a word for bash: itself when it needs no quoting, else in single quotes
std::string ShellQuote(const std::string& word);

struct SlurmScripts {
  std::string array, merge, submit;
};

// the three scripts of a job. Throws std::invalid_argument naming the setting for one Slurm
// or the scripts cannot carry: a relative or blank dir, a folder name with whitespace or
// '%' (Slurm's file patterns), fewer than 1 or more than 100000 shards, cpus below 1, an
// empty command, a resource or option with a newline.
SlurmScripts MakeSlurmScripts(const ShardedJob& job);

// job.json
nlohmann::json SlurmJobJson(const ShardedJob& job);

// writes the scripts and job.json under DIR/slurm/ (atomically, executable) and makes
// DIR/logs and DIR/shards. Returns the scripts' folder.
std::filesystem::path WriteSlurmJob(const ShardedJob& job);

struct SubmittedJob {
  std::string array_job, merge_job;
  std::string output;  // what submit.sh printed
};

// runs DIR/slurm/submit.sh (sbatch must be on PATH). Throws std::runtime_error with its
// output when it fails.
SubmittedJob SubmitSlurmJob(const std::filesystem::path& dir);

// one shard's state, read from its folder
struct ShardState {
  int index = 0;
  std::filesystem::path folder;
  bool started = false;  // the folder holds the run's manifest
  int done = 0;          // trials (study) or scenes (dataset) finished
  int expected = 0;      // of the shard; 0 until started
  int torn = 0;          // a killed writer's unfinished last line (study)
  std::string error;     // a folder that cannot be read: why
  bool complete() const { return started && error.empty() && done >= expected; }
};

struct SlurmJobStatus {
  std::string kind;
  int shards = 0;
  std::vector<ShardState> shard_states;
  bool merged = false;               // DIR/merged holds the joined result
  std::string array_job, merge_job;  // from submitted.json, when present
};

// reads DIR/slurm/job.json and every shard folder. Throws std::invalid_argument naming the
// file when DIR holds no job written by WriteSlurmJob.
SlurmJobStatus ReadSlurmJobStatus(const std::filesystem::path& dir);

// the full path of a program on PATH (a Slurm client such as squeue), or "" when absent
std::string FindOnPath(const std::string& name);

// Slurm's own view of a submitted job's tasks ("JOBID STATE REASON" per line, from squeue),
// or "" when the job was not submitted, squeue is not on PATH or it fails
std::string QuerySlurmQueue(const SlurmJobStatus& status);

// the status as a table: one line per shard, then the totals and what is left to do
std::string FormatSlurmJobStatus(const SlurmJobStatus& status, const std::filesystem::path& dir);

}  // namespace mechsearch
