// physics-sweep: the settings it names are applied, the same heaps for each, figures in the
// JSON and the table; a size is drawn from the heap's seed.
#include <set>

#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/evaluation/physics_sweep.h"

namespace mechsearch {
namespace {

class PhysicsSweepTest : public testing::MujocoTest {};

TEST_F(PhysicsSweepTest, TheChosenSettingsRunOnTheSameHeaps) {
  PhysicsSweepConfig config;
  config.sizes = {5};
  config.heaps = 2;
  config.seed = 11;
  config.only = "timestep";  // timestep 2 ms and timestep 8 ms
  std::vector<std::string> seen;
  const PhysicsSweepResult r =
      RunPhysicsSweep(testing::SmallObjectSet(), HeapConfig{}, config,
                      [&](const PhysicsSettingFigures& f) { seen.push_back(f.setting); });
  ASSERT_EQ(r.settings.size(), 2u);
  EXPECT_EQ(seen, (std::vector<std::string>{"timestep 2 ms", "timestep 8 ms"}));
  for (const PhysicsSettingFigures& f : r.settings) {
    EXPECT_EQ(f.failed_heaps, 0) << f.setting;
    EXPECT_GT(f.median_steps, 0) << f.setting;
    EXPECT_GT(f.heaps_per_s, 0) << f.setting;
    EXPECT_GE(f.max_penetration_mm, f.median_penetration_mm) << f.setting;
    EXPECT_EQ(PhysicsSweepRow(f).rfind(f.setting, 0), 0u) << PhysicsSweepRow(f);
  }
  // a 4x longer step settles the same heaps in fewer steps
  EXPECT_GT(r.settings[0].median_steps, r.settings[1].median_steps);
  const nlohmann::json j = PhysicsSweepJson(r);
  EXPECT_EQ(j.at("num_objects"), 5);
  EXPECT_EQ(j.at("heaps"), 2);
  ASSERT_EQ(j.at("settings").size(), 2u);
  EXPECT_EQ(j.at("settings")[1].at("setting"), "timestep 8 ms");
  EXPECT_EQ(j.at("settings")[1].at("median_steps").get<double>(), r.settings[1].median_steps);
  // a filter that names nothing runs nothing
  config.only = "no such setting";
  EXPECT_TRUE(RunPhysicsSweep(testing::SmallObjectSet(), HeapConfig{}, config).settings.empty());
}

TEST(PhysicsSweepSettings, DefaultsFirstAndEveryNameOnce) {
  const std::vector<PhysicsSetting> settings = PhysicsSweepSettings();
  ASSERT_FALSE(settings.empty());
  EXPECT_EQ(settings[0].name, "defaults");
  std::set<std::string> names;
  for (const PhysicsSetting& s : settings) EXPECT_TRUE(names.insert(s.name).second) << s.name;
  // the defaults change nothing; every other setting changes the configuration
  HeapConfig c;
  settings[0].apply(c);
  EXPECT_EQ(nlohmann::json(c), nlohmann::json(HeapConfig{}));
  for (size_t k = 1; k < settings.size(); ++k) {
    HeapConfig changed;
    settings[k].apply(changed);
    EXPECT_NE(nlohmann::json(changed), nlohmann::json(HeapConfig{})) << settings[k].name;
  }
}

TEST(DrawHeapSize, OneSizeIsItselfAndSeveralAreDrawnFromTheSeed) {
  EXPECT_EQ(DrawHeapSize({7}, 123), 7);
  const std::vector<int> sizes = {10, 15, 20};
  std::set<int> drawn;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    const int n = DrawHeapSize(sizes, seed);
    EXPECT_EQ(n, DrawHeapSize(sizes, seed));
    drawn.insert(n);
  }
  EXPECT_EQ(drawn, (std::set<int>{10, 15, 20}));
  EXPECT_THROW(DrawHeapSize({}, 1), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
