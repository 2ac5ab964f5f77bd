// The whole configuration: one JSON form of every group, partial files over the defaults,
// errors that name the key, and the planners and scenes reading the one tool configuration.
#include <gtest/gtest.h>

#include "../support/mujoco_test.h"
#include "mechsearch/base/io.h"
#include "mechsearch/policies/config.h"

namespace mechsearch {
namespace {

TEST(Config, TheDefaultsRoundTripThroughJsonExactly) {
  const nlohmann::json defaults = SimulationConfig{};
  // every group is there
  for (const char* path : {"/heap/bin", "/heap/camera", "/heap/physics", "/heap/tools",
                           "/trial/perception/segmentation", "/trial/perception/recognition",
                           "/trial/search", "/trial/planner", "/trial/execution"}) {
    EXPECT_TRUE(defaults.contains(nlohmann::json::json_pointer(path))) << path;
  }
  // text and back gives the same values, bit for bit
  const SimulationConfig back = ConfigFromJson(nlohmann::json::parse(defaults.dump()));
  EXPECT_EQ(nlohmann::json(back), defaults);
  EXPECT_EQ(back.heap.tools.finger_damping, ToolSpec{}.finger_damping);
  EXPECT_EQ(back.heap.camera.world_from_camera.matrix(),
            OverheadCamera().world_from_camera.matrix());
}

TEST(Config, APartialFileOverridesTheDefaultsAndNothingElse) {
  const auto dir = testing::TempDir("config_partial");
  WriteFileAtomic(dir / "c.json",
                  R"({"heap": {"tools": {"finger_damping": 100}, "physics": {"cone": "elliptic"}},
                                      "trial": {"perception": {"mode": "rgbd"}, "search": {"t_high": 0.5}}})");
  const SimulationConfig c = LoadConfig(dir / "c.json");
  EXPECT_EQ(c.heap.tools.finger_damping, 100.0);
  EXPECT_EQ(c.heap.physics.cone, "elliptic");
  EXPECT_EQ(c.trial.perception.mode, PerceptionMode::kRgbd);
  EXPECT_EQ(c.trial.search.t_high, 0.5);
  // the rest keeps its defaults
  SimulationConfig expected;
  expected.heap.tools.finger_damping = 100;
  expected.heap.physics.cone = "elliptic";
  expected.trial.perception.mode = PerceptionMode::kRgbd;
  expected.trial.search.t_high = 0.5;
  EXPECT_EQ(nlohmann::json(c), nlohmann::json(expected));
}

// the message LoadConfig gives for a file with this text
std::string LoadError(const std::string& name, const std::string& text) {
  const auto dir = testing::TempDir("config_errors");
  WriteFileAtomic(dir / name, text);
  try {
    LoadConfig(dir / name);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Config, BadFilesAreOneErrorNamingTheFileAndTheKey) {
  const std::string unknown =
      LoadError("unknown.json", R"({"heap": {"tools": {"finger_dampnig": 1}}})");
  EXPECT_NE(unknown.find("unknown.json"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("'heap.tools.finger_dampnig'"), std::string::npos) << unknown;
  const std::string type = LoadError("type.json", R"({"trial": {"planner": {"samples": "many"}}})");
  EXPECT_NE(type.find("'trial.planner.samples'"), std::string::npos) << type;
  EXPECT_NE(type.find("expected an integer"), std::string::npos) << type;
  const std::string mode =
      LoadError("mode.json", R"({"trial": {"perception": {"mode": "lidar"}}})");
  EXPECT_NE(mode.find("'trial.perception.mode'"), std::string::npos) << mode;
  EXPECT_NE(mode.find("oracle, rgbd"), std::string::npos) << mode;
  const std::string pose = LoadError(
      "pose.json",
      R"({"heap": {"camera": {"world_from_camera": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}}})");
  EXPECT_NE(pose.find("'heap.camera.world_from_camera'"), std::string::npos) << pose;
  EXPECT_NE(LoadError("broken.json", "{\"heap\": ").find("not valid JSON"), std::string::npos);
  // values no simulation can run with: named, with what they must be
  const std::string step = LoadError("step.json", R"({"heap": {"physics": {"timestep": -0.004}}})");
  EXPECT_NE(step.find("'heap.physics.timestep': must lie in"), std::string::npos) << step;
  const std::string cone = LoadError("cone.json", R"({"heap": {"physics": {"cone": "round"}}})");
  EXPECT_NE(cone.find("'heap.physics.cone': must be one of \"pyramidal\", \"elliptic\""),
            std::string::npos)
      << cone;
  const std::string many = LoadError("many.json", R"({"heap": {"num_objects": 61}})");
  EXPECT_NE(many.find("'heap.num_objects'"), std::string::npos) << many;
  const std::string cup = LoadError("cup.json", R"({"heap": {"tools": {"cup_radius": 0}}})");
  EXPECT_NE(cup.find("'heap.tools.cup_radius': must be > 0, got 0"), std::string::npos) << cup;
  const std::string thresh =
      LoadError("thresh.json", R"({"trial": {"search": {"t_thresh": 1.5}}})");
  EXPECT_NE(thresh.find("'trial.search.t_thresh'"), std::string::npos) << thresh;
  EXPECT_THROW(LoadConfig(testing::TempDir("config_missing") / "none.json"), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch
