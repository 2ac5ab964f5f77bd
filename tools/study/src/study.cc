// The batch study runner: heaps shared by every policy, workers, resume, shards, merge.
#include "mechsearch/study/study.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <tuple>

#include <mujoco/mujoco.h>

#include "mechsearch/base/folder_lock.h"
#include "mechsearch/base/io.h"
#include "mechsearch/base/json_fields.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/perception/target_views.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/sim/heap_store.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using TrialKey = std::tuple<int, int, std::string>;  // size, heap index, policy

TrialKey KeyOf(const TrialRecord& t) { return {t.num_objects, t.heap_index, t.policy}; }

// one heap of the study and the policies still to run on it
struct HeapUnit {
  int size = 0, index = 0;
  std::vector<std::string> policies;
};

// appends whole lines to a file, each with one write and a data sync (a kill loses at
// most the line being written, which resume then drops)
class LineAppender {
 public:
  explicit LineAppender(const fs::path& file) : file_(file) {
    fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error(file.string() +
                               ": cannot open for appending: " + std::strerror(errno));
  }
  ~LineAppender() { ::close(fd_); }
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;

  void Append(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!failed_.empty()) throw std::runtime_error(failed_);
    const std::string bytes = line + "\n";
    struct stat before {};
    if (::fstat(fd_, &before) != 0) {
      failed_ = file_.string() + ": cannot stat: " + std::strerror(errno);
      throw std::runtime_error(failed_);
    }
    // a full disk (at the write, or at the sync on NFS): cut the part written, so the file
    // keeps whole lines, and write no more
    auto fail = [&](const char* what) {
      failed_ = file_.string() + ": " + what + " failed: " + std::strerror(errno);
      if (::ftruncate(fd_, before.st_size) != 0) failed_ += " (and its last line is torn)";
      throw std::runtime_error(failed_);
    };
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("write");
      done += static_cast<size_t>(n);
    }
    if (::fdatasync(fd_) != 0 && errno != EINVAL) fail("sync");
  }

 private:
  fs::path file_;
  int fd_ = -1;
  std::mutex mutex_;
  std::string failed_;  // the first write that failed; every later append fails with it
};

// the manifest without what may differ between the shards or invocations of one study
nlohmann::json StudyIdentity(nlohmann::json manifest) {
  manifest.erase("shard");
  return manifest;
}

// cuts a torn last line (no newline) off a trials file so appends start on a fresh line
void DropTornTail(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  const std::string bytes = ReadFile(file);
  if (bytes.empty() || bytes.back() == '\n') return;
  const size_t keep = bytes.rfind('\n') == std::string::npos ? 0 : bytes.rfind('\n') + 1;
  fs::resize_file(file, keep);
}

// run.json of a run folder; throws std::invalid_argument naming the folder
RunManifest ReadManifest(const fs::path& dir) {
  try {
    return ReadRunManifest(dir);
  } catch (const std::exception& e) {
    throw std::invalid_argument(dir.string() + ": not a bench folder (" + e.what() + ")");
  }
}

// "merge: 12 of 300 trials are missing: shard 1/4 (DIR) has 63 of 75 trials; shard 3/4 is
// in no folder"
std::string DescribeMissingShards(const std::vector<std::pair<fs::path, RunProgress>>& shards,
                                  int missing, int expected) {
  std::string text = "merge: " + std::to_string(missing) + " of " + std::to_string(expected) +
                     " trials are in no folder:";
  std::set<std::pair<int, int>> present;
  std::string sep = " ";
  for (const auto& [dir, p] : shards) {
    present.insert({p.shard_count, p.shard_index});
    if (p.complete()) continue;
    text += sep + "shard " + std::to_string(p.shard_index) + "/" + std::to_string(p.shard_count) +
            " (" + dir.string() + ") has " + std::to_string(p.trials_done) + " of " +
            std::to_string(p.trials_expected) + " trials";
    sep = "; ";
  }
  // the shards of each count that no folder holds
  std::set<int> counts;
  for (const auto& [count, index] : present) counts.insert(count);
  for (int count : counts) {
    for (int i = 0; i < count; ++i) {
      if (present.count({count, i})) continue;
      text += sep + "shard " + std::to_string(i) + "/" + std::to_string(count) + " is in no folder";
      sep = "; ";
    }
  }
  return text;
}

}  // namespace

uint64_t BenchHeapSeed(uint64_t seed, int n, int index) {
  return DeriveSeed(DeriveSeed(seed, static_cast<uint64_t>(n)), static_cast<uint64_t>(index));
}

nlohmann::json BenchManifest(const BenchConfig& c, const ObjectSet& objects,
                             const PolicyRegistry& registry) {
  if (c.policies.empty()) throw std::invalid_argument("no policies given");
  for (const std::string& p : c.policies) registry.Find(p);
  if (c.sizes.empty()) throw std::invalid_argument("no heap sizes given");
  for (int n : c.sizes) {
    if (n < 1 || n > kMaxHeapObjects) {
      throw std::invalid_argument("heap size " + std::to_string(n) + " is outside 1-" +
                                  std::to_string(kMaxHeapObjects) + " objects");
    }
  }
  if (c.heaps < 1) throw std::invalid_argument("--heaps must be at least 1");
  CheckSimulationConfig(c.heap, c.trial.simulator);
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count) {
    throw std::invalid_argument("shard " + std::to_string(c.shard_index) + "/" +
                                std::to_string(c.shard_count) + " is not i/n with 0 <= i < n");
  }
  // the study's own parameters, then every parameter of the simulation, the object set's
  // content and the code: equal manifests (shards aside) make the same trials
  return {{"format", kStudyFormat},
          {"policies", c.policies},
          {"sizes", c.sizes},
          {"heaps", c.heaps},
          {"seed", c.seed},
          {"shard", {{"index", c.shard_index}, {"count", c.shard_count}}},
          {"objects", {{"count", objects.size()}, {"content_hash", objects.ContentHash()}}},
          {"config", SimulationConfig{c.heap, c.trial}},
          {"code_version", c.code_version},
          {"mujoco_version", mj_versionString()}};
}

std::vector<TrialRecord> ReadTrials(const fs::path& file, int* torn) {
  if (torn) *torn = 0;
  std::vector<TrialRecord> out;
  std::error_code ec;
  if (!fs::exists(file, ec)) return out;
  const std::string bytes = ReadFile(file);
  size_t pos = 0;
  int line_number = 0;
  std::map<std::tuple<std::string, int, int>, int> first_line;
  while (pos < bytes.size()) {
    const size_t nl = bytes.find('\n', pos);
    ++line_number;
    if (nl == std::string::npos) {
      // the last line of a killed writer
      if (torn) ++*torn;
      break;
    }
    const std::string line = bytes.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty()) continue;
    try {
      out.push_back(TrialFromJson(ParseJson(line)));
    } catch (const std::exception& e) {
      throw std::invalid_argument(file.string() + ":" + std::to_string(line_number) + ": " +
                                  e.what() +
                                  " (a damaged line inside the file: remove it, and --resume "
                                  "runs that trial again)");
    }
    // each trial once: a repeated one would be counted twice
    const TrialRecord& t = out.back();
    const auto [it, fresh] =
        first_line.try_emplace(std::make_tuple(t.policy, t.num_objects, t.heap_index), line_number);
    if (!fresh) {
      throw std::invalid_argument(file.string() + ":" + std::to_string(line_number) + ": trial " +
                                  t.policy + " N=" + std::to_string(t.num_objects) + " heap " +
                                  std::to_string(t.heap_index) + " is already on line " +
                                  std::to_string(it->second) + " (remove one of them)");
    }
  }
  return out;
}

void SortTrials(std::vector<TrialRecord>& trials, const std::vector<std::string>& policy_order) {
  auto rank = [&](const std::string& p) {
    const auto it = std::find(policy_order.begin(), policy_order.end(), p);
    return it == policy_order.end() ? policy_order.size()
                                    : static_cast<size_t>(it - policy_order.begin());
  };
  std::stable_sort(trials.begin(), trials.end(), [&](const TrialRecord& a, const TrialRecord& b) {
    return std::make_tuple(a.num_objects, a.heap_index, rank(a.policy)) <
           std::make_tuple(b.num_objects, b.heap_index, rank(b.policy));
  });
}

namespace {

// a folder with trials continues only with resume and an equal run.json; then writes run.json
void PrepareRunFolder(const fs::path& out_dir, const nlohmann::json& manifest, bool resume) {
  fs::create_directories(out_dir);
  const fs::path manifest_file = out_dir / "run.json", trials_file = out_dir / "trials.jsonl";
  std::error_code ec;
  const bool has_trials = fs::exists(trials_file, ec) && fs::file_size(trials_file, ec) > 0;
  if (has_trials && !resume) {
    throw std::runtime_error(
        out_dir.string() +
        " already holds trials: pass --resume to continue that run, or choose another --out");
  }
  if (resume && fs::exists(manifest_file, ec)) {
    nlohmann::json old;
    try {
      old = ReadRunManifest(out_dir).recorded;
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
    // every parameter, the object set and the code version must match: no mixed runs
    const std::string diff = DescribeDifference(old, manifest, "in the folder");
    if (!diff.empty()) {
      throw std::runtime_error(manifest_file.string() +
                               " describes another run: the first difference is " + diff +
                               "; resume with the same configuration, object set and code version, "
                               "or choose another --out");
    }
  } else if (has_trials) {
    throw std::runtime_error(out_dir.string() +
                             " has trials but no run.json: it is not a study run folder");
  }
  WriteRunManifest(out_dir, manifest);
}

// this shard's heaps with the trials not yet in `done`, heap-major so that a partial run
// covers every size and policy evenly; counts the shard's trials into `result`
std::vector<HeapUnit> PendingUnits(const BenchConfig& config, const std::set<TrialKey>& done,
                                   BenchResult& result) {
  std::vector<HeapUnit> units;
  int unit_number = 0;
  for (int h = 0; h < config.heaps; ++h) {
    for (int n : config.sizes) {
      ++unit_number;
      if ((unit_number - 1) % config.shard_count != config.shard_index) continue;
      HeapUnit u{n, h, {}};
      for (const std::string& p : config.policies) {
        ++result.trials_total;
        if (done.count({n, h, p})) {
          ++result.trials_skipped;
        } else {
          u.policies.push_back(p);
        }
      }
      if (!u.policies.empty()) units.push_back(std::move(u));
    }
  }
  return units;
}

// a killed invocation left its last heartbeat: file it as an interrupted session
void FileInterruptedSession(const fs::path& session_file, LineAppender& sessions) {
  std::error_code ec;
  if (!fs::exists(session_file, ec)) return;
  try {
    sessions.Append(ParseJson(ReadFile(session_file)).dump());
  } catch (const std::exception&) {
    // a heartbeat cut short carries no figures
  }
  fs::remove(session_file, ec);
}

// what one worker thread owns: its generators (one per size), renderer (GL context), planners
struct Worker {
  std::map<int, StoredHeapGenerator> generators;  // with the heap store, if any
  Renderer renderer;
  OwnedPlanners planners;
};

// heaps that failed, came from the heap store, or were generated (and stored, with a store)
struct HeapCounts {
  std::atomic<int> failed{0}, loaded{0}, generated{0};
};

// one heap: generated (or loaded from the heap store) once, then every pending policy from
// the same settled state; each finished trial is appended (and counted in `finished`) as
// soon as it ends
void RunHeapUnit(const HeapUnit& u, const ObjectSet& objects, const BenchConfig& config,
                 const PolicyRegistry& registry, Worker& w, LineAppender& appender,
                 std::atomic<int>& finished, HeapCounts& heaps) {
  const uint64_t heap_seed = BenchHeapSeed(config.seed, u.size, u.index);
  auto gen = w.generators.find(u.size);
  if (gen == w.generators.end()) {
    HeapConfig hc = config.heap;
    hc.num_objects = u.size;
    gen = w.generators
              .emplace(u.size,
                       StoredHeapGenerator(objects, hc, config.heap_store, config.code_version))
              .first;
  }
  // the study's identity of a trial, whatever the trial itself recorded
  auto stamp = [&](TrialRecord& t, const std::string& policy, double heap_s) {
    t.policy = policy;
    t.num_objects = u.size;  // the study's N, even if an object fell out while settling
    t.heap_index = u.index;
    t.heap_seed = heap_seed;
    t.heap_s = heap_s;
  };
  // the heap, or a failed trial for each policy
  const auto heap_start = Clock::now();
  std::optional<HeapSim> sim;
  std::string heap_error;
  try {
    sim.emplace(gen->second.Generate(heap_seed, w.renderer));
  } catch (const std::runtime_error& e) {
    heap_error = e.what();
  }
  const double heap_s = std::chrono::duration<double>(Clock::now() - heap_start).count();
  if (!sim) {
    ++heaps.failed;
    for (const std::string& p : u.policies) {
      TrialRecord t;
      stamp(t, p, heap_s);
      t.end = TrialEnd::kHeapFailed;
      t.reason = heap_error;
      appender.Append(TrialToJson(t).dump());
      ++finished;
    }
    return;
  }
  ++(gen->second.last_from_store() ? heaps.loaded : heaps.generated);
  const SimSnapshot settled = sim->Save();
  // RGB-D perception recognises the target from k images of it alone, made once per heap
  std::optional<TargetRecognizer> recognizer;
  if (config.trial.perception.mode == PerceptionMode::kRgbd && sim->scene().heap.target >= 0) {
    recognizer.emplace(MakeTargetRecognizer(
        sim->scene().models[static_cast<size_t>(sim->scene().heap.target)], config.trial.perception,
        config.heap, DeriveSeed(heap_seed, 55), w.renderer));
  }
  for (const std::string& p : u.policies) {
    // every policy starts from the same settled heap
    sim->Restore(settled);
    const std::unique_ptr<SearchPolicy> policy = registry.Make(p);
    TrialRecord t;
    try {
      t = RunTrial(*sim, w.renderer, *policy, w.planners.view(), config.trial,
                   TrialSeed(heap_seed, p), {}, recognizer ? &*recognizer : nullptr);
    } catch (const std::runtime_error& e) {
      t.end = TrialEnd::kSimError;
      t.reason = e.what();
    }
    stamp(t, p, heap_s);
    appender.Append(TrialToJson(t).dump());
    ++finished;
  }
}

// a store keyed by a code version that does not name its code could mix two codes' heaps;
// its folder is made here, or the run refused
void CheckHeapStore(const BenchConfig& config) {
  if (config.heap_store.empty()) return;
  if (!CodeVersionIsClean(config.code_version)) {
    throw std::invalid_argument("--heap-store: this build's code version '" + config.code_version +
                                "' does not name its code (built from a modified tree); commit "
                                "and rebuild, or run without the store");
  }
  std::error_code ec;
  fs::create_directories(config.heap_store, ec);
  if (ec || !fs::is_directory(config.heap_store, ec)) {
    throw std::invalid_argument("--heap-store " + config.heap_store.string() +
                                ": cannot make the folder (" +
                                (ec ? ec.message() : std::string("not a folder")) + ")");
  }
}

// the trials already in the file, after dropping a killed writer's torn last line
std::set<TrialKey> DoneTrials(const fs::path& trials_file) {
  DropTornTail(trials_file);
  std::set<TrialKey> done;
  for (const TrialRecord& t : ReadTrials(trials_file)) done.insert(KeyOf(t));
  return done;
}

// session.json, the running invocation's line; one that cannot be written (a full disk) is
// skipped: the workers' own writes stop the run
void WriteHeartbeat(const fs::path& session_file, const nlohmann::json& line) {
  try {
    WriteFileAtomic(session_file, line.dump() + "\n");
  } catch (const std::exception&) {
  }
}

// files an ended invocation's line in sessions.jsonl and removes its heartbeat; on a full disk
// the heartbeat stays (the next invocation files it) and `fatal` says why, unless it says more
void FileSession(LineAppender& sessions, const fs::path& session_file, const nlohmann::json& line,
                 std::string& fatal) {
  try {
    sessions.Append(line.dump());
    std::error_code ec;
    fs::remove(session_file, ec);
  } catch (const std::exception& e) {
    if (fatal.empty()) fatal = e.what();
  }
}

// an invocation's line of sessions.jsonl: its wall time since `start`, what it ran and skipped
nlohmann::json SessionLine(const BenchConfig& config, Clock::time_point start, int trials_run,
                           int trials_skipped, const HeapCounts& heaps, bool finished_run) {
  return {{finished_run ? "finished_utc" : "last_seen_utc", UtcNow()},
          {"wall_s", std::chrono::duration<double>(Clock::now() - start).count()},
          {"trials_run", trials_run},
          {"trials_skipped", trials_skipped},
          {"heaps_generated", heaps.generated.load()},
          {"heaps_from_store", heaps.loaded.load()},
          {"workers", config.workers},
          {"code_version", config.code_version},
          {"mujoco_version", mj_versionString()},
          {"shard", {{"index", config.shard_index}, {"count", config.shard_count}}},
          {"hardware_threads", HardwareWorkers()},
          {"interrupted", !finished_run}};
}

}  // namespace

BenchResult RunBench(const ObjectSet& objects, const BenchConfig& config, const fs::path& out_dir,
                     bool resume, const std::function<void(int, int)>& progress,
                     const PolicyRegistry& registry) {
  const auto start = Clock::now();
  CheckHeapStore(config);
  // one writer for the run folder, for the whole invocation
  const FolderLock writer = FolderLock::Acquire(out_dir, "study run");
  // every object file is read once first: a broken one stops the run with its name, rather
  // than failing each heap that draws it (and failing it for good)
  for (size_t i = 0; i < objects.size(); ++i) objects.Load(i);
  PrepareRunFolder(out_dir, BenchManifest(config, objects, registry), resume);

  // the seed's simulator: every worker reads the same grasp tables, each loaded on first use
  const std::unique_ptr<GraspTableStore> tables = MakeGraspTableStore(
      objects, config.trial.simulator, config.trial.seed_simulator, config.heap.tools);

  // what is already done, and what is left of this shard
  const fs::path trials_file = out_dir / "trials.jsonl", session_file = out_dir / "session.json";
  BenchResult result;
  const std::vector<HeapUnit> units = PendingUnits(config, DoneTrials(trials_file), result);

  LineAppender appender(trials_file);
  LineAppender sessions(out_dir / "sessions.jsonl");
  FileInterruptedSession(session_file, sessions);

  // the workers take heaps in order until none is left or one fails
  std::atomic<int> finished{0};
  HeapCounts heaps;
  std::string fatal;
  // this invocation's line of sessions.jsonl; kept current in session.json while running so
  // a killed invocation's wall time is not lost (the next one files it)
  auto session_line = [&](bool finished_run) {
    return SessionLine(config, start, finished.load(), result.trials_skipped, heaps, finished_run);
  };
  // progress and the heartbeat from this thread: at once, then every 10 s. A heartbeat that
  // cannot be written (a full disk) is skipped: the workers' own writes stop the run
  auto beat = [&] { WriteHeartbeat(session_file, session_line(false)); };
  beat();
  auto last_beat = Clock::now();
  WorkerPoolOptions pool;
  pool.workers = config.workers;
  pool.progress_period_s = 0.5;
  pool.progress = [&](int, int) {
    if (progress) progress(result.trials_skipped + finished.load(), result.trials_total);
    if (Clock::now() - last_beat > std::chrono::seconds(10)) {
      beat();
      last_beat = Clock::now();
    }
  };
  // each worker owns its generators, renderer and planners; the first error stops the run
  // (its session is still filed below)
  try {
    ParallelFor(
        static_cast<int>(units.size()), pool,
        [&](int) {
          return std::unique_ptr<Worker>(new Worker{
              {}, Renderer(), MakeTrialPlanners(config.heap, config.trial, tables.get())});
        },
        [&](std::unique_ptr<Worker>& w, int i) {
          RunHeapUnit(units[static_cast<size_t>(i)], objects, config, registry, *w, appender,
                      finished, heaps);
        });
  } catch (const std::exception& e) {
    fatal = e.what();
  }
  if (progress) progress(result.trials_skipped + finished.load(), result.trials_total);
  result.trials_run = finished.load();
  result.heaps_failed = heaps.failed.load();
  result.heaps_loaded = heaps.loaded.load();
  result.heaps_generated = heaps.generated.load();
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();

  // one line per invocation: what the report's wall time and throughput add up
  FileSession(sessions, session_file, session_line(true), fatal);
  if (!fatal.empty()) throw std::runtime_error("study stopped: " + fatal);
  return result;
}

int ShardTrialCount(int heaps, int sizes, int policies, int index, int count) {
  if (count < 1 || index < 0 || index >= count) return 0;
  // units index, index + count, ... of heaps x sizes
  const int units = heaps * sizes;
  const int in_shard = units > index ? (units - index - 1) / count + 1 : 0;
  return in_shard * policies;
}

namespace {
// the shard of a manifest and the trials it should hold (trials_done left at 0)
RunProgress ShardProgress(const RunManifest& m) {
  RunProgress p;
  p.shard_index = m.shard_index;
  p.shard_count = m.shard_count;
  p.trials_expected =
      ShardTrialCount(m.heaps, static_cast<int>(m.sizes.size()),
                      static_cast<int>(m.policies.size()), m.shard_index, m.shard_count);
  return p;
}
}  // namespace

RunProgress ReadRunProgress(const fs::path& run_dir) {
  RunProgress p = ShardProgress(ReadManifest(run_dir));
  p.trials_done = static_cast<int>(ReadTrials(run_dir / "trials.jsonl", &p.torn_lines).size());
  return p;
}

MergeResult MergeRuns(const std::vector<fs::path>& inputs, const fs::path& out_dir,
                      const MergeOptions& options) {
  if (inputs.empty()) throw std::invalid_argument("merge: no run folders given");
  MergeResult r;
  nlohmann::json identity, first;
  std::map<TrialKey, TrialRecord> trials;
  std::string sessions;
  // each folder's shard and how many of its trials it holds, for a refusal that names them
  std::vector<std::pair<fs::path, RunProgress>> shards;
  for (const fs::path& dir : inputs) {
    const RunManifest run = ReadManifest(dir);
    const nlohmann::json& m = run.recorded;
    if (identity.is_null()) {
      identity = StudyIdentity(m);
      first = m;
    } else if (const std::string diff =
                   DescribeDifference(identity, StudyIdentity(m), "in the first folder");
               !diff.empty()) {
      throw std::invalid_argument(dir.string() + ": another run than " + inputs[0].string() +
                                  " (only --shard may differ): the first difference is " + diff);
    }
    // a torn last line (a killed shard) is left out and counted among the missing
    RunProgress progress = ShardProgress(run);
    const std::vector<TrialRecord> folder_trials =
        ReadTrials(dir / "trials.jsonl", &progress.torn_lines);
    progress.trials_done = static_cast<int>(folder_trials.size());
    for (const TrialRecord& t : folder_trials) {
      const auto [it, inserted] = trials.emplace(KeyOf(t), t);
      if (inserted) continue;
      ++r.duplicates;
      // equal up to wall-clock figures: the same trial run twice
      if (TrialOutcomeJson(it->second) != TrialOutcomeJson(t)) {
        throw std::invalid_argument(dir.string() + ": trial " + t.policy +
                                    " N=" + std::to_string(t.num_objects) + " heap " +
                                    std::to_string(t.heap_index) +
                                    " differs from the same trial in another folder");
      }
    }
    shards.emplace_back(dir, progress);
    std::error_code ec;
    if (fs::exists(dir / "sessions.jsonl", ec)) sessions += ReadFile(dir / "sessions.jsonl");
    ++r.runs;
  }
  // the merged run is shard 0 of 1
  nlohmann::json merged = first;
  merged["shard"] = {{"index", 0}, {"count", 1}};
  const int expected =
      static_cast<int>(identity.at("policies").size() * identity.at("sizes").size()) *
      identity.at("heaps").get<int>();
  r.trials = static_cast<int>(trials.size());
  r.missing = expected - r.trials;
  if (options.require_complete && r.missing > 0)
    throw std::invalid_argument(DescribeMissingShards(shards, r.missing, expected));
  std::vector<TrialRecord> sorted;
  for (const auto& [key, t] : trials) sorted.push_back(t);
  SortTrials(sorted, identity.at("policies").get<std::vector<std::string>>());
  std::string lines;
  for (const TrialRecord& t : sorted) lines += TrialToJson(t).dump() + "\n";
  // one writer for the merged folder; a refused merge leaves no folder behind
  const FolderLock writer = FolderLock::Acquire(out_dir, "study merge");
  WriteFileAtomic(out_dir / "trials.jsonl", lines);
  WriteFileAtomic(out_dir / "sessions.jsonl", sessions);
  WriteRunManifest(out_dir, merged);
  return r;
}

}  // namespace mechsearch
