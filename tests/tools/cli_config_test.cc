// Flags over a configuration file: a flag given overrides the file, a flag not given leaves
// the file's value (heap.num_objects against --num-objects), and settings the chosen
// simulator cannot run are refused before anything is written.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/cli_run.h"
#include "../support/scratch_dir.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

using testing::Cli;
using testing::CliRun;

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

TEST(CliConfig, NumObjectsFromTheFileUnlessTheFlagIsGiven) {
  const fs::path dir = testing::FreshScratchDir("cli_config_sizes");
  GenerateObjectSet(dir / "objects", 40, 0, 1);
  const fs::path config = dir / "four.json";
  std::ofstream(config) << R"({"heap": {"num_objects": 4}})";
  const std::string objects = (dir / "objects").string();
  // heap: the file's 4 without the flag, the flag's 3 with it
  const CliRun file = Cli(dir, {"heap", "--seed", "1", "--objects", objects, "--config",
                                config.string(), "--out", (dir / "file").string()});
  ASSERT_EQ(file.exit_code, 0) << file.output;
  EXPECT_EQ(ReadJson(dir / "file" / "heap.json").at("num_objects"), 4);
  const CliRun flag =
      Cli(dir, {"heap", "--seed", "1", "--objects", objects, "--config", config.string(),
                "--num-objects", "3", "--out", (dir / "flag").string()});
  ASSERT_EQ(flag.exit_code, 0) << flag.output;
  EXPECT_EQ(ReadJson(dir / "flag" / "heap.json").at("num_objects"), 3);
  // no file: the flag's default
  const CliRun plain =
      Cli(dir, {"heap", "--seed", "1", "--objects", objects, "--out", (dir / "plain").string()});
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(ReadJson(dir / "plain" / "heap.json").at("num_objects"), 15);
  // a dumped configuration does not fix a size; a file that sets one keeps it in the dump
  const CliRun dump = Cli(dir, {"config"});
  ASSERT_EQ(dump.exit_code, 0) << dump.output;
  EXPECT_EQ(dump.output.find("\"num_objects\""), std::string::npos) << dump.output;
  const CliRun kept = Cli(dir, {"config", "--config", config.string()});
  ASSERT_EQ(kept.exit_code, 0) << kept.output;
  EXPECT_NE(kept.output.find("\"num_objects\": 4"), std::string::npos) << kept.output;
  // an impossible size in the file is the file's fault, named as such
  const fs::path bad = dir / "bad.json";
  std::ofstream(bad) << R"({"heap": {"num_objects": 0}})";
  const CliRun wrong = Cli(dir, {"heap", "--seed", "1", "--objects", objects, "--config",
                                 bad.string(), "--out", (dir / "wrong").string()});
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.output.find("bad.json"), std::string::npos) << wrong.output;
  EXPECT_EQ(wrong.output.find("--num-objects"), std::string::npos) << wrong.output;
  // study run records the size it ran: the file's
  const CliRun study = Cli(
      dir, {"study", "run", "--heaps", "1", "--policies", "largest-first", "--jobs", "1",
            "--objects", objects, "--config", config.string(), "--out", (dir / "study").string()});
  ASSERT_EQ(study.exit_code, 0) << study.output;
  EXPECT_EQ(ReadJson(dir / "study" / "run.json").at("sizes"), nlohmann::json::array({4}));
}

TEST(CliConfig, AMassCapUnderTheSeedSimulatorIsRefusedBeforeAnyTrial) {
  const fs::path dir = testing::FreshScratchDir("cli_config_cap");
  GenerateObjectSet(dir / "objects", 40, 0, 1);
  const fs::path config = dir / "cap.json";
  std::ofstream(config) << R"({"heap": {"max_object_mass": 0.5}})";
  const CliRun seed = Cli(
      dir, {"study", "run", "--simulator", "seed", "--heaps", "1", "--num-objects", "3",
            "--policies", "largest-first", "--jobs", "1", "--objects", (dir / "objects").string(),
            "--config", config.string(), "--out", (dir / "seed").string()});
  EXPECT_EQ(seed.exit_code, 1);
  EXPECT_NE(seed.output.find("heap.max_object_mass works only with the physical simulator"),
            std::string::npos)
      << seed.output;
  EXPECT_FALSE(fs::exists(dir / "seed" / "run.json"));
  EXPECT_FALSE(fs::exists(dir / "seed" / "trials.jsonl"));
}

}  // namespace
}  // namespace mechsearch
