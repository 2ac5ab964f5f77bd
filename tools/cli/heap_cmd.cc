// mechsearch heap: generate one heap, render it, write its files
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/sim/heap_output.h"

namespace mechsearch::cli {

void RegisterHeapCommand(CLI::App& app) {
  struct Args {
    std::string sizes = "15";
    uint64_t seed = 0;
    std::string out, objects, save_mjcf, config;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "heap", "Drop a heap into the bin, settle it, render it and write its files");
  AddSizesOption(cmd, a->sizes, "with several, the seed draws the heap's size from them");
  cmd->add_option("--seed", a->seed, "Heap seed (same set and seed, same heap)")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder")->required();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--save-mjcf", a->save_mjcf, "Also write the settled scene as MJCF to this file");
  cmd->callback([a] {
    ObjectSet set = OpenObjectSet(a->objects);
    HeapConfig config = LoadCommandConfig(a->config).heap;
    config.num_objects = DrawSize(ParseSizes(a->sizes), a->seed);
    HeapGenerator generator(set, config);
    Renderer renderer;
    std::fprintf(stderr, "renderer: %s (%s, %s)\n", renderer.context().renderer().c_str(),
                 renderer.context().version().c_str(), renderer.context().platform().c_str());
    HeapScene scene = generator.Generate(a->seed, renderer);
    WriteHeapFiles(a->out, scene, renderer);
    if (!a->save_mjcf.empty()) {
      // the settled poses become the bodies' initial poses
      SceneSpec spec = scene.spec;
      for (size_t k = 0; k < spec.objects.size(); ++k) {
        spec.objects[k].position = scene.heap.objects[k].position;
        spec.objects[k].orientation = scene.heap.objects[k].orientation;
      }
      WriteFileAtomic(a->save_mjcf, BuildMjcf(spec));
    }
    const Heap& h = scene.heap;
    for (const std::string& note : h.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    int in_bin = 0;
    for (const HeapObject& o : h.objects) in_bin += o.in_bin;
    std::printf(
        "heap seed %llu: %d objects, %d in the bin, target %s (%.0f%% visible); %d steps; "
        "%.3f s (compile %.3f, settle %.3f, render %.3f) -> %s\n",
        static_cast<unsigned long long>(h.seed), static_cast<int>(h.objects.size()), in_bin,
        h.target >= 0 ? h.objects[static_cast<size_t>(h.target)].name.c_str() : "none",
        h.target >= 0 ? 100 * h.objects[static_cast<size_t>(h.target)].visible_fraction : 0.0,
        h.timings.steps, h.timings.Total(), h.timings.compile, h.timings.settle, h.timings.render,
        a->out.c_str());
  });
}

}  // namespace mechsearch::cli
