// Options and helpers shared by the commands: the object set, workers, sizes, the config.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch::cli {

ObjectSet OpenObjectSet(const std::string& dir) {
  if (!dir.empty()) return ObjectSet::Open(dir);
  return ObjectSet::Open(BuiltinObjectSetDir());
}

void AddObjectsOption(CLI::App* cmd, std::string& dir) {
  cmd->add_option("--objects", dir, "Object set folder (default: the built-in set)");
}

void AddSimulatorOption(CLI::App* cmd, std::string& name) {
  cmd->add_option("--simulator", name,
                  "physical: grasps executed by the simulated cup and fingers; seed: the seed's "
                  "simulator, full-state grasp planners and wrench-space rollouts (overrides "
                  "trial.simulator)")
      ->check(CLI::IsMember({"physical", "seed"}))
      ->capture_default_str();
}

void AddJobsOption(CLI::App* cmd, int& jobs) {
  cmd->add_option("--jobs", jobs, "Worker threads (0 = every core); results do not depend on it")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
}

int ResolveJobs(int jobs) { return jobs > 0 ? jobs : HardwareWorkers(); }

namespace {

// the sizes of a --num-objects text; throws std::invalid_argument with the text and the reason
std::vector<int> SizesOf(const std::string& text) {
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("'" + text + "': " + why);
  };
  // one integer, whole
  auto number = [&](const std::string& s) {
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size()) throw bad("expected N, a list N1,N2,... or a range MIN-MAX");
    if (v < 1 || v > kMaxHeapObjects)
      throw bad("sizes must lie in 1-" + std::to_string(kMaxHeapObjects));
    return v;
  };
  std::vector<int> sizes;
  const size_t dash = text.find('-');
  if (dash != std::string::npos && text.find(',') == std::string::npos) {
    // a range MIN-MAX
    const int lo = number(text.substr(0, dash)), hi = number(text.substr(dash + 1));
    if (hi < lo) throw bad("a range needs MIN <= MAX");
    for (int n = lo; n <= hi; ++n) sizes.push_back(n);
    return sizes;
  }
  // a list, in the order given, without repeats
  std::set<int> seen;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const int n =
        number(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (!seen.insert(n).second) throw bad("size " + std::to_string(n) + " is listed twice");
    sizes.push_back(n);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return sizes;
}

}  // namespace

std::vector<int> ParseSizes(const std::string& text) {
  try {
    return SizesOf(text);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--num-objects", e.what());
  }
}

CLI::Option* AddSizesOption(CLI::App* cmd, std::string& text, const std::string& what) {
  return cmd
      ->add_option("--num-objects", text,
                   "Heap sizes: N, a list N1,N2,... or a range MIN-MAX (1-" +
                       std::to_string(kMaxHeapObjects) + "); " + what +
                       ". Not given: heap.num_objects of --config where the file sets it")
      ->check([](const std::string& s) {
        // the reason only: CLI11 names the option itself
        try {
          SizesOf(s);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      })
      ->capture_default_str();
}

std::optional<int> ConfigFileHeapSize(const std::string& file) {
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFile(file));
    const auto heap = j.find("heap");
    if (heap == j.end() || !heap->is_object()) return std::nullopt;
    const auto n = heap->find("num_objects");
    if (n == heap->end() || !n->is_number_integer()) return std::nullopt;
    const int size = n->get<int>();
    if (size < 1 || size > kMaxHeapObjects) return std::nullopt;
    return size;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void ResolveSizesText(const CLI::App* cmd, std::string& text) {
  if (cmd->count("--num-objects") > 0) return;
  const CLI::Option* config = cmd->get_option_no_throw("--config");
  if (config == nullptr || config->count() == 0) return;
  if (const std::optional<int> n = ConfigFileHeapSize(config->as<std::string>()))
    text = std::to_string(*n);
}

int SingleSize(const std::string& text, const std::string& command) {
  const std::vector<int> sizes = ParseSizes(text);
  if (sizes.size() != 1)
    throw CLI::ValidationError("--num-objects",
                               command + " takes one heap size, got '" + text + "'");
  return sizes[0];
}

void AddConfigOption(CLI::App* cmd, std::string& file) {
  cmd->add_option("--config", file,
                  "Configuration file (JSON): any part of `mechsearch config`, overriding the "
                  "defaults; an unknown key or a "
                  "wrong type is an error")
      ->check(CLI::ExistingFile);
}

SimulationConfig LoadCommandConfig(const std::string& file) {
  if (file.empty()) return {};
  return LoadConfig(file);
}

void ParseShard(const std::string& text, int& index, int& count) {
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &index, &count, &extra) != 2) {
    throw CLI::ValidationError("--shard", "'" + text + "' is not i/n (for example 0/4)");
  }
  if (count < 1 || index < 0 || index >= count) {
    throw CLI::ValidationError("--shard", "'" + text + "' needs 0 <= i < n");
  }
}

void PrintProgress(const std::string& label, int done, int total, double elapsed_s) {
  // a terminal gets a redrawn bar; a log file gets a line per tenth of the work
  static thread_local int last_tenth = -1;
  const bool tty = ::isatty(2);
  if (!tty) {
    const int tenth = total > 0 ? 10 * done / total : 10;
    if (tenth == last_tenth && done < total) return;
    last_tenth = done >= total ? -1 : tenth;
  }
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(width - filled), '.');
  std::fprintf(stderr, "%s%s [%s] %d/%d  %.1f/s  ETA %.0fs %s", tty ? "\r" : "", label.c_str(),
               bar.c_str(), done, total, rate, eta, tty && done < total ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace mechsearch::cli

namespace mechsearch::cli {

void RegisterRenamedCommands(CLI::App& app) {
  // the 0.1 names: each says where it went, and fails
  const std::pair<const char*, const char*> renamed[] = {
      {"bench", "study run"},        {"merge", "study merge"},
      {"report", "study report"},    {"benchmark", "scaling"},
      {"grasp-eval", "eval grasps"}, {"perception-eval", "eval perception"},
  };
  for (const auto& [old_name, new_name] : renamed) {
    CLI::App* cmd = app.add_subcommand(old_name, "")->group("");  // hidden from --help
    cmd->allow_extras();
    const std::string message = std::string("'mechsearch ") + old_name + "' is now 'mechsearch " +
                                new_name +
                                "' (benchmark's --sizes is now --num-objects; see --help)";
    cmd->callback([message] { throw CLI::ValidationError(message); });
  }
}

}  // namespace mechsearch::cli
