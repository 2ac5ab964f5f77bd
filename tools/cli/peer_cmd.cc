// mechsearch peer: MuJoCo and Bullet drop the same heaps; speed and settle quality side by side
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/peer/peer_comparison.h"

namespace mechsearch::cli {

void RegisterPeerCommand(CLI::App& app) {
  struct Args {
    PeerConfig peer;
    std::string sizes = "15";
    std::string objects, config;
    std::string json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("peer", "Drop the same heaps with MuJoCo and Bullet " + BulletVersion() +
                                     " and compare heaps/s and settle quality, one core");
  AddSizesOption(cmd, a->sizes, "one size: every heap has it");
  cmd->add_option("--heaps", a->peer.heaps, "Heaps (seeds seed, seed+1, ...)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", a->peer.seed, "First heap seed")->capture_default_str();
  cmd->add_option("--bullet-margin", a->peer.bullet.margin, "Bullet collision margin, m")
      ->check(CLI::Range(0.0, 0.04))
      ->capture_default_str();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  cmd->add_option("--json", a->json, "Write the figures to this JSON file");
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    const ObjectSet set = OpenObjectSet(a->objects);
    HeapConfig heap = LoadCommandConfig(a->config).heap;
    heap.num_objects = SingleSize(a->sizes, "peer");
    const auto start = std::chrono::steady_clock::now();
    const PeerResult result = RunPeerComparison(set, heap, a->peer, [&](int done, int total) {
      PrintProgress(
          "peer", done, total,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    });
    std::fputs(PeerText(result).c_str(), stdout);
    if (!a->json.empty()) WriteFileAtomic(a->json, PeerJson(result).dump(2) + "\n");
  });
}

}  // namespace mechsearch::cli
