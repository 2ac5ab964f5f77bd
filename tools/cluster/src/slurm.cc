// Slurm scripts for sharded jobs, their submission and their status from the shard folders.
#include "mechsearch/cluster/slurm.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "mechsearch/base/child_process.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/dataset/dataset.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kJobFormat = "mechsearch-slurm-1";
constexpr int kMaxShards = 100000;

// after the shebang of every script: user text stays in single quotes so that nothing in it
// expands, which shellcheck would otherwise flag as a mistake (SC2016)
std::string ScriptHead() {
  return "#!/bin/bash\n"
         "# every user-given word below is single-quoted on purpose: nothing in it expands\n"
         "# shellcheck disable=SC2016\n";
}

// the folder of a job's scripts
fs::path ScriptFolder(const fs::path& dir) { return dir / "slurm"; }

// throws when text cannot sit on one line of a script
void CheckOneLine(const std::string& what, const std::string& text) {
  if (text.find_first_of("\n\r") != std::string::npos)
    throw std::invalid_argument(what + " '" + text + "' holds a line break");
}

// the characters a #SBATCH line cannot carry as written: sbatch splits its directives at
// whitespace and reads quotes and backslashes there (no shell expands them, so `$(...)`,
// backticks, ';' and the like are only text to it)
const char* SbatchCharName(char c) {
  switch (c) {
    case ' ':
      return "' ' (a space)";
    case '\t':
      return "a tab";
    case '\'':
      return "\"'\" (a quote)";
    case '"':
      return "'\"' (a quote)";
    case '\\':
      return "'\\' (a backslash)";
    default:
      return nullptr;
  }
}

// throws, naming the option and the character, when text cannot sit in a #SBATCH directive
void CheckDirective(const std::string& what, const std::string& text) {
  CheckOneLine(what, text);
  for (char c : text) {
    if (const char* name = SbatchCharName(c))
      throw std::invalid_argument(what + " '" + text + "' holds " + name +
                                  ", which a #SBATCH line cannot carry");
  }
}

void CheckJob(const ShardedJob& job) {
  const std::string d = job.dir.string();
  if (d.empty() || !job.dir.is_absolute())
    throw std::invalid_argument("job folder '" + d + "' is not an absolute path");
  // #SBATCH --output takes a bare path, and '%' starts Slurm's file patterns
  if (d.find_first_of(" \t\n\r%") != std::string::npos)
    throw std::invalid_argument("job folder '" + d +
                                "' holds whitespace or '%', which Slurm's --output cannot carry");
  CheckDirective("job folder", d);
  if (job.shards < 1 || job.shards > kMaxShards)
    throw std::invalid_argument("--array " + std::to_string(job.shards) + " is outside 1-" +
                                std::to_string(kMaxShards));
  if (job.resources.cpus_per_task < 1)
    throw std::invalid_argument("--cpus-per-task " + std::to_string(job.resources.cpus_per_task) +
                                " is below 1");
  if (job.shard_command.empty()) throw std::invalid_argument("the shard command is empty");
  if (job.kind != "study" && job.kind != "dataset")
    throw std::invalid_argument("job kind '" + job.kind + "' is neither study nor dataset");
  CheckDirective("--partition", job.resources.partition);
  CheckDirective("--time", job.resources.time);
  CheckDirective("--mem", job.resources.memory);
  CheckDirective("--job-name", job.resources.job_name);
  for (const std::string& o : job.resources.extra) {
    CheckDirective("--sbatch-option", o);
    if (o.rfind("-", 0) != 0)
      throw std::invalid_argument("--sbatch-option '" + o + "' is not an option (starts with -)");
  }
  for (const std::string& w : job.shard_command) CheckOneLine("shard command word", w);
}

// the #SBATCH lines both scripts share: partition, time, memory, what the user added
std::string CommonDirectives(const SlurmResources& r) {
  std::string s;
  if (!r.partition.empty()) s += "#SBATCH --partition=" + r.partition + "\n";
  if (!r.time.empty()) s += "#SBATCH --time=" + r.time + "\n";
  if (!r.memory.empty()) s += "#SBATCH --mem=" + r.memory + "\n";
  for (const std::string& o : r.extra) s += "#SBATCH " + o + "\n";
  return s;
}

std::string Command(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& w : argv) {
    if (!s.empty()) s += ' ';
    s += ShellQuote(w);
  }
  return s;
}

}  // namespace

std::vector<std::string> ShardFolders(const ShardedJob& job) {
  std::vector<std::string> folders;
  for (int i = 0; i < job.shards; ++i) folders.push_back(ShardFolder(job.dir, i).string());
  return folders;
}

fs::path ShardFolder(const fs::path& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "shard-%03d", index);
  return dir / "shards" / name;
}

fs::path MergedFolder(const fs::path& dir) { return dir / "merged"; }

std::string ShellQuote(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-+=/.,:@") == std::string::npos;
  if (plain) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

// the array: task i runs shard i/N, resuming whatever an earlier try of it finished
std::string ArrayScript(const ShardedJob& job) {
  const SlurmResources& r = job.resources;
  const std::string dir = job.dir.string();
  const std::string n = std::to_string(job.shards);
  std::string out =
      ScriptHead() + "# mechsearch " + job.kind + ", shard i of " + n +
      " per array task (written by "
      "`mechsearch slurm " +
      job.kind +
      "`; edit freely).\n"
      "# A task that is killed, preempted or timed out and requeued resumes its shard:\n"
      "# finished " +
      (job.kind == "study" ? "trials" : "scenes") +
      " are kept and none is repeated. Submit with submit.sh, or alone:\n"
      "#   sbatch " +
      ShellQuote(dir + "/slurm/array.sbatch") + "   (sbatch --array=K ... reruns shard K)\n";
  out += "#SBATCH --job-name=" + r.job_name + "-shards\n";
  out += "#SBATCH --array=0-" + std::to_string(job.shards - 1) + "\n";
  out += "#SBATCH --ntasks=1\n";
  out += "#SBATCH --cpus-per-task=" + std::to_string(r.cpus_per_task) + "\n";
  out += CommonDirectives(r);
  out += "#SBATCH --requeue\n";
  out += "#SBATCH --open-mode=append\n";
  out += "#SBATCH --output=" + dir + "/logs/shard-%a.log\n";
  out += "set -euo pipefail\n";
  out += "i=${SLURM_ARRAY_TASK_ID:?this is an array job: submit it with sbatch}\n";
  out += "shard_dir=" + ShellQuote(dir) + "/shards/shard-$(printf %03d \"$i\")\n";
  out += "echo \"mechsearch shard $i/" + n +
         " on $(hostname -s): job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}, "
         "$(date -u +%FT%TZ)\"\n";
  out += "exec " + Command(job.shard_command) + " --shard \"$i/" + n +
         "\" --resume --out \"$shard_dir\" --jobs \"${SLURM_CPUS_PER_TASK:-" +
         std::to_string(r.cpus_per_task) + "}\"\n";
  return out;
}

// the join: once every task succeeded (afterok, set by submit.sh)
std::string MergeScript(const ShardedJob& job) {
  const SlurmResources& r = job.resources;
  const std::string dir = job.dir.string();
  const std::string n = std::to_string(job.shards);
  const std::vector<std::string> folders = ShardFolders(job);
  std::string out = ScriptHead() + "# mechsearch " + job.kind + ": joins the " + n +
                    " shards into " + dir + "/merged (written by `mechsearch slurm " + job.kind +
                    "`).\n"
                    "# submit.sh submits it to run after every array task succeeded; run it alone\n"
                    "# (bash or sbatch) once `mechsearch slurm status " +
                    ShellQuote(dir) + "` says all are done.\n";
  out += "#SBATCH --job-name=" + r.job_name + "-merge\n";
  out += "#SBATCH --ntasks=1\n";
  out += "#SBATCH --cpus-per-task=1\n";
  out += CommonDirectives(r);
  out += "#SBATCH --kill-on-invalid-dep=yes\n";
  out += "#SBATCH --open-mode=append\n";
  out += "#SBATCH --output=" + dir + "/logs/merge.log\n";
  out += "set -euo pipefail\n";
  for (const std::vector<std::string>& argv : job.merge_commands) {
    std::vector<std::string> expanded;
    for (const std::string& w : argv) {
      if (w == "{shards}") {
        expanded.insert(expanded.end(), folders.begin(), folders.end());
      } else {
        expanded.push_back(w);
      }
    }
    out += Command(expanded) + "\n";
  }
  return out;
}

// submit both, the join after the array
std::string SubmitScript(const ShardedJob& job) {
  const std::string dir = job.dir.string();
  const std::string n = std::to_string(job.shards);
  std::string out =
      ScriptHead() +
      "# submits the array job, then the merge to run once every task succeeded\n"
      "set -euo pipefail\n"
      "cd " +
      ShellQuote(dir) +
      "\n"
      "array=$(sbatch --parsable slurm/array.sbatch)\n"
      "array=${array%%;*}\n"
      "merge=$(sbatch --parsable --dependency=afterok:\"$array\" slurm/merge.sbatch)\n"
      "merge=${merge%%;*}\n"
      "printf '{\"array_job\": \"%s\", \"merge_job\": \"%s\"}\\n' \"$array\" \"$merge\" "
      "> slurm/submitted.json.tmp\n"
      "mv slurm/submitted.json.tmp slurm/submitted.json\n"
      "printf 'array job %s: " +
      n + " tasks, shards in %s, logs in %s\\n' \"$array\" " + ShellQuote(dir + "/shards") + " " +
      ShellQuote(dir + "/logs") +
      "\n"
      "printf 'merge job %s: after every task succeeded, into %s\\n' \"$merge\" " +
      ShellQuote(dir + "/merged") +
      "\n"
      "printf 'progress: mechsearch slurm status %s\\n' " +
      ShellQuote(ShellQuote(dir)) + "\n";
  return out;
}

}  // namespace

SlurmScripts MakeSlurmScripts(const ShardedJob& job) {
  CheckJob(job);
  SlurmScripts s;
  s.array = ArrayScript(job);
  s.merge = MergeScript(job);
  s.submit = SubmitScript(job);
  return s;
}

json SlurmJobJson(const ShardedJob& job) {
  const std::vector<std::string> folders = ShardFolders(job);
  const SlurmResources& r = job.resources;
  return {{"format", kJobFormat},
          {"kind", job.kind},
          {"dir", job.dir.string()},
          {"shards", job.shards},
          {"shard_folders", folders},
          {"merged", MergedFolder(job.dir).string()},
          {"shard_command", job.shard_command},
          {"merge_commands", job.merge_commands},
          {"resources",
           {{"partition", r.partition},
            {"time", r.time},
            {"memory", r.memory},
            {"cpus_per_task", r.cpus_per_task},
            {"extra", r.extra},
            {"job_name", r.job_name}}}};
}

fs::path WriteSlurmJob(const ShardedJob& job) {
  const SlurmScripts s = MakeSlurmScripts(job);
  const fs::path scripts = ScriptFolder(job.dir);
  fs::create_directories(scripts);
  fs::create_directories(job.dir / "logs");
  fs::create_directories(job.dir / "shards");
  // the scripts first, the job's description last: job.json means a whole job
  for (const auto& [name, text] : {std::pair{"array.sbatch", &s.array},
                                   {"merge.sbatch", &s.merge},
                                   {"submit.sh", &s.submit}}) {
    WriteFileAtomic(scripts / name, *text);
    fs::permissions(scripts / name, fs::perms::owner_all | fs::perms::group_read |
                                        fs::perms::group_exec | fs::perms::others_read |
                                        fs::perms::others_exec);
  }
  WriteFileAtomic(scripts / "job.json", SlurmJobJson(job).dump(2) + "\n");
  return scripts;
}

SubmittedJob SubmitSlurmJob(const fs::path& dir) {
  const fs::path scripts = ScriptFolder(dir);
  const fs::path log = scripts / "submit.log";
  std::error_code ec;
  fs::remove(log, ec);
  const ChildStatus st = RunChild({"/bin/bash", (scripts / "submit.sh").string()}, {}, log);
  SubmittedJob job;
  if (fs::exists(log, ec)) job.output = ReadFile(log);
  if (st.end != ChildStatus::End::kExited || st.exit_code != 0) {
    throw std::runtime_error((scripts / "submit.sh").string() + " failed" +
                             (st.end == ChildStatus::End::kExited
                                  ? " (exit " + std::to_string(st.exit_code) + ")"
                                  : "") +
                             ": " + job.output);
  }
  const json ids = ParseJson(ReadFile(scripts / "submitted.json"));
  job.array_job = ids.at("array_job").get<std::string>();
  job.merge_job = ids.at("merge_job").get<std::string>();
  return job;
}

SlurmJobStatus ReadSlurmJobStatus(const fs::path& dir) {
  const fs::path file = ScriptFolder(dir) / "job.json";
  json job;
  SlurmJobStatus status;
  std::vector<std::string> folders;
  try {
    job = ParseJson(ReadFile(file));
    if (job.at("format").get<std::string>() != kJobFormat)
      throw std::invalid_argument("format " + job.at("format").dump() + ", expected " + kJobFormat);
    status.kind = job.at("kind").get<std::string>();
    status.shards = job.at("shards").get<int>();
    folders = job.at("shard_folders").get<std::vector<std::string>>();
    if (static_cast<int>(folders.size()) != status.shards)
      throw std::invalid_argument("shard_folders does not list every shard");
  } catch (const std::exception& e) {
    throw std::invalid_argument(file.string() + ": not a job written by `mechsearch slurm` (" +
                                e.what() + ")");
  }
  std::error_code ec;
  for (int i = 0; i < status.shards; ++i) {
    ShardState s;
    s.index = i;
    s.folder = folders[static_cast<size_t>(i)];
    try {
      if (status.kind == "study" && fs::exists(s.folder / "run.json", ec)) {
        const RunProgress p = ReadRunProgress(s.folder);
        s.started = true;
        s.done = p.trials_done;
        s.expected = p.trials_expected;
        s.torn = p.torn_lines;
      } else if (status.kind == "dataset" && fs::exists(s.folder / "dataset.json", ec)) {
        const DatasetShardProgress p = ReadDatasetShardProgress(s.folder, i, status.shards);
        s.started = true;
        s.done = p.heaps_complete;
        s.expected = p.heaps_expected;
      }
    } catch (const std::exception& e) {
      s.error = e.what();
    }
    status.shard_states.push_back(s);
  }
  const fs::path merged = MergedFolder(dir);
  status.merged = fs::exists(merged / (status.kind == "study" ? "trials.jsonl" : "coco"), ec);
  if (fs::exists(ScriptFolder(dir) / "submitted.json", ec)) {
    try {
      const json ids = ParseJson(ReadFile(ScriptFolder(dir) / "submitted.json"));
      status.array_job = ids.at("array_job").get<std::string>();
      status.merge_job = ids.at("merge_job").get<std::string>();
    } catch (const std::exception&) {
      // a hand-edited or torn file: the ids are only shown
    }
  }
  return status;
}

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');) {
    if (!d.empty() && ::access((fs::path(d) / name).c_str(), X_OK) == 0)
      return (fs::path(d) / name).string();
  }
  return "";
}

std::string QuerySlurmQueue(const SlurmJobStatus& status) {
  if (status.array_job.empty()) return "";
  const std::string squeue = FindOnPath("squeue");
  if (squeue.empty()) return "";
  const fs::path out =
      fs::temp_directory_path() / ("mechsearch-squeue-" + std::to_string(::getpid()) + ".txt");
  const ChildStatus st = RunChild(
      {squeue, "-h", "-r", "-j", status.array_job + "," + status.merge_job, "-o", "%i %T %r"},
      {.timeout_s = 30}, out);
  std::error_code ec;
  std::string text = fs::exists(out, ec) ? ReadFile(out) : "";
  fs::remove(out, ec);
  return st.end == ChildStatus::End::kExited && st.exit_code == 0 ? text : "";
}

std::string FormatSlurmJobStatus(const SlurmJobStatus& status, const fs::path& dir) {
  const char* unit = status.kind == "study" ? "trials" : "scenes";
  std::ostringstream out;
  if (!status.array_job.empty()) {
    out << "array job " << status.array_job << ", merge job " << status.merge_job << "\n";
  }
  char line[512];
  std::snprintf(line, sizeof(line), "%-6s %-12s %-13s %s\n", "shard", unit, "state", "folder");
  out << line;
  int done = 0, expected = 0, complete = 0, started = 0;
  for (const ShardState& s : status.shard_states) {
    std::string state, count = "-";
    if (!s.error.empty()) {
      state = "unreadable";
    } else if (!s.started) {
      state = "not started";
    } else {
      count = std::to_string(s.done) + "/" + std::to_string(s.expected);
      state = s.complete() ? "done" : (s.torn > 0 ? "partial (torn)" : "partial");
      done += s.done;
      expected += s.expected;
      ++started;
      if (s.complete()) ++complete;
    }
    const std::string shard = std::to_string(s.index) + "/" + std::to_string(status.shards);
    std::snprintf(line, sizeof(line), "%-6s %-12s %-13s %s%s\n", shard.c_str(), count.c_str(),
                  state.c_str(), s.folder.string().c_str(),
                  s.error.empty() ? "" : (": " + s.error).c_str());
    out << line;
  }
  out << complete << " of " << status.shards << " shards done, " << started << " started; " << done
      << " of " << expected << " " << unit << " of the started shards finished\n";
  if (status.merged) {
    out << "merged: " << MergedFolder(dir).string() << "\n";
  } else if (complete == status.shards) {
    out << "every shard is done; not merged yet (the merge job runs next, or: bash "
        << (ScriptFolder(dir) / "merge.sbatch").string() << ")\n";
  } else {
    out << "not merged: " << status.shards - complete
        << " shards to finish (a failed task: sbatch --array=K "
        << (ScriptFolder(dir) / "array.sbatch").string() << ", then sbatch "
        << (ScriptFolder(dir) / "merge.sbatch").string() << ")\n";
  }
  return out.str();
}

}  // namespace mechsearch
