// robot.safety and robot.remote against their hard bounds (issue 19, defects 9 and 10): values
// beyond a Panda's limits, timeouts beyond 600 s and endpoints with impossible ports are one
// error naming the key and the file; tighter values are taken.

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "experiments/config/robot_config.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {
namespace {

RobotSettings read(const std::string& yaml) {
  YamlReader root = YamlReader::load_text(yaml, "run.yaml");
  RobotSettings settings;
  read_robot_section(root.section("robot"), settings);
  root.finish();
  return settings;
}

TEST(RobotLimits, ValuesBeyondThePandasAreRefusedNamingTheKey) {
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"robot:\n  safety:\n    max_grip_force: 1e9\n", "robot.safety.max_grip_force"},
           {"robot:\n  safety:\n    max_grip_force: 140\n", "robot.safety.max_grip_force"},
           {"robot:\n  safety:\n    max_linear_speed: 1e9\n", "robot.safety.max_linear_speed"},
           {"robot:\n  safety:\n    max_angular_speed: 3\n", "robot.safety.max_angular_speed"},
           {"robot:\n  safety:\n    max_angular_speed: -1\n", "robot.safety.max_angular_speed"},
           {"robot:\n  safety:\n    workspace_min: [-1e9, -1e9, -1e9]\n",
            "robot.safety.workspace_min"},
           {"robot:\n  safety:\n    workspace_max: [1e9, 1e9, 1e9]\n",
            "robot.safety.workspace_max"},
           {"robot:\n  safety:\n    workspace_max: [-0.5, 0.45, 0.7]\n",
            "robot.safety.workspace_max"},
           {"robot:\n  remote:\n    timeout: 1e12\n", "robot.remote.timeout"},
           {"robot:\n  remote:\n    motion_timeout: 601\n", "robot.remote.motion_timeout"},
           {"robot:\n  remote:\n    motion_timeout: 0\n", "robot.remote.motion_timeout"},
           {"robot:\n  remote:\n    endpoint: tcp://127.0.0.1:99999\n", "robot.remote.endpoint"},
           {"robot:\n  remote:\n    endpoint: tcp://robot\n", "robot.remote.endpoint"}}) {
    try {
      read(yaml);
      ADD_FAILURE() << yaml << " was accepted";
    } catch (const core::InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find("run.yaml: " + key + " "), 0u) << yaml << "\n" << what;
    }
  }
}

TEST(RobotLimits, TighterValuesAreTaken) {
  const RobotSettings s = read(
      "robot:\n  safety:\n    max_grip_force: 40\n    max_linear_speed: 1.7\n    "
      "max_angular_speed: 0.5\n"
      "    workspace_min: [-1.5, -1, 0]\n    workspace_max: [1, 1, 1.5]\n"
      "  remote:\n    endpoint: tcp://10.0.0.2:65535\n    timeout: 600\n    motion_timeout: 120\n");
  EXPECT_EQ(s.safety.max_grip_force, 40.0);
  EXPECT_EQ(s.safety.max_linear_speed, 1.7);
  EXPECT_EQ(s.remote.safety.max_angular_speed, 0.5);
  EXPECT_EQ(s.remote.timeout, 600.0);
  EXPECT_EQ(s.remote.endpoint, "tcp://10.0.0.2:65535");
  const RobotSettings defaults = read("");
  EXPECT_FALSE(robot::check_safety_limits(defaults.safety).has_value());
}

// A number in a message reads as written: 1e-12 is not "0.000000".
TEST(RobotLimits, MessagesPrintNumbersAsWritten) {
  try {
    read("robot:\n  remote:\n    timeout: 1e12\n");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("got 1e+12"), std::string::npos) << e.what();
  }
  try {
    read("robot:\n  safety:\n    max_grip_force: -1e-12\n");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("got -1e-12"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace posetriage::experiments::config
