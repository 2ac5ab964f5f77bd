#include "mechsearch/models/isolated_import.h"

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <string_view>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/base/child_process.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "object_summary_json.h"

namespace mechsearch {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// the worker's exit statuses besides 0 (a result was written, ok or not)
constexpr int kExitBadRequest = 2;
constexpr int kExitOutOfMemory = 3;
// the worker prints "stage: WHAT" before each stage; the parent reads the last one
constexpr std::string_view kStagePrefix = "stage: ";
// at most this much of the worker's output is read back
constexpr std::streamoff kOutputTail = 64 * 1024;

// ---------------------------------------------------------------- request and result

json RequestJson(const fs::path& file, const ImportOptions& o, const ImportIsolation& iso,
                 const fs::path& out_dir, const fs::path& result) {
  return {{"file", file.string()},
          {"out_dir", out_dir.string()},
          {"result", result.string()},
          {"fault", iso.fault},
          {"memory_bytes", iso.memory_bytes},
          {"options",
           {{"units", static_cast<int>(o.units)},
            {"scale", o.scale},
            {"fit_longest", o.fit_longest},
            {"name_suffix", o.name_suffix},
            {"density", o.density},
            {"max_hulls", o.max_hulls},
            {"max_hull_vertices", o.max_hull_vertices},
            {"min_longest_side", o.min_longest_side},
            {"max_longest_side", o.max_longest_side},
            {"cache_dir", o.cache_dir.string()}}}};
}

ImportOptions OptionsFromJson(const json& j) {
  ImportOptions o;
  const int units = j.at("units").get<int>();
  if (units < 0 || units > 2) throw std::runtime_error("unknown length unit");
  o.units = static_cast<LengthUnit>(units);
  o.scale = j.at("scale").get<double>();
  o.fit_longest = j.at("fit_longest").get<double>();
  o.name_suffix = j.at("name_suffix").get<std::string>();
  o.density = j.at("density").get<double>();
  o.max_hulls = j.at("max_hulls").get<int>();
  o.max_hull_vertices = j.at("max_hull_vertices").get<int>();
  o.min_longest_side = j.at("min_longest_side").get<double>();
  o.max_longest_side = j.at("max_longest_side").get<double>();
  o.cache_dir = j.at("cache_dir").get<std::string>();
  return o;
}

json ResultJson(const ImportReport& r, const ObjectSummary& s) {
  return {
      {"ok", r.ok},       {"cached", r.cached},         {"repaired", r.repaired},
      {"error", r.error}, {"hull_count", r.hull_count}, {"hull_volume_ratio", r.hull_volume_ratio},
      {"mass", r.mass},   {"seconds", r.seconds},       {"summary", SummaryToJson(s)}};
}

void ReportFromJson(const json& j, ImportReport& r, ObjectSummary& s) {
  r.ok = j.at("ok").get<bool>();
  r.cached = j.at("cached").get<bool>();
  r.repaired = j.at("repaired").get<bool>();
  r.error = j.at("error").get<std::string>();
  r.hull_count = j.at("hull_count").get<int>();
  r.hull_volume_ratio = j.at("hull_volume_ratio").get<double>();
  r.mass = j.at("mass").get<double>();
  s = SummaryFromJson(j.at("summary"));
}

// ---------------------------------------------------------------- the worker's output

struct WorkerOutput {
  std::string stage;   // the last stage it started, "" when none
  std::string detail;  // its last other line (e.g. an assertion message), one line
};

// the last stage and the last other line of the worker's output (its tail only)
WorkerOutput ReadWorkerOutput(const fs::path& file) {
  WorkerOutput out;
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(std::max<std::streamoff>(0, size - kOutputTail));
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) continue;
    if (line.starts_with(kStagePrefix)) {
      out.stage = line.substr(kStagePrefix.size());
    } else {
      out.detail = line;
    }
  }
  for (char& c : out.detail) {
    if (static_cast<unsigned char>(c) < 32) c = ' ';
  }
  if (out.detail.size() > 200) out.detail = out.detail.substr(0, 197) + "...";
  return out;
}

// who crashed, by the stage it was in
std::string CrashedPart(const std::string& stage) {
  if (stage == "reading the mesh") return "the mesh reader";
  if (stage == "repairing the mesh") return "the mesh repair";
  if (stage == "decomposing it into convex parts") return "the convex decomposition";
  return "the import worker";
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

// one line for a worker that ended without a result
std::string FailureLine(const ChildStatus& st, const WorkerOutput& out,
                        const ImportIsolation& iso) {
  const std::string during = out.stage.empty() ? "" : " while " + out.stage;
  const std::string detail = out.detail.empty() ? "" : ": " + out.detail;
  switch (st.end) {
    case ChildStatus::End::kTimedOut:
      return "timed out after " + Seconds(iso.timeout_s) + " s" + during;
    case ChildStatus::End::kSignalled:
      return CrashedPart(out.stage) + " crashed (" + SignalName(st.signal) + ")" + detail;
    case ChildStatus::End::kFailedToStart:
      return "the import worker could not start: " + st.error;
    case ChildStatus::End::kExited:
      break;
  }
  if (st.exit_code == kExitOutOfMemory) {
    return "exceeded " + ByteSize(iso.memory_bytes) + " of memory" + during;
  }
  if (st.exit_code == 0) return "the import worker wrote no result";
  return "the import worker failed (exit " + std::to_string(st.exit_code) + ")" + detail;
}

// a fresh private folder under the system's temporary folder
// the prefix of the folders one process makes, so that later runs can tell whose they are
std::string TempPrefix(long pid) { return "mechsearch-import-" + std::to_string(pid) + "-"; }

fs::path MakeTempDir() {
  std::string pattern = (fs::temp_directory_path() / (TempPrefix(::getpid()) + "XXXXXX")).string();
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) {
    throw std::runtime_error("cannot make a temporary folder in " +
                             fs::temp_directory_path().string() + ": " + std::strerror(errno));
  }
  return fs::path(buf.data());
}

// ---------------------------------------------------------------- the worker's side

// an allocation past the memory limit ends the worker with its own status
void OutOfMemory() { ::_exit(kExitOutOfMemory); }

// one line on stdout, written at once so that it survives a crash right after
void Say(std::string_view prefix, std::string_view text) {
  std::string line = std::string(prefix) + std::string(text) + "\n";
  [[maybe_unused]] ssize_t n = ::write(1, line.data(), line.size());
}

// the test seam: misbehave as asked (returns only for an unknown or empty fault)
void Misbehave(const std::string& fault, uint64_t memory_bytes) {
  if (fault.empty()) return;
  Say(kStagePrefix, "reading the mesh");
  if (fault == "segv") ::raise(SIGSEGV);
  if (fault == "abort") std::abort();
  if (fault == "hang") {
    for (;;) ::pause();
  }
  if (fault == "oom") {
    // never without a limit: it would take the machine's memory
    if (memory_bytes == 0) throw std::runtime_error("fault 'oom' needs a memory limit");
    std::vector<std::unique_ptr<char[]>> blocks;
    for (;;) {
      blocks.emplace_back(new char[64 << 20]);
      std::memset(blocks.back().get(), 1, 64 << 20);
    }
  }
  throw std::runtime_error("unknown test fault '" + fault + "'");
}

}  // namespace

int RemoveStaleImportFolders() {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::temp_directory_path(), ec)) {
    // mechsearch-import-PID-XXXXXX of a process that is gone
    const std::string name = entry.path().filename().string();
    constexpr std::string_view kPrefix = "mechsearch-import-";
    if (!name.starts_with(kPrefix)) continue;
    const size_t dash = name.find('-', kPrefix.size());
    if (dash == std::string::npos) continue;
    const std::string pid_text = name.substr(kPrefix.size(), dash - kPrefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(pid_text);
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    if (fs::remove_all(entry.path(), rm) > 0 && !rm) ++removed;
  }
  return removed;
}

fs::path DefaultImportWorker() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::path() : self.parent_path()) / "mechsearch-import-worker";
}

ImportReport ImportMeshIsolated(const fs::path& file, const ImportOptions& options,
                                const ImportIsolation& isolation, const fs::path& out_dir,
                                ObjectSummary& summary) {
  ImportReport report;
  report.file = file.string();
  summary = ObjectSummary{};
  fs::path tmp;
  try {
    // the request, in a private folder that also takes the result and the output
    tmp = MakeTempDir();
    const fs::path request = tmp / "request.json", result = tmp / "result.json";
    const fs::path output = tmp / "output.txt";
    WriteFileAtomic(request, RequestJson(file, options, isolation, out_dir, result).dump());
    const ChildStatus st = RunChild(
        {isolation.worker.string(), request.string()},
        {.timeout_s = isolation.timeout_s, .memory_bytes = isolation.memory_bytes}, output);
    report.seconds = st.seconds;
    // a worker that finished wrote its result; anything else is read from how it ended
    if (st.end == ChildStatus::End::kExited && st.exit_code == 0 && fs::exists(result)) {
      ReportFromJson(ParseJson(ReadFile(result)), report, summary);
      report.file = file.string();
    } else {
      report.ok = false;
      report.error = FailureLine(st, ReadWorkerOutput(output), isolation);
    }
  } catch (const std::exception& e) {
    report.ok = false;
    report.error = std::string("internal error: ") + e.what();
  }
  if (!tmp.empty()) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
  }
  return report;
}

int RunImportWorker(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr,
                 "usage: mechsearch-import-worker REQUEST.json\n"
                 "imports one mesh for `mechsearch objects import`, which runs it\n");
    return kExitBadRequest;
  }
  json request;
  try {
    request = ParseJson(ReadFile(argv[1]));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: not an import request: %s\n", argv[1], e.what());
    return kExitBadRequest;
  }
  try {
    const fs::path file = request.at("file").get<std::string>();
    const fs::path out_dir = request.at("out_dir").get<std::string>();
    const fs::path result = request.at("result").get<std::string>();
    ImportOptions options = OptionsFromJson(request.at("options"));
    options.on_stage = [](std::string_view stage) { Say(kStagePrefix, stage); };
    std::set_new_handler(OutOfMemory);
    Misbehave(request.at("fault").get<std::string>(), request.at("memory_bytes").get<uint64_t>());
    // import, and save the object into the set (the parent updates the index)
    ImportReport report;
    ObjectSummary summary;
    ObjectModel object = ImportMesh(file, options, report);
    if (report.ok) {
      Say(kStagePrefix, "saving the object");
      try {
        SaveObject(out_dir, object);
        summary = Summarize(object);
      } catch (const std::exception& e) {
        report.ok = false;
        report.error = e.what();
      }
    }
    WriteFileAtomic(result, ResultJson(report, summary).dump());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[1], e.what());
    return kExitBadRequest;
  }
}

}  // namespace mechsearch
