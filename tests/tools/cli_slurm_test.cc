// mechsearch slurm through the command line, without a cluster: the scripts it writes, the
// configuration it pins, the refusal of a folder that holds another job, and the status.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/cli_run.h"
#include "../support/scratch_dir.h"
#include "mechsearch/base/io.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

using testing::Cli;
using CliOutput = testing::CliRun;

TEST(CliSlurm, WritesTheScriptsPinsTheConfigurationAndRefusesAFolderOfAnotherJob) {
  const fs::path dir = testing::FreshScratchDir("cli_slurm");
  GenerateObjectSet(dir / "objects", 40, 0, 1);
  const fs::path job = dir / "job";
  auto study = [&](const std::string& heaps) {
    return std::vector<std::string>{"slurm",         "study",
                                    "--array",       "3",
                                    "--heaps",       heaps,
                                    "--num-objects", "4",
                                    "--policies",    "random",
                                    "--simulator",   "seed",
                                    "--objects",     (dir / "objects").string(),
                                    "--dir",         job.string()};
  };
  const CliOutput written = Cli(dir, study("5"));
  ASSERT_EQ(written.exit_code, 0) << written.output;
  EXPECT_NE(written.output.find("submit with: bash " + (job / "slurm" / "submit.sh").string()),
            std::string::npos)
      << written.output;
  // the task command runs this program on the pinned configuration, which holds the flags
  const std::string array = ReadFile(job / "slurm" / "array.sbatch");
  EXPECT_NE(array.find(std::string(MECHSEARCH_CLI) + " study run --policies random "
                                                     "--num-objects 4 --heaps 5 --seed 0"),
            std::string::npos)
      << array;
  EXPECT_NE(array.find("--config " + (job / "slurm" / "config.json").string()), std::string::npos);
  const nlohmann::json config = nlohmann::json::parse(ReadFile(job / "slurm" / "config.json"));
  EXPECT_EQ(config.at("trial").at("simulator"), "seed");
  // the same job again is fine; another one in the same folder is refused, nothing changed
  EXPECT_EQ(Cli(dir, study("5")).exit_code, 0);
  const CliOutput other = Cli(dir, study("6"));
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.output.find("holds another job"), std::string::npos) << other.output;
  EXPECT_EQ(ReadFile(job / "slurm" / "array.sbatch"), array);
  // nothing has run: every shard is waiting
  const CliOutput status = Cli(dir, {"slurm", "status", job.string()});
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("0 of 3 shards done, 0 started"), std::string::npos)
      << status.output;
  // bad input is refused before anything is written
  const CliOutput unknown =
      Cli(dir, {"slurm", "study", "--array", "2", "--policies", "nosuch", "--objects",
                (dir / "objects").string(), "--dir", (dir / "job2").string()});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.output.find("nosuch"), std::string::npos) << unknown.output;
  EXPECT_FALSE(fs::exists(dir / "job2" / "slurm" / "array.sbatch"));
  const CliOutput spaced = Cli(dir, {"slurm", "study", "--array", "2", "--objects",
                                     (dir / "objects").string(), "--dir", (dir / "a b").string()});
  EXPECT_EQ(spaced.exit_code, 1);
  EXPECT_NE(spaced.output.find("whitespace"), std::string::npos) << spaced.output;
  // a dataset job: generate per shard, then merge requiring every scene, then verify
  const CliOutput dataset =
      Cli(dir, {"slurm", "dataset", "--array", "2", "--heaps", "4", "--views", "1", "--num-objects",
                "3-4", "--objects", (dir / "objects").string(), "--dir", (dir / "data").string()});
  ASSERT_EQ(dataset.exit_code, 0) << dataset.output;
  const std::string merge = ReadFile(dir / "data" / "slurm" / "merge.sbatch");
  EXPECT_NE(merge.find("dataset merge " + (dir / "data" / "shards" / "shard-000").string() + " " +
                       (dir / "data" / "shards" / "shard-001").string() + " --out " +
                       (dir / "data" / "merged").string() + " --require-complete"),
            std::string::npos)
      << merge;
  EXPECT_NE(merge.find("dataset verify " + (dir / "data" / "merged").string()), std::string::npos);
}

}  // namespace
}  // namespace mechsearch
