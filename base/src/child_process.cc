#include "mechsearch/base/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

// what the child writes to the parent when exec fails: the errno
constexpr int kExecFailedMarker = 0x6d73;  // "ms"

// writes all of buf to fd, retrying on EINTR (async-signal-safe)
void WriteAll(int fd, const void* buf, size_t n) {
  const char* p = static_cast<const char*>(buf);
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;
    p += w;
    n -= static_cast<size_t>(w);
  }
}

// the child's side between fork and exec: only async-signal-safe calls
[[noreturn]] void ExecChild(char* const* argv, const ChildLimits& limits, const char* output,
                            int report_fd, pid_t parent) {
  // die with the thread that started us, so a killed parent leaves no orphan; a parent
  // killed between the fork and here sent no signal, so look whether it is still ours
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);
  // no core files from crashes we expect to see
  struct rlimit no_core = {0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  if (limits.memory_bytes > 0) {
    struct rlimit as = {limits.memory_bytes, limits.memory_bytes};
    ::setrlimit(RLIMIT_AS, &as);
  }
  if (limits.file_size_bytes > 0) {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;  // ignored across exec: the write fails instead
    ::sigaction(SIGXFSZ, &ignore, nullptr);
    struct rlimit fsize = {limits.file_size_bytes, limits.file_size_bytes};
    ::setrlimit(RLIMIT_FSIZE, &fsize);
  }
  // stdin from /dev/null, stdout and stderr to the output file
  int in = ::open("/dev/null", O_RDONLY);
  int out = ::open(output, O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (in >= 0) ::dup2(in, 0);
  if (out >= 0) {
    ::dup2(out, 1);
    ::dup2(out, 2);
  }
  ::execv(argv[0], argv);
  // exec failed: tell the parent why
  int report[2] = {kExecFailedMarker, errno};
  WriteAll(report_fd, report, sizeof(report));
  ::_exit(127);
}

}  // namespace

ChildStatus RunChild(const std::vector<std::string>& argv, const ChildLimits& limits,
                     const std::filesystem::path& output_file) {
  ChildStatus status;
  if (argv.empty()) {
    status.error = "no program given";
    return status;
  }
  // everything the child needs is prepared before fork
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const std::string output = output_file.empty() ? "/dev/null" : output_file.string();
  // a close-on-exec pipe: it reads EOF when exec succeeds, the errno when it fails
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) {
    status.error = std::string("cannot create a pipe: ") + std::strerror(errno);
    return status;
  }
  const auto start = Clock::now();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    status.error = std::string("cannot fork: ") + std::strerror(errno);
    ::close(pipe_fd[0]);
    ::close(pipe_fd[1]);
    return status;
  }
  if (pid == 0) ExecChild(cargv.data(), limits, output.c_str(), pipe_fd[1], parent);
  ::close(pipe_fd[1]);
  int report[2] = {0, 0};
  ssize_t got;
  do {
    got = ::read(pipe_fd[0], report, sizeof(report));
  } while (got < 0 && errno == EINTR);
  ::close(pipe_fd[0]);
  const bool exec_failed =
      got == static_cast<ssize_t>(sizeof(report)) && report[0] == kExecFailedMarker;

  // wait, polling with a growing sleep (1 ms to 20 ms) until it ends or runs out of time
  int wstatus = 0;
  auto pause = std::chrono::milliseconds(1);
  bool timed_out = false;
  for (;;) {
    const pid_t r = ::waitpid(pid, &wstatus, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) {
      status.error = std::string("cannot wait for the child: ") + std::strerror(errno);
      return status;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (limits.timeout_s > 0.0 && elapsed >= limits.timeout_s) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
      }
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(20));
  }
  status.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (exec_failed) {
    status.error = argv[0] + ": cannot run: " + std::strerror(report[1]);
  } else if (timed_out) {
    status.end = ChildStatus::End::kTimedOut;
  } else if (WIFSIGNALED(wstatus)) {
    status.end = ChildStatus::End::kSignalled;
    status.signal = WTERMSIG(wstatus);
  } else {
    status.end = ChildStatus::End::kExited;
    status.exit_code = WEXITSTATUS(wstatus);
  }
  return status;
}

std::string SignalName(int signal) {
  switch (signal) {
    case SIGSEGV:
      return "SIGSEGV";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGTRAP:
      return "SIGTRAP";
    case SIGSYS:
      return "SIGSYS";
    default:
      return "signal " + std::to_string(signal);
  }
}

std::string ByteSize(uint64_t bytes) {
  static const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  if (std::fabs(v - std::round(v)) < 0.05) {
    std::snprintf(buf, sizeof(buf), "%.0f %s", v, kUnits[u]);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f %s", v, kUnits[u]);
  }
  return buf;
}

uint64_t ParseByteSize(const std::string& text) {
  auto bad = [&] {
    return std::invalid_argument("'" + text +
                                 "' is not a size (a positive number with K, M, G or T)");
  };
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw bad();
  }
  std::string unit = text.substr(used);
  while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  // "G", "GB" and "GIB" all mean 2^30
  if (unit.ends_with("IB")) {
    unit.resize(unit.size() - 2);
  } else if (unit.ends_with("B")) {
    unit.resize(unit.size() - 1);
  }
  double scale = 1.0;
  if (unit.empty()) {
  } else if (unit == "K") {
    scale = 1024.0;
  } else if (unit == "M") {
    scale = 1024.0 * 1024.0;
  } else if (unit == "G") {
    scale = 1024.0 * 1024.0 * 1024.0;
  } else if (unit == "T") {
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  } else {
    throw bad();
  }
  const double bytes = v * scale;
  if (!std::isfinite(bytes) || bytes < 1.0 || bytes > 1.8e19) throw bad();
  return static_cast<uint64_t>(bytes);
}

}  // namespace mechsearch
