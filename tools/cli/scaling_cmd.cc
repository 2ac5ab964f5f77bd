// mechsearch scaling: heap generation cost by phase and render frame rate
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/profile/scaling.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch::cli {

void RegisterScalingCommand(CLI::App& app) {
  struct Args {
    ScalingConfig scaling;
    std::string sizes = "10,15,20";
    std::string objects, config;
    std::string json, plot;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("scaling",
                                     "Cost by heap size and by hulls per object: heap generation "
                                     "(compile, drop-and-settle, render), depth+mask frames/s "
                                     "and step cost, one core (docs/scaling.md)");
  AddSizesOption(cmd, a->sizes, "each size is measured");
  cmd->add_option("--heaps", a->scaling.heaps, "Heaps per size")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--frames", a->scaling.frames, "Frames for the render rate")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", a->scaling.seed, "First heap seed")->capture_default_str();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->add_option("--plot", a->plot,
                  "Write the scaling plots to FILE_heap_size.png and FILE_hulls.png");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    const ObjectSet set = OpenObjectSet(a->objects);
    ScalingConfig scaling = a->scaling;
    scaling.sizes = ParseSizes(a->sizes);
    const auto t0 = std::chrono::steady_clock::now();
    const ScalingResult result =
        RunScaling(set, LoadCommandConfig(a->config).heap, scaling, [&](int done, int total) {
          PrintProgress(
              "scaling", done, total,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        });
    std::fputs(ScalingText(result).c_str(), stdout);
    if (!a->plot.empty()) {
      WritePng(a->plot + "_heap_size.png", ScalingHeapSizePlot(result));
      WritePng(a->plot + "_hulls.png", ScalingHullsPlot(result));
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, ScalingJson(result).dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
