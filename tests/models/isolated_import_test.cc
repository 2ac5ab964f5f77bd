#include "mechsearch/models/isolated_import.h"

#include "mechsearch/models/import_batch.h"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../support/mesh_files.h"
#include "../support/scratch_dir.h"
#include "../support/test_meshes.h"

#include "mechsearch/models/object_set.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

class IsolatedImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::FreshScratchDir("isolated_import");
    cube_ = dir_ / "cube.obj";
    testing::WriteObj(cube_, testing::Box(Eigen::Vector3d(0.05, 0.04, 0.03)));
    isolation_.worker = MECHSEARCH_IMPORT_WORKER;
    isolation_.timeout_s = 20.0;
    isolation_.memory_bytes = 2ull << 30;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // imports file into dir_/set under isolation_ with the given fault
  ImportReport Import(const fs::path& file, const std::string& fault = "") {
    ImportIsolation iso = isolation_;
    iso.fault = fault;
    return ImportMeshIsolated(file, ImportOptions{}, iso, dir_ / "set", summary_);
  }

  fs::path dir_, cube_;
  ImportIsolation isolation_;
  ObjectSummary summary_;
};

TEST_F(IsolatedImportTest, GivesTheSameObjectAsAnImportInProcess) {
  const ImportReport r = Import(cube_);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file, cube_.string());
  ImportReport direct;
  const ObjectModel expected = ImportMesh(cube_, ImportOptions{}, direct);
  ASSERT_TRUE(direct.ok);
  // the worker saved the object into the set folder, and its summary came back
  const ObjectModel saved = LoadObjectFile(dir_ / "set" / "objects" / "cube.msgpack");
  EXPECT_EQ(saved.hulls.size(), expected.hulls.size());
  EXPECT_NEAR(saved.mass, expected.mass, 1e-6 * expected.mass);
  EXPECT_EQ(summary_.name, "cube");
  EXPECT_EQ(summary_.hull_count, r.hull_count);
  EXPECT_NEAR(summary_.mass, r.mass, 1e-12);
  EXPECT_NEAR(summary_.longest_side, 0.05, 1e-6);
}

TEST_F(IsolatedImportTest, PassesTheImportersOwnReasonThrough) {
  testing::WriteText(dir_ / "flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const ImportReport r = Import(dir_ / "flat.obj");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("flat"), std::string::npos) << r.error;
  const ImportReport missing = Import(dir_ / "missing.obj");
  EXPECT_FALSE(missing.ok);
  EXPECT_EQ(missing.error, "file not found") << missing.error;
}

TEST_F(IsolatedImportTest, ACrashingReaderFailsThatFileWithTheSignal) {
  for (const auto& [fault, signal] : {std::pair{"segv", "SIGSEGV"}, {"abort", "SIGABRT"}}) {
    const ImportReport r = Import(cube_, fault);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.error, std::string("the mesh reader crashed (") + signal + ")");
  }
  EXPECT_FALSE(fs::exists(dir_ / "set" / "objects" / "cube.msgpack"));
  // and the next file imports as if nothing happened
  EXPECT_TRUE(Import(cube_).ok);
}

TEST_F(IsolatedImportTest, AHangingReaderIsKilledAtTheTimeLimit) {
  isolation_.timeout_s = 0.5;
  const ImportReport r = Import(cube_, "hang");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "timed out after 0.5 s while reading the mesh");
  EXPECT_GE(r.seconds, 0.5);
  EXPECT_LT(r.seconds, 10.0);
}

TEST_F(IsolatedImportTest, AMemoryBlowUpStopsAtTheLimit) {
  isolation_.memory_bytes = 256ull << 20;
  const ImportReport r = Import(cube_, "oom");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "exceeded 256 MiB of memory while reading the mesh");
}

TEST_F(IsolatedImportTest, AMissingWorkerIsNamed) {
  isolation_.worker = dir_ / "no-such-worker";
  const ImportReport r = Import(cube_);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("could not start"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("no-such-worker"), std::string::npos) << r.error;
}

TEST_F(IsolatedImportTest, TheWorkerRefusesABadRequest) {
  testing::WriteText(dir_ / "request.json", "{\"file\": 3}");
  std::string worker = MECHSEARCH_IMPORT_WORKER, request = (dir_ / "request.json").string();
  char* argv[] = {worker.data(), request.data()};
  EXPECT_EQ(RunImportWorker(2, argv), 2);
  EXPECT_EQ(RunImportWorker(1, argv), 2);
}

TEST_F(IsolatedImportTest, FoldersOfKilledProcessesAreRemovedAndLiveOnesKept) {
  // a process that has ended, and this one
  const pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  ::waitpid(gone, nullptr, 0);
  const fs::path tmp = fs::temp_directory_path();
  const fs::path stale = tmp / ("mechsearch-import-" + std::to_string(gone) + "-abcdef");
  const fs::path live = tmp / ("mechsearch-import-" + std::to_string(::getpid()) + "-abcdef");
  fs::create_directories(stale);
  fs::create_directories(live);
  testing::WriteText(stale / "request.json", "{}");
  EXPECT_GE(RemoveStaleImportFolders(), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  fs::remove_all(live);
}

TEST_F(IsolatedImportTest, ABatchImportsTheGoodFilesCountsTheBadAndKeepsOneIndex) {
  // a good cube at two sizes, and a file that is not a mesh
  const fs::path junk = dir_ / "junk.obj";
  testing::WriteText(junk, "this is not a mesh\n");
  ImportBatchConfig batch;
  batch.jobs = {{cube_, 0.05, "_v0"}, {cube_, 0.1, "_v1"}, {junk, 0.0, ""}};
  batch.isolation = isolation_;
  batch.out = dir_ / "set";
  batch.workers = 2;
  int reports = 0, failures = 0;
  batch.on_report = [&](const ImportJob&, const ImportReport& r) {
    ++reports;
    failures += !r.ok;
  };
  const ImportBatchResult r = RunImportBatch(batch);
  EXPECT_EQ(r.imported, 2);
  EXPECT_EQ(r.failed, 1);
  EXPECT_TRUE(r.stopped.empty());
  EXPECT_EQ(reports, 3);
  EXPECT_EQ(failures, 1);
  // the index lists both variants, each at its size
  const ObjectSet set = ObjectSet::Open(dir_ / "set");
  ASSERT_EQ(set.size(), 2u);
  for (const ObjectSummary& s : set.summaries()) {
    EXPECT_NEAR(s.longest_side, s.name == "cube_v0" ? 0.05 : 0.1, 1e-6) << s.name;
  }
  // the same batch again replaces them: still two objects
  EXPECT_EQ(RunImportBatch(batch).imported, 2);
  EXPECT_EQ(ObjectSet::Open(dir_ / "set").size(), 2u);
}

}  // namespace
}  // namespace mechsearch
