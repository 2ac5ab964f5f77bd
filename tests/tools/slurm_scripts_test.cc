// The Slurm scripts of a sharded job: what each script says to Slurm and to bash, the
// refusal of settings they cannot carry, and the status of a job from its folders.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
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

// every file under dir, as paths relative to it
std::vector<std::string> FilesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files.push_back(fs::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(SlurmScripts, NamesThatAShellWouldRunRunNothingAndThePathsPrintedAreTheRealOnes) {
  const fs::path scratch = testing::FreshScratchDir("slurm_hostile");
  // a stand-in sbatch that answers with a job id, as `sbatch --parsable` does
  const fs::path bin = scratch / "bin";
  fs::create_directories(bin);
  WriteFileAtomic(bin / "sbatch", "#!/bin/sh\necho 4242\n");
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const std::string shellcheck = FindOnPath("shellcheck");
  const std::vector<std::string> hostile = {"y$(touch${IFS}PWNED)",
                                            "b`touch${IFS}PWNED`",
                                            "s;touch${IFS}PWNED",
                                            "a&&touch${IFS}PWNED",
                                            "p|touch${IFS}PWNED",
                                            "star*",
                                            "-lead",
                                            "$HOME{x}"};
  for (const std::string& name : hostile) {
    for (const char* kind : {"study", "dataset"}) {
      const fs::path work = scratch / "w";
      fs::remove_all(work);
      fs::create_directories(work);
      // the name in every string that enters the scripts: the folder, the commands' words,
      // partition, time, memory, job name and an sbatch option
      ShardedJob job = SmallJob(work / ("jobs" + std::string(kind)) / name);
      job.kind = kind;
      job.shard_command.push_back("--objects");
      job.shard_command.push_back((work / name).string());
      job.merge_commands[0].push_back(name);
      job.resources.partition = name;
      job.resources.time = name;
      job.resources.memory = name;
      job.resources.job_name = name;
      job.resources.extra = {"--comment=" + name};
      const fs::path scripts = WriteSlurmJob(job);
      for (const char* script : {"array.sbatch", "merge.sbatch", "submit.sh"}) {
        const fs::path file = scripts / script;
        EXPECT_EQ(RunChild({"/bin/bash", "-n", file.string()}, {}).exit_code, 0) << file;
        if (!shellcheck.empty()) {
          const fs::path report = scratch / "shellcheck.txt";
          const ChildStatus st = RunChild({shellcheck, "-s", "bash", file.string()}, {}, report);
          EXPECT_EQ(st.exit_code, 0) << file << ":\n" << ReadFile(report);
        }
      }
      // submit.sh as --submit runs it, with the stand-in sbatch first on PATH
      const std::vector<std::string> before = FilesUnder(work);
      const fs::path out = scratch / "submit.txt";
      const ChildStatus st =
          RunChild({"/bin/bash", "-c",
                    "cd " + ShellQuote(work.string()) + " && PATH=" + ShellQuote(bin.string()) +
                        ":\"$PATH\" bash " + ShellQuote((scripts / "submit.sh").string())},
                   {}, out);
      const std::string printed = ReadFile(out);
      EXPECT_EQ(st.exit_code, 0) << name << ": " << printed;
      // it made its record and nothing else; the folder it names is the real one
      std::vector<std::string> after = FilesUnder(work), made;
      std::set_difference(after.begin(), after.end(), before.begin(), before.end(),
                          std::back_inserter(made));
      EXPECT_EQ(made, std::vector<std::string>{fs::relative(scripts / "submitted.json", work)})
          << name;
      EXPECT_FALSE(fs::exists(scratch / "PWNED") || fs::exists(work / "PWNED")) << name;
      EXPECT_NE(printed.find((job.dir / "shards").string()), std::string::npos)
          << name << ": " << printed;
      EXPECT_NE(printed.find("slurm status " + ShellQuote(job.dir.string())), std::string::npos)
          << name << ": " << printed;
    }
  }
  // what a #SBATCH line cannot carry is refused, naming the option and the character
  for (const std::string bad : {"it's", "say\"hi\"", "back\\slash", "two words"}) {
    ShardedJob job = SmallJob(scratch / "ok");
    job.resources.partition = bad;
    try {
      MakeSlurmScripts(job);
      ADD_FAILURE() << "--partition '" << bad << "' accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--partition"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("#SBATCH line cannot carry"), std::string::npos)
          << e.what();
    }
  }
  try {
    MakeSlurmScripts(SmallJob(scratch / "it's"));
    ADD_FAILURE() << "a job folder with a quote accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("job folder"), std::string::npos) << e.what();
  }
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
