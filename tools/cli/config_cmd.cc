// mechsearch config: the full configuration as JSON, the defaults or a file over them
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mechsearch/base/io.h"

namespace mechsearch::cli {

void RegisterConfigCommand(CLI::App& app) {
  struct Args {
    std::string config, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "config",
      "Print the full configuration as JSON: every parameter that can change a result, with its "
      "default (or with "
      "--config FILE applied); save it, edit any part, and pass it to any command with --config. "
      "heap.num_objects is left out unless FILE sets it: each command's --num-objects gives "
      "the sizes, and a file that sets it fixes the size of commands run without the flag");
  AddConfigOption(cmd, a->config);
  cmd->add_option("--out", a->out, "Write it to this file instead of stdout");
  cmd->callback([a] {
    nlohmann::json config = LoadCommandConfig(a->config);
    // a dump that named the default size would fix it for every command given the file
    if (a->config.empty() || !ConfigFileHeapSize(a->config)) config["heap"].erase("num_objects");
    const std::string text = config.dump(2) + "\n";
    if (a->out.empty()) {
      std::fputs(text.c_str(), stdout);
    } else {
      WriteFileAtomic(a->out, text);
    }
  });
}

}  // namespace mechsearch::cli
