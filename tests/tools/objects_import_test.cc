// `mechsearch objects import` as a user runs it: a batch with files that crash or hang the
// mesh reader, a parent killed mid-batch, and a fuzz run over mutated files of every format.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../support/mesh_files.h"
#include "../support/scratch_dir.h"
#include "../support/test_meshes.h"

#include "mechsearch/base/child_process.h"
#include "mechsearch/models/object_set.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using testing::WriteText;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// what one run of the command printed, per file
struct ImportRun {
  ChildStatus status;
  std::string output;
  std::map<std::string, std::string> lines;  // file -> "ok ..." or "FAIL ..." (the rest)
  int line_count = 0;                        // ok/FAIL lines, repeated files included
};

ImportRun ParseOutput(ChildStatus st, std::string output) {
  ImportRun run{st, std::move(output), {}, 0};
  std::istringstream in(run.output);
  std::string line;
  static const std::regex kLine(R"(^(ok|FAIL)  +(.+?): (.*)$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (!std::regex_match(line, m, kLine)) continue;
    ++run.line_count;
    run.lines[m[2].str()] = m[1].str() + " " + m[3].str();
  }
  return run;
}

class ObjectsImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::FreshScratchDir("objects_import");
    fs::create_directories(dir_ / "in");
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Input(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / "in" / name;
    WriteText(p, bytes);
    return p;
  }

  // the command line: mechsearch objects import FILES --out dir_/set ARGS
  std::vector<std::string> Command(const std::vector<fs::path>& files,
                                   const std::vector<std::string>& args) const {
    std::vector<std::string> argv = {MECHSEARCH_CLI, "objects", "import"};
    for (const fs::path& f : files) argv.push_back(f.string());
    argv.insert(argv.end(), {"--out", (dir_ / "set").string()});
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }

  ImportRun Run(const std::vector<fs::path>& files, const std::vector<std::string>& args,
                double timeout_s = 240.0) {
    const fs::path out = dir_ / "output.txt";
    fs::remove(out);
    ChildStatus st = RunChild(Command(files, args), {.timeout_s = timeout_s}, out);
    return ParseOutput(st, Slurp(out));
  }

  // the names the set's index lists, after checking that it opens and every object loads
  std::set<std::string> IndexedNames() const {
    std::set<std::string> names;
    const ObjectSet set = ObjectSet::Open(dir_ / "set");
    for (size_t i = 0; i < set.size(); ++i) {
      names.insert(set.summaries()[i].name);
      EXPECT_NO_THROW(set.Load(i)) << set.summaries()[i].name;
    }
    return names;
  }

  fs::path dir_;
};

std::string CubeObj() { return testing::ObjText(testing::Box(Eigen::Vector3d(0.05, 0.04, 0.03))); }

// an ASCII PLY cut short in its vertex list: assimp 5.2.5 aborts on it (an ai_assert in its
// triangulation step)
std::string PlyCutInItsVertices() {
  const std::string ply = testing::AsciiPlyText(testing::Box(Eigen::Vector3d::Constant(0.05)));
  return ply.substr(0, ply.find("end_header\n") + 11 + 60);
}

// a PLY header cut short: assimp 5.2.5's reader never returns
std::string PlyCutInItsHeader() {
  return "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\npro";
}

TEST_F(ObjectsImportTest, FilesThatCrashOrHangTheReaderFailAloneAndTheRestImport) {
  const fs::path good = Input("good.obj", CubeObj());
  const fs::path crash = Input("crash.ply", PlyCutInItsVertices());
  const fs::path hang = Input("hang.ply", PlyCutInItsHeader());
  const fs::path other =
      Input("other.stl", testing::BinaryStlBytes(testing::Box(Eigen::Vector3d(0.03, 0.06, 0.02))));
  const ImportRun run = Run({good, crash, hang, other}, {"--no-cache", "--timeout", "2"});
  ASSERT_EQ(run.status.end, ChildStatus::End::kExited) << run.output;
  EXPECT_EQ(run.status.exit_code, 1) << "a batch with failures exits 1";
  EXPECT_EQ(run.line_count, 4) << run.output;
  EXPECT_TRUE(run.lines.at(good.string()).starts_with("ok ")) << run.output;
  EXPECT_TRUE(run.lines.at(other.string()).starts_with("ok ")) << run.output;
  EXPECT_TRUE(run.lines.at(crash.string()).starts_with("FAIL the mesh reader crashed (SIGABRT)"))
      << run.output;
  EXPECT_EQ(run.lines.at(hang.string()), "FAIL timed out after 2 s while reading the mesh");
  EXPECT_NE(run.output.find("imported 2 of 4 files"), std::string::npos) << run.output;
  EXPECT_EQ(IndexedNames(), (std::set<std::string>{"good", "other"}));
}

// --fit-size with --variants: each file K times, sized over the range, named STEM_vK; bad
// ranges and --variants without sizes are refused with the flag named, nothing written
TEST_F(ObjectsImportTest, VariantsSpreadTheFittedSizeAndBadRangesAreRefused) {
  const fs::path a = Input("a.obj", CubeObj());
  ImportRun run = Run({a}, {"--no-cache", "--fit-size", "0.1-0.2", "--variants", "2"});
  ASSERT_EQ(run.status.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("imported 2 of 2 objects (1 files x 2 variants)"), std::string::npos)
      << run.output;
  EXPECT_EQ(IndexedNames(), (std::set<std::string>{"a_v0", "a_v1"}));
  const ObjectSet set = ObjectSet::Open(dir_ / "set");
  std::vector<double> sides;
  for (size_t i = 0; i < set.size(); ++i) sides.push_back(set.Load(i).LongestSide());
  std::sort(sides.begin(), sides.end());
  EXPECT_NEAR(sides[0], 0.125, 1e-6);  // cell centres of [0.1, 0.2] in two (stored as float)
  EXPECT_NEAR(sides[1], 0.175, 1e-6);
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--variants", "3"},
                                              {"--fit-size", "0.2-0.1"},
                                              {"--fit-size", "big"},
                                              {"--fit-size", "-0.1"},
                                              {"--fit-size", "0.1-0.2x"}}) {
    fs::remove_all(dir_ / "set");
    std::vector<std::string> args = {"--no-cache"};
    args.insert(args.end(), bad.begin(), bad.end());
    run = Run({a}, args);
    EXPECT_NE(run.status.exit_code, 0) << bad.back();
    EXPECT_NE(run.output.find(bad[0] == "--variants" ? "--variants" : "--fit-size"),
              std::string::npos)
        << run.output;
    EXPECT_FALSE(fs::exists(dir_ / "set" / "objects.json")) << bad.back();
  }
}

TEST_F(ObjectsImportTest, TheTestSeamCrashesTheWorkerOnPurpose) {
  const fs::path a = Input("a.obj", CubeObj()), b = Input("b.obj", CubeObj());
  const fs::path c = Input("c.obj", CubeObj());
  const ImportRun run = Run({a, b, c}, {"--no-cache", "--memory", "300M", "--test-fault",
                                        b.string() + "=segv", "--test-fault", c.string() + "=oom"});
  ASSERT_EQ(run.status.end, ChildStatus::End::kExited) << run.output;
  EXPECT_EQ(run.status.exit_code, 1);
  EXPECT_EQ(run.lines.at(b.string()), "FAIL the mesh reader crashed (SIGSEGV)");
  EXPECT_EQ(run.lines.at(c.string()), "FAIL exceeded 300 MiB of memory while reading the mesh");
  EXPECT_EQ(IndexedNames(), (std::set<std::string>{"a"}));
}

TEST_F(ObjectsImportTest, AKilledBatchKeepsWhatItFinishedAndARerunFinishesTheRest) {
  const fs::path a = Input("a.obj", CubeObj()), b = Input("b.obj", CubeObj());
  const fs::path c = Input("c.obj", CubeObj());
  const std::vector<std::string> common = {"--jobs", "1", "--cache", (dir_ / "cache").string()};
  // one worker: a imports, then b hangs; the parent is killed -9 while it waits on b
  std::vector<std::string> args = common;
  args.insert(args.end(), {"--test-fault", b.string() + "=hang"});
  std::vector<std::string> argv = Command({a, b, c}, args);
  std::vector<char*> cargv;
  for (std::string& s : argv) cargv.push_back(s.data());
  cargv.push_back(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  // wait until the index lists a
  const fs::path index = dir_ / "set" / "objects.json";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline &&
         Slurp(index).find("\"a\"") == std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // ... and b's worker is running (hung)
  const std::string request = "mechsearch-import-" + std::to_string(pid) + "-";
  auto workers_left = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string cmdline = Slurp(e.path() / "cmdline");
      n += cmdline.find(request) != std::string::npos;
    }
    return n;
  };
  while (std::chrono::steady_clock::now() < deadline && workers_left() == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GT(workers_left(), 0) << "b's worker never started";
  ::kill(pid, SIGKILL);
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  ASSERT_TRUE(WIFSIGNALED(wstatus)) << "the batch ended before it was killed";
  EXPECT_EQ(IndexedNames(), (std::set<std::string>{"a"}));
  // the worker that hung on b goes with its batch: no orphan is left sleeping
  const auto gone_by = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (workers_left() > 0 && std::chrono::steady_clock::now() < gone_by) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(workers_left(), 0);
  // the same command again, without the fault, finishes the rest; a comes from the cache
  const ImportRun rerun = Run({a, b, c}, common);
  ASSERT_EQ(rerun.status.end, ChildStatus::End::kExited) << rerun.output;
  EXPECT_EQ(rerun.status.exit_code, 0) << rerun.output;
  EXPECT_NE(rerun.lines.at(a.string()).find(", cached"), std::string::npos) << rerun.output;
  EXPECT_EQ(IndexedNames(), (std::set<std::string>{"a", "b", "c"}));
  // and the killed batch's temporary folder is gone
  const std::string killed = "mechsearch-import-" + std::to_string(pid) + "-";
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    EXPECT_FALSE(e.path().filename().string().starts_with(killed)) << e.path();
  }
}

// ---------------------------------------------------------------- the fuzz run

// text with the first occurrence of `from` replaced by `to` (unchanged when absent)
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// a float's bytes replaced at every occurrence of the first vertex's x in binary data
std::string PoisonFloat(std::string bytes, size_t offset, float value) {
  if (offset + 4 <= bytes.size()) std::memcpy(bytes.data() + offset, &value, 4);
  return bytes;
}

struct Seed {
  std::string name;   // file name stem and extension, e.g. "cube.ply"
  std::string bytes;  // the valid file
  // structured mutations: huge counts, NaN and inf vertices, indices out of range
  std::vector<std::string> hostile;
};

std::vector<Seed> Seeds() {
  const TriMesh cube = testing::Box(Eigen::Vector3d(0.05, 0.04, 0.03));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Seed> seeds;
  // OBJ
  const std::string obj = testing::ObjText(cube);
  seeds.push_back({"obj.obj",
                   obj,
                   {Replace(obj, "\nf ", "\nf 99999999 "), Replace(obj, "\nf ", "\nf -999 "),
                    Replace(obj, "\nv ", "\nv nan "), Replace(obj, "\nv ", "\nv inf "),
                    Replace(obj, "\nv ", "\nv 1e999 "), Replace(obj, "\nf ", "\nf 0 ")}});
  // STL, ASCII and binary
  const std::string stla = testing::AsciiStlText(cube);
  seeds.push_back(
      {"stla.stl",
       stla,
       {Replace(stla, "vertex ", "vertex nan "), Replace(stla, "vertex ", "vertex inf "),
        Replace(stla, "vertex ", "vertex -1e999 "), Replace(stla, "endloop", "")}});
  const std::string stlb = testing::BinaryStlBytes(cube);
  std::string huge_stl = stlb;
  const uint32_t huge = 0xFFFFFFFFu;
  std::memcpy(huge_stl.data() + 80, &huge, 4);
  seeds.push_back({"stlb.stl",
                   stlb,
                   {huge_stl, PoisonFloat(stlb, 84 + 12, nan), PoisonFloat(stlb, 84 + 12, inf),
                    PoisonFloat(stlb, 84 + 12, -inf)}});
  // PLY, ASCII and binary
  const std::string plya = testing::AsciiPlyText(cube);
  seeds.push_back(
      {"plya.ply",
       plya,
       {Replace(plya, "element vertex 8", "element vertex 4000000000"),
        Replace(plya, "element face 12", "element face 2147483647"),
        Replace(plya, "element vertex 8", "element vertex -5"), Replace(plya, "\n3 ", "\n3 99 "),
        Replace(plya, "\n3 ", "\n200 "), Replace(plya, "end_header\n", "end_header\nnan ")}});
  const std::string plyb = testing::BinaryPlyBytes(cube);
  const size_t body = plyb.find("end_header\n") + 11;
  seeds.push_back(
      {"plyb.ply",
       plyb,
       {Replace(plyb, "element vertex 8", "element vertex 4000000000"),
        Replace(plyb, "element face 12", "element face 2147483647"), PoisonFloat(plyb, body, nan),
        PoisonFloat(plyb, body, inf), PoisonFloat(plyb, body + 8 * 12 + 1, 1e30f)}});
  // OFF
  const std::string off = testing::OffText(cube);
  seeds.push_back({"off.off",
                   off,
                   {Replace(off, "OFF\n8 12", "OFF\n2000000000 12"),
                    Replace(off, "OFF\n8 12", "OFF\n8 2000000000"), Replace(off, "\n3 ", "\n3 -1 "),
                    Replace(off, "\n3 ", "\n3 77 "), Replace(off, "OFF\n", "OFF\nnan ")}});
  // glTF with an embedded buffer
  const std::string gltf = testing::GltfText(cube);
  seeds.push_back({"gltf.gltf",
                   gltf,
                   {Replace(gltf, "\"count\":8", "\"count\":4000000000"),
                    Replace(gltf, "\"count\":36", "\"count\":999999999"),
                    Replace(gltf, "\"byteLength\":", "\"byteLength\":9999999"),
                    Replace(gltf, "\"byteOffset\":", "\"byteOffset\":-"),
                    Replace(gltf, "\"componentType\":5126", "\"componentType\":1")}});
  return seeds;
}

// random damage, the same for the same generator state
std::string Mutate(const std::string& bytes, std::mt19937_64& rng) {
  std::string b = bytes;
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % std::max<size_t>(n, 1)); };
  switch (rng() % 3) {
    case 0:  // byte flips
      for (size_t k = 1 + pick(4); k > 0; --k) b[pick(b.size())] = static_cast<char>(rng());
      break;
    case 1:  // truncation
      b.resize(pick(b.size()));
      break;
    default:  // insertion
      b.insert(pick(b.size()), std::string(1 + pick(8), static_cast<char>(rng())));
      break;
  }
  return b;
}

TEST_F(ObjectsImportTest, FuzzedFilesOfEveryFormatNeverTakeTheBatchDown) {
  // 7 formats x (30 random mutations + the structured ones) = about 250 files
  constexpr int kRandomPerFormat = 30;
  std::mt19937_64 rng(20261216);
  std::vector<fs::path> files;
  for (const Seed& seed : Seeds()) {
    const fs::path name(seed.name);
    auto add = [&](const std::string& tag, const std::string& bytes) {
      files.push_back(Input(name.stem().string() + "_" + tag + name.extension().string(), bytes));
    };
    add("valid", seed.bytes);
    for (int i = 0; i < kRandomPerFormat; ++i)
      add("random" + std::to_string(i), Mutate(seed.bytes, rng));
    for (size_t i = 0; i < seed.hostile.size(); ++i)
      add("hostile" + std::to_string(i), seed.hostile[i]);
  }
  const ImportRun run =
      Run(files, {"--no-cache", "--jobs", "2", "--timeout", "1", "--memory", "1G"}, 300.0);
  // the parent ends by itself, with the batch's status, and names every file once
  ASSERT_EQ(run.status.end, ChildStatus::End::kExited) << run.output.substr(0, 4000);
  EXPECT_EQ(run.status.exit_code, 1);
  EXPECT_EQ(run.line_count, static_cast<int>(files.size()));
  std::set<std::string> imported;
  int failed = 0;
  std::map<std::string, int> outcomes;  // ok, refused, crashed, timed out, memory
  for (const fs::path& f : files) {
    auto it = run.lines.find(f.string());
    ASSERT_NE(it, run.lines.end()) << f << " got no ok or FAIL line";
    const std::string& line = it->second;
    if (line.starts_with("ok ")) {
      imported.insert(f.stem().string());
      ++outcomes["imported"];
      continue;
    }
    ++failed;
    ++outcomes[line.find(" crashed (") != std::string::npos ? "crashed"
               : line.starts_with("FAIL timed out")         ? "timed out"
               : line.starts_with("FAIL exceeded")          ? "out of memory"
                                                            : "refused"];
  }
  // what the fuzz run found, for the log
  std::string tally;
  for (const auto& [what, n] : outcomes) tally += " " + what + " " + std::to_string(n);
  std::printf("fuzz: %zu files:%s\n", files.size(), tally.c_str());
  // every valid seed imports; the mutations give both outcomes
  for (const Seed& seed : Seeds()) {
    EXPECT_TRUE(imported.count(fs::path(seed.name).stem().string() + "_valid")) << seed.name;
  }
  EXPECT_GT(failed, static_cast<int>(files.size()) / 4);
  EXPECT_GT(imported.size(), files.size() / 20);
  // the index lists exactly the files that imported, and each of them loads
  EXPECT_EQ(IndexedNames(), imported);
  EXPECT_NE(run.output.find("imported " + std::to_string(imported.size()) + " of " +
                            std::to_string(files.size()) + " files"),
            std::string::npos);
}

}  // namespace
}  // namespace mechsearch
