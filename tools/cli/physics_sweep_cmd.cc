// mechsearch physics-sweep: the speed/stability trade-off of each physics setting, measured
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/evaluation/physics_sweep.h"

namespace mechsearch::cli {

void RegisterPhysicsSweepCommand(CLI::App& app) {
  struct Args {
    PhysicsSweepConfig sweep;
    std::string sizes = "15";
    std::string objects, json, config;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("physics-sweep",
                                     "Generate the same heaps under each physics setting (one "
                                     "core) and report heaps/s, resting penetration, blow-ups "
                                     "per 1000 heaps and settle-cap hits side by side");
  AddSizesOption(cmd, a->sizes, "with several, each heap's seed draws its size from them");
  cmd->add_option("--heaps", a->sweep.heaps, "Heaps per setting")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", a->sweep.seed, "Base seed (the same heaps for every setting)")
      ->capture_default_str();
  cmd->add_option("--only", a->sweep.only, "Run only the settings whose name contains this text");
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    const ObjectSet set = OpenObjectSet(a->objects);
    PhysicsSweepConfig sweep = a->sweep;
    sweep.sizes = ParseSizes(a->sizes);
    const HeapConfig base = LoadCommandConfig(a->config).heap;
    // a row as each setting finishes
    std::fputs(PhysicsSweepHeader().c_str(), stdout);
    const PhysicsSweepResult result =
        RunPhysicsSweep(set, base, sweep, [](const PhysicsSettingFigures& f) {
          std::fputs(PhysicsSweepRow(f).c_str(), stdout);
          std::fflush(stdout);
        });
    if (!a->json.empty()) WriteFileAtomic(a->json, PhysicsSweepJson(result).dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
