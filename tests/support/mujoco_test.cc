#include "mujoco_test.h"

#include <unistd.h>

#include <cstdlib>

#include "mechsearch/models/procedural.h"

namespace mechsearch::testing {
namespace {

void RecordWarning(const char* msg) { WarningLog::Get().Add(msg); }

// never destroyed, so the exit handler that removes it can still read it
const std::filesystem::path& TempRoot() {
  static const std::filesystem::path* root = [] {
    auto* p = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                        ("mechsearch-test-" + std::to_string(::getpid())));
    std::filesystem::create_directories(*p);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(TempRoot(), ec);
    });
    return p;
  }();
  return *root;
}

}  // namespace

WarningLog& WarningLog::Get() {
  static WarningLog log;
  return log;
}

void WarningLog::Add(const char* msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  messages_.emplace_back(msg);
}

std::vector<std::string> WarningLog::Take() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(messages_, {});
}

void MujocoTest::SetUp() {
  mju_user_warning = RecordWarning;
  WarningLog::Get().Take();
}

void MujocoTest::TearDown() {
  for (const std::string& w : WarningLog::Get().Take()) ADD_FAILURE() << "MuJoCo warning: " << w;
}

const ObjectSet& SmallObjectSet() {
  static const ObjectSet set = [] {
    std::filesystem::path dir = TempDir("objects");
    GenerateObjectSet(dir, 130, 0, 2);
    return ObjectSet::Open(dir);
  }();
  return set;
}

std::filesystem::path TempDir(const std::string& name) {
  std::filesystem::path p = TempRoot() / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace mechsearch::testing
