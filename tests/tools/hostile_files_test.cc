// Files mechsearch reads back, damaged or hostile: each gets one error naming the file and
// what is wrong, and nothing is read outside its folder or allocated from an unchecked count.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/mujoco_test.h"

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/dataset/dataset.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/report/report.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// the message of what f throws, or "(no error)"
template <class F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// whether an error message contains the text
::testing::AssertionResult Mentions(const std::string& message, const std::string& text) {
  if (message.find(text) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "the error '" << message << "' does not mention '" << text << "'";
}

json ReadJsonFile(const fs::path& p) { return ParseJson(ReadFile(p)); }
void WriteJsonFile(const fs::path& p, const json& j) { WriteFileAtomic(p, j.dump() + "\n"); }

// ---------------------------------------------------------------- run folders

class HostileRunTest : public testing::MujocoTest {
 protected:
  // one finished trial: largest-first on one heap of 4 objects
  static const fs::path& Run() {
    static const fs::path dir = [] {
      BenchConfig c;
      c.policies = {"largest-first"};
      c.sizes = {4};
      c.heaps = 1;
      c.seed = 5;
      const fs::path d = testing::TempDir("hostile_run");
      RunBench(testing::SmallObjectSet(), c, d, false);
      return d;
    }();
    return dir;
  }
  // a copy of the run to damage
  fs::path Copy(const std::string& name) {
    const fs::path d = testing::TempDir("hostile_" + name);
    fs::remove_all(d);
    fs::copy(Run(), d, fs::copy_options::recursive);
    return d;
  }
  static std::string FirstLine(const fs::path& trials) {
    std::ifstream in(trials);
    std::string line;
    std::getline(in, line);
    return line;
  }
};

TEST_F(HostileRunTest, ARepeatedTrialLineIsNamedNotCountedTwice) {
  const fs::path d = Copy("repeated");
  const std::string line = FirstLine(d / "trials.jsonl");
  std::ofstream(d / "trials.jsonl", std::ios::app) << line << "\n";
  EXPECT_TRUE(Mentions(ErrorOf([&] { ReadTrials(d / "trials.jsonl"); }), "trials.jsonl:2"));
  EXPECT_TRUE(Mentions(ErrorOf([&] { ReadTrials(d / "trials.jsonl"); }), "already on line 1"));
  EXPECT_TRUE(Mentions(ErrorOf([&] { SummarizeStudy(d); }), "already on line 1"));
}

TEST_F(HostileRunTest, TrialFieldsMustBeWholeNumbersThatFit) {
  for (const json& bad : {json(1.7), json(4294967297ll), json(-1), json("0")}) {
    const fs::path d = Copy("heap_index");
    json t = ParseJson(FirstLine(d / "trials.jsonl"));
    t["heap_index"] = bad;
    WriteFileAtomic(d / "trials.jsonl", t.dump() + "\n");
    EXPECT_TRUE(Mentions(ErrorOf([&] { ReadTrials(d / "trials.jsonl"); }), "heap_index")) << bad;
    EXPECT_TRUE(Mentions(ErrorOf([&] { ReadTrials(d / "trials.jsonl"); }), "trials.jsonl:1"))
        << bad;
  }
}

TEST_F(HostileRunTest, ADamagedMiddleLineSaysHowToRecover) {
  const fs::path d = Copy("middle");
  const std::string line = FirstLine(d / "trials.jsonl");
  WriteFileAtomic(d / "trials.jsonl", line.substr(0, line.size() / 2) + "\n" + line + "\n");
  EXPECT_TRUE(
      Mentions(ErrorOf([&] { ReadTrials(d / "trials.jsonl"); }), "--resume runs that trial again"));
  // a torn last line (no newline) is a killed writer's, and is dropped
  WriteFileAtomic(d / "trials.jsonl", line + "\n" + line.substr(0, 10));
  int torn = 0;
  EXPECT_EQ(ReadTrials(d / "trials.jsonl", &torn).size(), 1u);
  EXPECT_EQ(torn, 1);
}

TEST_F(HostileRunTest, AManifestThatTheReportWouldDivideOrIndexByIsRefused) {
  const std::vector<std::pair<std::string, std::function<void(json&)>>> cases = {
      {"shard count", [](json& m) { m["shard"]["count"] = 0; }},
      {"no heap sizes", [](json& m) { m["sizes"] = json::array(); }},
      {"heap size 300000000", [](json& m) { m["sizes"] = {300000000}; }},
      {"no policies", [](json& m) { m["policies"] = json::array(); }},
      {"t_thresh", [](json& m) { m["config"]["trial"]["search"].erase("t_thresh"); }},
  };
  for (const auto& [what, damage] : cases) {
    const fs::path d = Copy("manifest");
    json m = ReadJsonFile(d / "run.json");
    damage(m);
    WriteJsonFile(d / "run.json", m);
    const std::string error = ErrorOf([&] { SummarizeStudy(d); });
    EXPECT_NE(error.find("run.json"), std::string::npos) << what << ": " << error;
    EXPECT_NE(error.find(what), std::string::npos) << what << ": " << error;
  }
  // deep nesting is one error, not a stack overflow
  const fs::path d = Copy("deep");
  WriteFileAtomic(d / "run.json", std::string(100000, '['));
  EXPECT_TRUE(Mentions(ErrorOf([&] { SummarizeStudy(d); }), "nesting deeper than 64 levels"));
}

// ---------------------------------------------------------------- object sets

class HostileObjectSetTest : public testing::MujocoTest {
 protected:
  // a copy of the small set, and the JSON form of its first object
  void SetUp() override {
    testing::MujocoTest::SetUp();
    dir_ = testing::TempDir("hostile_set");
    fs::remove_all(dir_);
    fs::copy(testing::SmallObjectSet().dir(), dir_, fs::copy_options::recursive);
    name_ = testing::SmallObjectSet().summaries()[0].name;
    object_ = ParseMsgpack(ReadFile(File()));
  }
  fs::path File() const { return dir_ / "objects" / (name_ + ".msgpack"); }
  // the first object's file with one change, loaded
  std::string LoadWith(const std::function<void(json&)>& change) {
    json j = object_;
    change(j);
    const std::vector<std::uint8_t> bytes = json::to_msgpack(j);
    WriteFileAtomic(File(), std::string(bytes.begin(), bytes.end()));
    return ErrorOf([&] { LoadObjectFile(File()); });
  }
  fs::path dir_;
  std::string name_;
  json object_;
};

TEST_F(HostileObjectSetTest, AnObjectFileMustHoldAPlausibleSolid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::string, std::function<void(json&)>>> cases = {
      {"NaN or infinite", [&](json& j) { j["hulls"][0][0] = nan; }},
      {"NaN or infinite", [&](json& j) { j["visual_vertices"][1] = inf; }},
      {"fewer than 4 points", [](json& j) { j["hulls"][0] = {0, 0, 0, 1, 0, 0, 0, 1, 0}; }},
      {"mass", [&](json& j) { j["mass"] = inf; }},
      {"mass", [](json& j) { j["mass"] = 1e300; }},
      {"inertia", [&](json& j) { j["inertia"][0] = nan; }},
      {"plain file name", [](json& j) { j["name"] = "../elsewhere"; }},
      {"face index", [](json& j) { j["visual_faces"][0] = 4294967301ll; }},
      {"hulls is not a list",
       [](json& j) {
         j["hulls"] = {{"a", 1}};
       }},
  };
  for (const auto& [what, change] : cases) {
    const std::string error = LoadWith(change);
    EXPECT_NE(error.find(File().string()), std::string::npos) << what << ": " << error;
    EXPECT_NE(error.find(what), std::string::npos) << what << ": " << error;
  }
  EXPECT_EQ(LoadWith([](json&) {}), "(no error)");
}

TEST_F(HostileObjectSetTest, AnIndexMayNameOnlyFilesInsideTheSet) {
  const json index = ReadJsonFile(dir_ / "objects.json");
  const std::vector<std::pair<std::string, std::function<void(json&)>>> cases = {
      {"plain file name", [](json& j) { j["objects"][0]["name"] = "../../etc/passwd"; }},
      {"plain file name", [](json& j) { j["objects"][0]["name"] = "/tmp/x"; }},
      {"listed twice", [](json& j) { j["objects"].push_back(j["objects"][0]); }},
      {"format", [](json& j) { j["format"] = 2; }},
  };
  for (const auto& [what, change] : cases) {
    json j = index;
    change(j);
    WriteJsonFile(dir_ / "objects.json", j);
    const std::string error = ErrorOf([&] { ObjectSet::Open(dir_); });
    EXPECT_NE(error.find("objects.json"), std::string::npos) << what << ": " << error;
    EXPECT_NE(error.find(what), std::string::npos) << what << ": " << error;
  }
}

TEST_F(HostileObjectSetTest, AStudyStopsAtABrokenObjectNamingIt) {
  json j = object_;
  j["hulls"][0] = {0, 0, 0};
  const std::vector<std::uint8_t> bytes = json::to_msgpack(j);
  WriteFileAtomic(File(), std::string(bytes.begin(), bytes.end()));
  BenchConfig c;
  c.policies = {"largest-first"};
  c.sizes = {4};
  c.heaps = 1;
  const fs::path out = testing::TempDir("hostile_set_run");
  fs::remove_all(out);
  EXPECT_TRUE(
      Mentions(ErrorOf([&] { RunBench(ObjectSet::Open(dir_), c, out, false); }), File().string()));
  EXPECT_FALSE(fs::exists(out / "trials.jsonl"));
}

// ---------------------------------------------------------------- configuration files

TEST(HostileConfig, ValuesThatWouldHangCrashOrWrapAreRefusedByKey) {
  const std::vector<std::pair<std::string, json>> cases = {
      {"trial.planner.jaw.sweep_step", {{"trial", {{"planner", {{"jaw", {{"sweep_step", 0}}}}}}}}},
      {"trial.planner.jaw.palm_step_across",
       {{"trial", {{"planner", {{"jaw", {{"palm_step_across", -1}}}}}}}}},
      {"trial.planner.jaw.top_samples",
       {{"trial", {{"planner", {{"jaw", {{"top_samples", 0}}}}}}}}},
      {"trial.planner.jaw.normal_blur",
       {{"trial", {{"planner", {{"jaw", {{"normal_blur", 6}}}}}}}}},
      {"heap.camera.width", {{"heap", {{"camera", {{"width", 30000}}}}}}},
      {"heap.physics.iterations", {{"heap", {{"physics", {{"iterations", 4294967297ll}}}}}}},
      {"heap.physics.nconmax", {{"heap", {{"physics", {{"nconmax", 1000000000}}}}}}},
  };
  for (const auto& [key, overrides] : cases) {
    const std::string error = ErrorOf([&] { ConfigFromJson(overrides); });
    EXPECT_NE(error.find("'" + key + "'"), std::string::npos) << key << ": " << error;
  }
}

// ---------------------------------------------------------------- dataset folders

TEST(HostileDataset, CountsAndFileNamesAreCheckedBeforeUse) {
  const fs::path d = testing::TempDir("hostile_dataset");
  fs::remove_all(d);
  fs::create_directories(d / "scenes" / "000000");
  const json info = {
      {"format_version", kDatasetFormatVersion},
      {"heaps", 1},
      {"views", 1},
      {"test_every", 0},
      {"seed", 0},
      {"camera", {{"focal_min", 500}, {"focal_max", 600}, {"width", 64}, {"height", 48}}}};
  // a claimed count far beyond the limits
  for (const auto& [key, value] : {std::pair{"views", 2000000000}, {"heaps", -1}}) {
    json bad = info;
    bad[key] = value;
    WriteJsonFile(d / "dataset.json", bad);
    const VerifyReport r = VerifyDataset(d);
    ASSERT_FALSE(r.problems.empty()) << key;
    EXPECT_NE(r.problems[0].find("dataset.json"), std::string::npos) << r.problems[0];
    EXPECT_NE(r.problems[0].find(std::string(key) + " must lie in"), std::string::npos)
        << r.problems[0];
  }
  // a completion record naming a file outside the scene is not a completion record
  WriteJsonFile(d / "dataset.json", info);
  WriteJsonFile(d / "scenes" / "000000" / "complete.json",
                {{"format_version", kDatasetFormatVersion},
                 {"scene_id", 0},
                 {"images", 1},
                 {"files", {{"../../../escape", {{"bytes", 1}, {"fnv1a64", "0"}}}}}});
  const VerifyReport r = VerifyDataset(d);
  std::string all;
  for (const std::string& p : r.problems) all += p + "\n";
  EXPECT_NE(all.find("scenes/000000: incomplete or missing"), std::string::npos) << all;
}

TEST(HostileImage, APngIsCheckedFromItsHeaderBeforeItIsDecoded) {
  const fs::path dir = testing::TempDir("hostile_png");
  // a real image reads back with its size
  WritePng(dir / "ok.png", cv::Mat(3, 5, CV_8UC1, cv::Scalar(7)));
  EXPECT_EQ(CheckPngHeader(dir / "ok.png"), cv::Size(5, 3));
  EXPECT_EQ(ReadPng(dir / "ok.png").cols, 5);
  // the same file claiming 100000 x 100000 pixels: refused, naming it and the size
  std::string bytes = ReadFile(dir / "ok.png");
  for (int at : {16, 20}) {
    bytes[static_cast<size_t>(at)] = 0x00;
    bytes[static_cast<size_t>(at) + 1] = 0x01;
    bytes[static_cast<size_t>(at) + 2] = static_cast<char>(0x86);
    bytes[static_cast<size_t>(at) + 3] = static_cast<char>(0xa0);
  }
  WriteFileAtomic(dir / "huge.png", bytes);
  const std::string huge = ErrorOf([&] { ReadPng(dir / "huge.png"); });
  EXPECT_TRUE(Mentions(huge, (dir / "huge.png").string()));
  EXPECT_TRUE(Mentions(huge, "100000 x 100000 pixels is refused"));
  // not a PNG at all, and a PNG cut inside its header
  WriteFileAtomic(dir / "text.png", "hello, this is not an image at all");
  EXPECT_TRUE(Mentions(ErrorOf([&] { ReadPng(dir / "text.png"); }), "not a PNG file"));
  WriteFileAtomic(dir / "cut.png", bytes.substr(0, 20));
  EXPECT_TRUE(Mentions(ErrorOf([&] { ReadPng(dir / "cut.png"); }), "not a PNG file"));
}

TEST(ContainedRelativePath, AllowsOnlyPathsThatStayInside) {
  for (const char* ok : {"a.png", "rgb/000001.png", "a/b/c"})
    EXPECT_TRUE(IsContainedRelativePath(ok));
  for (const char* bad : {"", "/etc/passwd", "../x", "a/../../x", "a//b", "./a", "a/.", "a\\b"})
    EXPECT_FALSE(IsContainedRelativePath(bad)) << bad;
}

}  // namespace
}  // namespace mechsearch
