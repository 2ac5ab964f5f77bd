// The Slurm scripts of a sharded job: what each script says to Slurm and to bash, the
// refusal of settings they cannot carry, and the status of a job from its folders.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/scratch_dir.h"
#include "mechsearch/base/child_process.h"
#include "mechsearch/base/io.h"
#include "mechsearch/cluster/slurm.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

ShardedJob SmallJob(const fs::path& dir) {
  ShardedJob job;
  job.kind = "study";
  job.dir = dir;
  job.shards = 3;
  job.shard_command = {"/opt/ms/bin/mechsearch", "study", "run", "--heaps", "7"};
  job.merge_commands = {{"/opt/ms/bin/mechsearch", "study", "merge", "{shards}", "--out", "m"}};
  return job;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// what bash makes of `printf %s WORD`
std::string BashEcho(const fs::path& scratch, const std::string& word) {
  const fs::path out = scratch / "echo.txt";
  fs::remove(out);
  const ChildStatus st = RunChild({"/bin/bash", "-c", "printf %s " + ShellQuote(word)}, {}, out);
  EXPECT_EQ(st.end, ChildStatus::End::kExited);
  return ReadFile(out);
}

TEST(ShellQuote, BashReadsBackEveryWordAsGiven) {
  const fs::path dir = testing::FreshScratchDir("shell_quote");
  EXPECT_EQ(ShellQuote("/usr/bin/mechsearch"), "/usr/bin/mechsearch");
  EXPECT_EQ(ShellQuote("--num-objects=10,15"), "--num-objects=10,15");
  for (const std::string word : {"a b", "it's", "$HOME", "`date`", "x;rm -rf y", "*", "", "\"q\"",
                                 "tab\there", "back\\slash", "'"}) {
    EXPECT_EQ(BashEcho(dir, word), word) << "quoted as " << ShellQuote(word);
  }
}

TEST(SlurmScripts, TheArrayRunsShardIOfNWithResumeIntoItsOwnFolder) {
  ShardedJob job = SmallJob("/scratch/job");
  job.resources.partition = "short";
  job.resources.time = "1:30:00";
  job.resources.memory = "6G";
  job.resources.cpus_per_task = 4;
  job.resources.extra = {"--account=lab", "--qos=low"};
  const SlurmScripts s = MakeSlurmScripts(job);
  for (const std::string line :
       {"#SBATCH --array=0-2", "#SBATCH --cpus-per-task=4", "#SBATCH --partition=short",
        "#SBATCH --time=1:30:00", "#SBATCH --mem=6G", "#SBATCH --account=lab", "#SBATCH --qos=low",
        "#SBATCH --requeue", "#SBATCH --open-mode=append",
        "#SBATCH --output=/scratch/job/logs/shard-%a.log"}) {
    const auto lines = Lines(s.array);
    EXPECT_NE(std::find(lines.begin(), lines.end(), line), lines.end()) << line << "\n" << s.array;
  }
  EXPECT_NE(s.array.find("exec /opt/ms/bin/mechsearch study run --heaps 7 --shard \"$i/3\" "
                         "--resume --out \"$shard_dir\" --jobs \"${SLURM_CPUS_PER_TASK:-4}\""),
            std::string::npos)
      << s.array;
  EXPECT_NE(s.array.find("shard_dir=/scratch/job/shards/shard-$(printf %03d \"$i\")"),
            std::string::npos);
  // the merge names every shard folder in order, after every array task succeeded
  EXPECT_NE(s.merge.find("merge /scratch/job/shards/shard-000 /scratch/job/shards/shard-001 "
                         "/scratch/job/shards/shard-002 --out m"),
            std::string::npos)
      << s.merge;
  EXPECT_NE(s.merge.find("#SBATCH --kill-on-invalid-dep=yes"), std::string::npos);
  EXPECT_EQ(s.merge.find("--array"), std::string::npos);
  EXPECT_NE(s.submit.find("--dependency=afterok:\"$array\" slurm/merge.sbatch"), std::string::npos)
      << s.submit;
  // no resource line where none was asked for
  const SlurmScripts plain = MakeSlurmScripts(SmallJob("/scratch/job"));
  for (const char* flag : {"--partition", "--time", "--mem"}) {
    EXPECT_EQ(plain.array.find(flag), std::string::npos) << flag;
    EXPECT_EQ(plain.merge.find(flag), std::string::npos) << flag;
  }
}

TEST(SlurmScripts, EverySbatchLineComesBeforeTheFirstCommand) {
  // sbatch stops reading #SBATCH lines at the first command: a later one is silently ignored
  ShardedJob job = SmallJob("/scratch/job");
  job.resources.extra = {"--account=lab"};
  const SlurmScripts s = MakeSlurmScripts(job);
  for (const std::string* script : {&s.array, &s.merge}) {
    bool command_seen = false;
    int directives = 0;
    for (const std::string& line : Lines(*script)) {
      if (line.rfind("#SBATCH", 0) == 0) {
        EXPECT_FALSE(command_seen) << "directive after a command: " << line;
        ++directives;
      } else if (!line.empty() && line[0] != '#') {
        command_seen = true;
      }
    }
    EXPECT_GE(directives, 5);
    EXPECT_TRUE(command_seen);
  }
}

TEST(SlurmScripts, SettingsTheScriptsCannotCarryAreRefusedNamingThem) {
  auto refused = [](const ShardedJob& job, const std::string& needle) {
    try {
      MakeSlurmScripts(job);
      ADD_FAILURE() << "accepted; expected an error naming " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused(SmallJob("relative/job"), "not an absolute path");
  refused(SmallJob("/scratch/my job"), "whitespace");
  refused(SmallJob("/scratch/100%"), "'%'");
  ShardedJob j = SmallJob("/scratch/job");
  j.shards = 0;
  refused(j, "--array 0");
  j = SmallJob("/scratch/job");
  j.resources.cpus_per_task = 0;
  refused(j, "--cpus-per-task 0");
  j = SmallJob("/scratch/job");
  j.resources.partition = "a\n#SBATCH --exclusive";
  refused(j, "--partition");
  j = SmallJob("/scratch/job");
  j.resources.extra = {"account=lab"};
  refused(j, "--sbatch-option 'account=lab'");
  j = SmallJob("/scratch/job");
  j.shard_command.clear();
  refused(j, "shard command");
}

TEST(SlurmJob, WrittenScriptsAreExecutableAndAFreshJobReadsAsNotStarted) {
  const fs::path dir = testing::FreshScratchDir("slurm_job");
  const ShardedJob job = SmallJob(dir);
  const fs::path scripts = WriteSlurmJob(job);
  for (const char* name : {"array.sbatch", "merge.sbatch", "submit.sh"}) {
    EXPECT_EQ(::access((scripts / name).c_str(), X_OK), 0) << name;
  }
  EXPECT_TRUE(fs::is_directory(dir / "logs"));
  // bash accepts every script as written
  for (const char* name : {"array.sbatch", "merge.sbatch", "submit.sh"}) {
    const ChildStatus st = RunChild({"/bin/bash", "-n", (scripts / name).string()}, {});
    EXPECT_EQ(st.exit_code, 0) << name;
  }
  const SlurmJobStatus status = ReadSlurmJobStatus(dir);
  EXPECT_EQ(status.kind, "study");
  ASSERT_EQ(status.shards, 3);
  ASSERT_EQ(status.shard_states.size(), 3u);
  for (const ShardState& s : status.shard_states) {
    EXPECT_FALSE(s.started);
    EXPECT_EQ(s.folder, ShardFolder(dir, s.index));
  }
  EXPECT_FALSE(status.merged);
  const std::string table = FormatSlurmJobStatus(status, dir);
  EXPECT_NE(table.find("0 of 3 shards done, 0 started"), std::string::npos) << table;
  EXPECT_NE(table.find("not started"), std::string::npos) << table;
  // a folder with no job is named in the error
  const fs::path empty = testing::FreshScratchDir("slurm_no_job");
  try {
    ReadSlurmJobStatus(empty);
    ADD_FAILURE() << "a folder without a job was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find((empty / "slurm" / "job.json").string()),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mechsearch
