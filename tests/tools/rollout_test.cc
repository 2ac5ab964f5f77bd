// rollout: the trial it shows is the study's trial of that policy on that heap, with a
// picture per action and its record beside them.
#include <filesystem>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/evaluation/rollout.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

class RolloutTest : public testing::MujocoTest {};

TEST_F(RolloutTest, TheTrialShownIsTheStudysTrial) {
  const ObjectSet& set = testing::SmallObjectSet();
  // the study's trial: heap 1 of size 5
  BenchConfig study;
  study.policies = {"largest-first"};
  study.sizes = {5};
  study.heaps = 2;
  study.seed = 4;
  const auto run = testing::TempDir("rollout_study");
  std::filesystem::remove_all(run);
  RunBench(set, study, run, false);
  const TrialRecord* expected = nullptr;
  const std::vector<TrialRecord> trials = ReadTrials(run / "trials.jsonl");
  for (const TrialRecord& t : trials) {
    if (t.heap_index == 1) expected = &t;
  }
  ASSERT_NE(expected, nullptr);
  // the rollout of it
  RolloutConfig c;
  c.num_objects = 5;
  c.heap = 1;
  c.seed = 4;
  c.out = testing::TempDir("rollout_out");
  std::filesystem::remove_all(c.out);
  int steps = 0;
  const TrialRecord t =
      RunRollout(set, SimulationConfig{}, c, [&](int step, const ActionRecord& r) {
        EXPECT_EQ(step, ++steps);
        // the printed line starts with the action's number and names its primitive
        const std::string line = RolloutActionLine(step, r);
        EXPECT_EQ(std::stoi(line.substr(0, 4)), step) << line;
        EXPECT_NE(line.find(PrimitiveName(r.primitive)), std::string::npos) << line;
      });
  EXPECT_EQ(TrialOutcomeJson(t), TrialOutcomeJson(*expected));
  EXPECT_EQ(steps, t.num_actions());
  // a picture per action, the camera's size, and the record beside them
  for (int k = 1; k <= steps; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "action_%02d.png", k);
    EXPECT_EQ(CheckPngHeader(c.out / name),
              cv::Size(study.heap.camera.width, study.heap.camera.height))
        << name;
  }
  EXPECT_FALSE(std::filesystem::exists(c.out / "action_00.png"));
  EXPECT_TRUE(std::filesystem::exists(c.out / "trial.json"));
  // perception other than the oracle is refused
  SimulationConfig rgbd;
  rgbd.trial.perception.mode = PerceptionMode::kRgbd;
  EXPECT_THROW(RunRollout(set, rgbd, c), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
