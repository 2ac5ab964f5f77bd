// mechsearch profile: what every phase of heap generation and of a rollout costs
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/profile/profile.h"

namespace mechsearch::cli {

void RegisterProfileCommand(CLI::App& app) {
  struct Args {
    ProfileConfig config;
    std::string sizes = "15";
    std::string objects, json, perception = "oracle", config_file, simulator = "physical";
    CLI::App* cmd = nullptr;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("profile",
                                     "Per-phase cost table of heap generation and a policy rollout "
                                     "(one worker), with MuJoCo's step timers, and where an "
                                     "action's simulated steps go (approach, grip, lift, lift "
                                     "with the heap held, settle; steps skipped; ms per step)");
  a->cmd = cmd;
  AddSizesOption(cmd, a->sizes, "one size: every heap has it");
  cmd->add_option("--heaps", a->config.heaps, "Heaps")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", a->config.seed, "Base seed")->capture_default_str();
  cmd->add_option("--policy", a->config.policy, "Policy for the rollouts: " + PolicyNameList())
      ->capture_default_str();
  cmd->add_option("--perception", a->perception,
                  "What the policy sees: oracle masks, or rgbd (segmentation + recognition); "
                  "overrides trial.perception.mode")
      ->check(CLI::IsMember({"oracle", "rgbd"}))
      ->capture_default_str();
  AddSimulatorOption(cmd, a->simulator);
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config_file);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    FindSearchPolicy(a->config.policy);
    const SimulationConfig config = LoadCommandConfig(a->config_file);
    a->config.heap = config.heap;
    a->config.trial = config.trial;
    a->config.num_objects = SingleSize(a->sizes, "profile");
    if (a->cmd->count("--perception") > 0)
      a->config.trial.perception.mode = ParsePerceptionMode(a->perception);
    if (a->cmd->count("--simulator") > 0)
      a->config.trial.simulator = ParseSimulatorMode(a->simulator);
    const ObjectSet set = OpenObjectSet(a->objects);
    const auto start = std::chrono::steady_clock::now();
    const ProfileResult r = RunProfile(set, a->config, [&](int done, int total) {
      PrintProgress(
          "heaps", done, total,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    });
    std::printf(
        "profile: %d heaps of %d objects, policy %s: %d actions, %ld steps generating, %ld steps "
        "acting, %.1f s wall, "
        "peak RSS %.0f MB (one worker)\n",
        r.heaps, a->config.num_objects, a->config.policy.c_str(), r.actions, r.steps_heap,
        r.steps_rollout, r.wall_s, r.peak_rss_kb / 1024.0);
    std::printf("%s", ProfileTable(r).c_str());
    std::printf(
        "(heap and rollout phases: ms per heap / per action; details re-time parts of an action on "
        "the same "
        "observation; MuJoCo timers: ms per step, shares of mj_step)\n");
    std::printf("\n%s", ActionPhaseTable(r).c_str());
    if (!a->json.empty()) WriteFileAtomic(a->json, ProfileToJson(r, a->config).dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
