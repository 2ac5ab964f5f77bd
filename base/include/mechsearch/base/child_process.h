// Running a program in a child process under a wall-time and a memory limit, so that a
// crash, a hang or a memory blow-up in code we do not own ends that child, not us.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mechsearch {

// limits on one child; zero means no limit.
struct ChildLimits {
  double timeout_s = 0.0;     // wall time, then SIGKILL
  uint64_t memory_bytes = 0;  // address space (RLIMIT_AS): allocations past it fail
  // the size of any file it writes (RLIMIT_FSIZE, SIGXFSZ ignored): a write past it fails
  // with EFBIG, as a full disk fails with ENOSPC
  uint64_t file_size_bytes = 0;
};

// how a child ended.
struct ChildStatus {
  enum class End {
    kExited,         // exit_code holds its status
    kSignalled,      // signal holds the signal that ended it
    kTimedOut,       // killed after limits.timeout_s
    kFailedToStart,  // the program could not be run; error says why
  };
  End end = End::kFailedToStart;
  int exit_code = -1;
  int signal = 0;
  double seconds = 0.0;  // wall time from start to end
  std::string error;     // for kFailedToStart
};

// runs argv[0] (a path, not searched in PATH) with argv[1..] as a child process: stdin from
// /dev/null, stdout and stderr appended to output_file (empty: /dev/null), no core dump, and
// killed when the calling thread ends. Waits for it, killing it at the time limit. Safe to
// call from several threads at once. Never throws for anything the child does.
ChildStatus RunChild(const std::vector<std::string>& argv, const ChildLimits& limits,
                     const std::filesystem::path& output_file = {});

// "SIGSEGV", "SIGABRT", ..., or "signal N".
std::string SignalName(int signal);

// a byte count in words: "4 GiB", "512 MiB", "1.5 GiB".
std::string ByteSize(uint64_t bytes);

// parses "4G", "512M", "4GiB", "100000K", "1073741824" (binary units); throws
// std::invalid_argument naming the text when it is not a positive size.
uint64_t ParseByteSize(const std::string& text);

}  // namespace mechsearch
