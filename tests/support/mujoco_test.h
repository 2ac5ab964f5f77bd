// Test support: a fixture that fails any test during which MuJoCo raised a warning, and a
// small object set shared by the suites.
#pragma once

#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "mechsearch/models/object_set.h"

namespace mechsearch::testing {

// collects MuJoCo's warnings (mju_user_warning) for the running test
class WarningLog {
 public:
  static WarningLog& Get();
  void Add(const char* msg);
  std::vector<std::string> Take();

 private:
  std::mutex mutex_;
  std::vector<std::string> messages_;
};

// derive from this: TearDown fails the test if MuJoCo warned
class MujocoTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
};

// a 130-object procedural set (ten of each family) generated once per test binary
const ObjectSet& SmallObjectSet();

// a fresh empty temporary folder, removed when the test binary exits
std::filesystem::path TempDir(const std::string& name);

}  // namespace mechsearch::testing
