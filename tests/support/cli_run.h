// Runs the built mechsearch program (MECHSEARCH_CLI, set by CMake) with a time limit.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mechsearch/base/child_process.h"
#include "mechsearch/base/io.h"

namespace mechsearch::testing {

struct CliRun {
  int exit_code = -1;  // -1: killed, timed out or not started
  std::string output;  // stdout and stderr together
};

// mechsearch ARGS..., its output collected in scratch/output.txt
inline CliRun Cli(const std::filesystem::path& scratch, std::vector<std::string> args,
                  double timeout_s = 240.0) {
  args.insert(args.begin(), MECHSEARCH_CLI);
  const std::filesystem::path out = scratch / "output.txt";
  std::error_code ec;
  std::filesystem::remove(out, ec);
  const ChildStatus st = RunChild(args, {.timeout_s = timeout_s}, out);
  CliRun r{st.end == ChildStatus::End::kExited ? st.exit_code : -1, ""};
  if (std::filesystem::exists(out, ec)) r.output = ReadFile(out);
  return r;
}

}  // namespace mechsearch::testing
