// The --simulator flag through the command line: reproduce runs the seed's simulator, the
// other commands the physical one unless told, and a run folder refuses the other mode.
#include <filesystem>
#include <fstream>
#include <sstream>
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

std::string SimulatorOf(const fs::path& run) {
  std::ifstream in(run / "run.json");
  return nlohmann::json::parse(in).at("config").at("trial").at("simulator").get<std::string>();
}

TEST(CliSimulator, ReproduceIsTheSeedsSimulatorStudyRunThePhysicalAndAFolderKeepsItsMode) {
  const fs::path dir = testing::FreshScratchDir("cli_simulator");
  GenerateObjectSet(dir / "objects", 40, 0, 1);
  const std::vector<std::string> small = {"--heaps",       "1",
                                          "--num-objects", "3",
                                          "--policies",    "largest-first",
                                          "--jobs",        "1",
                                          "--objects",     (dir / "objects").string()};
  auto with = [&](std::vector<std::string> head, const std::vector<std::string>& tail = {}) {
    head.insert(head.end(), small.begin(), small.end());
    head.insert(head.end(), tail.begin(), tail.end());
    return head;
  };
  // the main job: the seed's simulator, its Table I printed
  const CliRun seed = Cli(dir, with({"reproduce", "--out", (dir / "seed").string()}));
  ASSERT_EQ(seed.exit_code, 0) << seed.output;
  EXPECT_EQ(SimulatorOf(dir / "seed"), "seed");
  EXPECT_NE(seed.output.find("Table I (seed simulator, oracle perception)"), std::string::npos)
      << seed.output;
  EXPECT_TRUE(fs::exists(dir / "seed" / "report" / "report.md"));
  // study run: the physical simulator unless --simulator seed
  const CliRun physical = Cli(dir, with({"study", "run", "--out", (dir / "physical").string()}));
  ASSERT_EQ(physical.exit_code, 0) << physical.output;
  EXPECT_EQ(SimulatorOf(dir / "physical"), "physical");
  // resuming the physical folder in the seed's simulator is refused, naming the key
  const CliRun mixed = Cli(dir, with({"study", "run", "--resume", "--simulator", "seed", "--out",
                                      (dir / "physical").string()}));
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(
      mixed.output.find("'config.trial.simulator' (\"physical\" in the folder, \"seed\" now)"),
      std::string::npos)
      << mixed.output;
  // an unknown simulator is a usage error naming the flag
  const CliRun bad =
      Cli(dir, with({"study", "run", "--simulator", "bullet", "--out", (dir / "bad").string()}));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--simulator"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "run.json"));
}

}  // namespace
}  // namespace mechsearch
