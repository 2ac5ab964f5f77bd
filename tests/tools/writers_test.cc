// What each writer guarantees after a second writer, a kill and a full disk, with real
// processes: one writer per folder (the second fails at once naming the holder), SIGKILL at
// seeded moments then --resume ends with the trials or files of one uninterrupted run, a write
// past the file-size limit stops with one line and resumes with nothing lost or repeated, and
// a file that is not a regular one is named, never read.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/cli_run.h"
#include "../support/scratch_dir.h"
#include "mechsearch/base/folder_lock.h"
#include "mechsearch/base/random.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Cli;

// a small seed-mode study of 2 policies x 40 heaps of 4 objects (80 trials, a few seconds)
std::vector<std::string> StudyArgs(const fs::path& objects, const fs::path& out) {
  return {"study",         "run",
          "--simulator",   "seed",
          "--policies",    "largest-first,random",
          "--num-objects", "4",
          "--heaps",       "40",
          "--jobs",        "2",
          "--objects",     objects.string(),
          "--out",         out.string()};
}

// a small dataset: 24 heaps of 4-6 objects, 2 views each
std::vector<std::string> DatasetArgs(const fs::path& objects, const fs::path& out) {
  return {"dataset", "generate", "--heaps", "24",        "--views",        "2",     "--num-objects",
          "4-6",     "--jobs",   "2",       "--objects", objects.string(), "--out", out.string()};
}

// the trials of a run folder without their timings, by (N, heap, policy); fails the test on
// a line that is not whole JSON or a trial held twice
std::map<std::string, json> TrialsOf(const fs::path& dir) {
  std::map<std::string, json> trials;
  std::istringstream lines(ReadFile(dir / "trials.jsonl"));
  std::string line;
  while (std::getline(lines, line)) {
    json t;
    try {
      t = json::parse(line);
    } catch (const json::exception& e) {
      ADD_FAILURE() << dir << ": a line that is not JSON: " << line.substr(0, 80);
      continue;
    }
    t.erase("wall_s"), t.erase("heap_s");
    for (json& a : t["actions"]) {
      for (const char* k : {"plan_ms", "render_ms", "execute_ms", "perceive_ms", "phase_ms"})
        a.erase(k);
    }
    const std::string key = std::to_string(t.at("num_objects").get<int>()) + "/" +
                            std::to_string(t.at("heap_index").get<int>()) + "/" +
                            t.at("policy").get<std::string>();
    EXPECT_FALSE(trials.count(key)) << dir << ": " << key << " twice";
    trials[key] = t;
  }
  return trials;
}

// every file of a folder but its lock, by relative path, with its bytes
std::map<std::string, std::string> FilesOf(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == kFolderLockName) continue;
    files[fs::relative(e.path(), dir).string()] = ReadFile(e.path());
  }
  return files;
}

// mechsearch ARGS with a file-size limit; its output comes through a FIFO, which the limit
// does not cut short as it would a file
testing::CliRun LimitedCli(const fs::path& scratch, std::vector<std::string> args,
                           uint64_t file_size_bytes) {
  args.insert(args.begin(), MECHSEARCH_CLI);
  const fs::path fifo = scratch / "limited.fifo";
  std::error_code ec;
  fs::remove(fifo, ec);
  if (::mkfifo(fifo.c_str(), 0644) != 0) return {-1, "cannot make " + fifo.string()};
  std::string output;
  std::thread reader([&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char buf[4096];
    for (ssize_t n; fd >= 0 && (n = ::read(fd, buf, sizeof(buf))) > 0;)
      output.append(buf, static_cast<size_t>(n));
    if (fd >= 0) ::close(fd);
  });
  const ChildStatus st =
      RunChild(args, {.timeout_s = 240, .file_size_bytes = file_size_bytes}, fifo);
  reader.join();
  return {st.end == ChildStatus::End::kExited ? st.exit_code : -1, output};
}

// runs ARGS, killing it with SIGKILL after seeded random times, then ARGS + --resume until
// one invocation finishes; returns the kills. The first four invocations get 10-25% of
// `whole_s`, the uninterrupted run's time, so that at least three are cut short.
int RunKilledAndResumed(const fs::path& scratch, const std::vector<std::string>& args,
                        uint64_t seed, double whole_s) {
  Rng rng(seed);
  int kills = 0;
  for (int attempt = 0; attempt < 30; ++attempt) {
    std::vector<std::string> a = {MECHSEARCH_CLI};
    a.insert(a.end(), args.begin(), args.end());
    if (attempt > 0) a.push_back("--resume");
    // the first four invocations are cut short; later ones get more time each
    const double limit = attempt < 4 ? rng.Uniform(0.10, 0.25) * whole_s : 60.0 * attempt;
    const ChildStatus st = RunChild(a, {.timeout_s = limit}, scratch / "killed.txt");
    if (st.end == ChildStatus::End::kExited) {
      EXPECT_EQ(st.exit_code, 0) << ReadFile(scratch / "killed.txt");
      return kills;
    }
    EXPECT_EQ(st.end, ChildStatus::End::kTimedOut);
    ++kills;
  }
  ADD_FAILURE() << "never finished";
  return kills;
}

class WritersTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new fs::path(testing::FreshScratchDir("writers"));
    GenerateObjectSet(*scratch_ / "objects", 60, 0, 2);
    // the grasp tables the seed mode reads, made once; then the uninterrupted runs everything
    // is checked against, each timed
    const auto tables = Cli(*scratch_, {"objects", "grasps", (*scratch_ / "objects").string()});
    ASSERT_EQ(tables.exit_code, 0) << tables.output;
    for (const char* name : {"study", "dataset"}) {
      const bool study = std::string(name) == "study";
      const auto t0 = std::chrono::steady_clock::now();
      const testing::CliRun r =
          Cli(*scratch_, study ? StudyArgs(*scratch_ / "objects", *scratch_ / name)
                               : DatasetArgs(*scratch_ / "objects", *scratch_ / name));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      (study ? study_s_ : dataset_s_) =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  static void TearDownTestSuite() { delete scratch_; }
  static fs::path Objects() { return *scratch_ / "objects"; }
  static fs::path Reference(const char* name) { return *scratch_ / name; }
  static fs::path* scratch_;
  static double study_s_, dataset_s_;  // the uninterrupted runs' wall times
};
fs::path* WritersTest::scratch_ = nullptr;
double WritersTest::study_s_ = 0, WritersTest::dataset_s_ = 0;

TEST_F(WritersTest, ASecondWriterOfARunOrDatasetFolderFailsAtOnceNamingTheHolder) {
  const fs::path dir = testing::FreshScratchDir("writers_second");
  for (const char* kind : {"study", "dataset"}) {
    const fs::path out = dir / kind;
    const std::vector<std::string> args =
        std::string(kind) == "study" ? StudyArgs(Objects(), out) : DatasetArgs(Objects(), out);
    // the first writer in a thread of its own; wait until it holds the lock
    testing::CliRun first;
    fs::create_directories(dir / "first");
    std::thread holder([&] { first = Cli(dir / "first", args); });
    const auto start = std::chrono::steady_clock::now();
    bool held = false;
    while (!held && std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
      std::error_code ec;
      held = fs::exists(out / kFolderLockName, ec) && fs::file_size(out / kFolderLockName, ec) > 0;
      if (!held) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!held) holder.join();
    ASSERT_TRUE(held) << kind << ": the first writer never took the lock";
    // the second, as a requeued task would start it: refused at once, naming the holder
    std::vector<std::string> again = args;
    again.push_back("--resume");
    fs::create_directories(dir / "second");
    const auto t0 = std::chrono::steady_clock::now();
    const testing::CliRun second = Cli(dir / "second", again, 60);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    holder.join();
    EXPECT_NE(second.exit_code, 0) << kind << ": " << second.output;
    EXPECT_NE(second.output.find("another writer holds it"), std::string::npos) << second.output;
    EXPECT_NE(second.output.find(out.string()), std::string::npos) << second.output;
    EXPECT_NE(second.output.find(" pid "), std::string::npos) << second.output;
    EXPECT_LT(seconds, 20) << kind << ": the second writer did not fail at once";
    // the first finished alone: the same trials or files as the uninterrupted run
    ASSERT_EQ(first.exit_code, 0) << first.output;
    if (std::string(kind) == "study")
      EXPECT_EQ(TrialsOf(out), TrialsOf(Reference("study")));
    else
      EXPECT_EQ(FilesOf(out), FilesOf(Reference("dataset")));
  }
}

TEST_F(WritersTest, AStudyKilledAtSeededMomentsResumesToTheTrialsOfOneRun) {
  const fs::path dir = testing::FreshScratchDir("writers_kill_study");
  const int kills = RunKilledAndResumed(dir, StudyArgs(Objects(), dir / "run"), 11, study_s_);
  EXPECT_GE(kills, 3);
  EXPECT_EQ(TrialsOf(dir / "run"), TrialsOf(Reference("study")));
}

TEST_F(WritersTest, ADatasetKilledAtSeededMomentsResumesToTheFilesOfOneRun) {
  const fs::path dir = testing::FreshScratchDir("writers_kill_dataset");
  const int kills = RunKilledAndResumed(dir, DatasetArgs(Objects(), dir / "set"), 12, dataset_s_);
  EXPECT_GE(kills, 3);
  EXPECT_EQ(FilesOf(dir / "set"), FilesOf(Reference("dataset")));
}

TEST_F(WritersTest, AFullDiskStopsAStudyWithOneLineAndItResumesWithNothingLostOrRepeated) {
  const fs::path dir = testing::FreshScratchDir("writers_full_study");
  const uintmax_t whole = fs::file_size(Reference("study") / "trials.jsonl");
  // room for the run's manifest and about half its trials
  const uint64_t limit =
      std::max<uint64_t>(whole / 2, fs::file_size(Reference("study") / "run.json") + 4096);
  const testing::CliRun full = LimitedCli(dir, StudyArgs(Objects(), dir / "run"), limit);
  EXPECT_NE(full.exit_code, 0) << full.output;
  EXPECT_NE(full.output.find("trials.jsonl: write failed: File too large"), std::string::npos)
      << full.output;
  // every line left is a whole trial, and fewer than all of them
  const auto partial = TrialsOf(dir / "run");
  EXPECT_GT(partial.size(), 0u);
  EXPECT_LT(partial.size(), 80u);
  EXPECT_LE(fs::file_size(dir / "run" / "trials.jsonl"), limit);
  // space again: the resumed run ends with the uninterrupted run's trials
  std::vector<std::string> resume = StudyArgs(Objects(), dir / "run");
  resume.push_back("--resume");
  const testing::CliRun again = Cli(dir, resume);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(TrialsOf(dir / "run"), TrialsOf(Reference("study")));
}

TEST_F(WritersTest, AFullDiskStopsADatasetWithOneLineAndItResumesToTheFilesOfOneRun) {
  const fs::path dir = testing::FreshScratchDir("writers_full_dataset");
  // a depth image in metres is 512 x 384 x 4 bytes: past this limit
  const testing::CliRun full = LimitedCli(dir, DatasetArgs(Objects(), dir / "set"), 200'000);
  EXPECT_NE(full.exit_code, 0) << full.output;
  EXPECT_NE(full.output.find("File too large"), std::string::npos) << full.output;
  std::vector<std::string> resume = DatasetArgs(Objects(), dir / "set");
  resume.push_back("--resume");
  const testing::CliRun again = Cli(dir, resume);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(FilesOf(dir / "set"), FilesOf(Reference("dataset")));
}

// runs two mechsearch commands at once, each with its own output file
std::pair<testing::CliRun, testing::CliRun> RunTogether(const fs::path& dir,
                                                        const std::vector<std::string>& a,
                                                        const std::vector<std::string>& b) {
  fs::create_directories(dir / "one"), fs::create_directories(dir / "two");
  testing::CliRun ra, rb;
  std::thread one([&] { ra = Cli(dir / "one", a); });
  std::thread two([&] { rb = Cli(dir / "two", b); });
  one.join(), two.join();
  return {ra, rb};
}

// the files under a folder whose names say they were left half-written
std::vector<std::string> Leftovers(const fs::path& dir) {
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos || name.find(".partial") != std::string::npos)
      left.push_back(e.path().string());
  }
  return left;
}

TEST_F(WritersTest, TwoProcessesFillingOneCacheBothEndWithOneValidCopyOfEachEntry) {
  const fs::path dir = testing::FreshScratchDir("writers_cache");
  // grasp tables: one process alone, then two at once on a copy without tables
  for (const char* name : {"alone", "together"}) {
    fs::copy(Objects(), dir / name, fs::copy_options::recursive);
    fs::remove_all(dir / name / "grasps");
  }
  const testing::CliRun alone = Cli(dir, {"objects", "grasps", (dir / "alone").string()});
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  const std::vector<std::string> grasps = {"objects", "grasps", (dir / "together").string()};
  const auto [a, b] = RunTogether(dir / "grasps_runs", grasps, grasps);
  EXPECT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(FilesOf(dir / "together" / "grasps"), FilesOf(dir / "alone" / "grasps"));
  EXPECT_EQ(Leftovers(dir / "together"), std::vector<std::string>{});
  // the built-in object set, made by two processes at once into an empty cache
  const fs::path cache = dir / "cache";
  fs::create_directories(cache);
  ::setenv("MECHSEARCH_CACHE", cache.c_str(), 1);
  const std::vector<std::string> list = {"objects", "list"};
  const auto [c, d] = RunTogether(dir / "builtin_runs", list, list);
  ::unsetenv("MECHSEARCH_CACHE");
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(d.exit_code, 0) << d.output;
  EXPECT_EQ(c.output, d.output);  // both list the one set
  int sets = 0;
  for (const auto& e : fs::directory_iterator(cache))
    sets += e.path().filename().string().starts_with("builtin-");
  EXPECT_EQ(sets, 1);
  EXPECT_EQ(Leftovers(cache), std::vector<std::string>{});
}

// six box meshes (OBJ), 10-15 x 6 x 4 cm
std::vector<std::string> BoxMeshes(const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<std::string> files;
  for (int k = 0; k < 6; ++k) {
    std::string obj;
    for (int i = 0; i < 8; ++i)
      obj += "v " + std::to_string((i >> 2 & 1) * (0.10 + 0.01 * k)) + " " +
             std::to_string((i >> 1 & 1) * 0.06) + " " + std::to_string((i & 1) * 0.04) + "\n";
    obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    files.push_back((dir / ("box" + std::to_string(k) + ".obj")).string());
    WriteFileAtomic(files.back(), obj);
  }
  return files;
}

// the object names an object set's index lists, each with its file's bytes
std::map<std::string, std::string> ObjectsOf(const fs::path& set) {
  std::map<std::string, std::string> objects;
  const json index = json::parse(ReadFile(set / "objects.json"));
  for (const json& o : index.at("objects")) {
    const std::string name = o.at("name").get<std::string>();
    objects[name] = ReadFile(set / "objects" / (name + ".msgpack"));
  }
  return objects;
}

TEST_F(WritersTest, AnImportIsOneWriterAndAFullDiskStopsItWithAWholeIndex) {
  const fs::path dir = testing::FreshScratchDir("writers_import");
  const std::vector<std::string> meshes = BoxMeshes(dir / "meshes");
  auto import = [&](const fs::path& set) {
    std::vector<std::string> args = {"objects", "import"};
    args.insert(args.end(), meshes.begin(), meshes.end());
    for (const std::string& a : {std::string("--jobs"), std::string("1"), std::string("--cache"),
                                 (dir / "cache").string(), std::string("--out"), set.string()})
      args.push_back(a);
    return args;
  };
  const testing::CliRun alone = Cli(dir, import(dir / "alone"));
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  // a writer holding the set: the import is refused at once
  {
    const FolderLock held = FolderLock::Acquire(dir / "set", "test");
    const testing::CliRun second = Cli(dir, import(dir / "set"), 60);
    EXPECT_NE(second.exit_code, 0);
    EXPECT_NE(second.output.find("another writer holds it (test, pid"), std::string::npos)
        << second.output;
  }
  // the index cannot grow past a few objects: the import stops with one line
  const uint64_t room = fs::file_size(dir / "alone" / "objects.json") / 2;  // about 3 objects
  const testing::CliRun full = LimitedCli(dir, import(dir / "set"), room);
  EXPECT_NE(full.exit_code, 0) << full.output;
  EXPECT_NE(full.output.find("import stopped: " + (dir / "set" / "objects.json").string() +
                             ": write failed: File too large"),
            std::string::npos)
      << full.output;
  const auto partial = ObjectsOf(dir / "set");  // the index is whole and its objects load
  EXPECT_GT(partial.size(), 0u) << ReadFile(dir / "set" / "objects.json");
  EXPECT_LT(partial.size(), 6u);
  // space again: the same import ends with the set of one uninterrupted import
  const testing::CliRun again = Cli(dir, import(dir / "set"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(ObjectsOf(dir / "set"), ObjectsOf(dir / "alone"));
}

TEST_F(WritersTest, TwoStudiesSharingAHeapStoreAndTwoImportsSharingACacheAgree) {
  const fs::path dir = testing::FreshScratchDir("writers_shared");
  // the import cache: two imports of the same meshes into two sets at once
  const std::vector<std::string> meshes = BoxMeshes(dir / "meshes");
  auto import = [&](const fs::path& set) {
    std::vector<std::string> args = {"objects", "import"};
    args.insert(args.end(), meshes.begin(), meshes.end());
    for (const std::string& a :
         {std::string("--cache"), (dir / "cache").string(), std::string("--out"), set.string()})
      args.push_back(a);
    return args;
  };
  const auto [i1, i2] =
      RunTogether(dir / "import_runs", import(dir / "set1"), import(dir / "set2"));
  ASSERT_EQ(i1.exit_code, 0) << i1.output;
  ASSERT_EQ(i2.exit_code, 0) << i2.output;
  EXPECT_EQ(ObjectsOf(dir / "set1").size(), 6u);
  EXPECT_EQ(ObjectsOf(dir / "set1"), ObjectsOf(dir / "set2"));
  EXPECT_EQ(Leftovers(dir / "cache"), std::vector<std::string>{});
  // the heap store: two studies of the same heaps at once, one store
  auto study = [&](const char* out) {
    std::vector<std::string> args = StudyArgs(Objects(), dir / out);
    args.push_back("--heap-store");
    args.push_back((dir / "store").string());
    return args;
  };
  const auto [a, b] = RunTogether(dir / "store_runs", study("a"), study("b"));
  if (a.output.find("does not name its code") != std::string::npos)
    GTEST_SKIP() << "the heap store needs a build of a committed tree";
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(TrialsOf(dir / "a"), TrialsOf(Reference("study")));
  EXPECT_EQ(TrialsOf(dir / "b"), TrialsOf(Reference("study")));
  EXPECT_EQ(Leftovers(dir / "store"), std::vector<std::string>{});
  // a third study reads every heap from the store, with the same trials
  const testing::CliRun c = Cli(dir, study("c"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("40 heaps loaded, 0 generated"), std::string::npos) << c.output;
  EXPECT_EQ(TrialsOf(dir / "c"), TrialsOf(Reference("study")));
}

TEST_F(WritersTest, AnObjectFileThatIsAFifoOrADeviceIsNamedNotRead) {
  const fs::path dir = testing::FreshScratchDir("writers_hostile");
  fs::copy(Objects(), dir / "objects", fs::copy_options::recursive);
  // every object's file becomes a FIFO, then a link to /dev/zero: whichever the heap draws
  // first is named
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir / "objects" / "objects"))
    files.push_back(e.path());
  for (const char* kind : {"a FIFO", "a character device"}) {
    for (const fs::path& file : files) {
      fs::remove(file);
      if (std::string(kind) == "a FIFO")
        ASSERT_EQ(::mkfifo(file.c_str(), 0644), 0);
      else
        fs::create_symlink("/dev/zero", file);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const testing::CliRun r = Cli(
        dir, {"heap", "--objects", (dir / "objects").string(), "--out", (dir / "heap").string()},
        30);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20);
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(".msgpack: not a regular file (" + std::string(kind) + ")"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find((dir / "objects" / "objects").string()), std::string::npos) << r.output;
  }
  // a configuration that is a FIFO: named the same way
  ASSERT_EQ(::mkfifo((dir / "config.json").c_str(), 0644), 0);
  const testing::CliRun config =
      Cli(dir, {"config", "--config", (dir / "config.json").string()}, 30);
  EXPECT_NE(config.exit_code, 0);
  EXPECT_NE(config.output.find("not a regular file (a FIFO)"), std::string::npos) << config.output;
}

}  // namespace
}  // namespace mechsearch
