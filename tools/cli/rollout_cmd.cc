// mechsearch rollout: one trial of the study, shown action by action (pictures, video)
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/evaluation/rollout.h"

namespace mechsearch::cli {

void RegisterRolloutCommand(CLI::App& app) {
  struct Args {
    RolloutConfig rollout;
    std::string sizes = "15";
    std::string objects, out, video, config, simulator = "physical";
  };
  auto a = std::make_shared<Args>();
  RolloutConfig& r = a->rollout;
  CLI::App* cmd = app.add_subcommand("rollout",
                                     "Run one policy on one heap of the study and write a picture "
                                     "of every action (what study run runs, shown; oracle "
                                     "perception)");
  cmd->add_option("--policy", r.policy, "Policy: " + PolicyNameList())->capture_default_str();
  AddSizesOption(cmd, a->sizes, "one size: the study's N of the trial");
  cmd->add_option("--heap", r.heap, "Heap index within the study (a trial's heap_index)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--seed", r.seed, "Base seed of the study")->capture_default_str();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  AddSimulatorOption(cmd, a->simulator);
  cmd->add_option("--out", a->out, "Folder for action_NN.png and trial.json")->required();
  cmd->add_option(
      "--video", a->video,
      "Also write the executed motion, seen by the overhead camera, to this .avi (MJPEG)");
  cmd->add_option("--video-every", r.video_every,
                  "Simulated steps per video frame (5 = 50 frames/s of simulated time)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    RolloutConfig rollout = a->rollout;
    rollout.num_objects = SingleSize(a->sizes, "rollout");
    rollout.out = a->out;
    rollout.video = a->video;
    SimulationConfig config = LoadCommandConfig(a->config);
    if (cmd->count("--simulator") > 0) config.trial.simulator = ParseSimulatorMode(a->simulator);
    if (config.trial.perception.mode != PerceptionMode::kOracle) {
      throw CLI::ValidationError(
          "--config", "rollout shows oracle trials: set trial.perception.mode to oracle");
    }
    const ObjectSet set = OpenObjectSet(a->objects);
    std::fputs(RolloutHeader().c_str(), stdout);
    const TrialRecord t =
        RunRollout(set, config, rollout, [](int step, const ActionRecord& record) {
          std::fputs(RolloutActionLine(step, record).c_str(), stdout);
        });
    std::printf("rollout: %s after %d actions (%s) target %d, %.2f s wall\n", TrialEndName(t.end),
                t.num_actions(), t.reason.c_str(), t.target, t.wall_s);
  });
}

}  // namespace mechsearch::cli
