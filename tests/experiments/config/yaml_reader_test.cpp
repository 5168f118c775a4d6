#include "experiments/config/yaml_reader.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/robot_config.hpp"

namespace posetriage::experiments::config {
namespace {

// Inputs the config fuzzer found: yaml-cpp's own exceptions escaped the readers and ended the
// program. Each is now one InputError naming the file.
TEST(YamlReader, KeysThatAreNotNamesAreBadInput) {
  const char* complex_key =
      "robot:\n  safety:\n    max_grip_force: 40\n? remote:\n    endpoint: x\n    5476]\n";
  for (const char* yaml : {complex_key, "? [a, b]\n: 1\n", "icp:\n  ? {x: 1}\n  : 2\n"}) {
    try {
      YamlReader root = YamlReader::load_text(yaml, "fuzzed.yaml");
      RenderConfig render;
      read_render_sections(root, render);
      RobotSettings robot;
      read_robot_section(root.section("robot"), robot);
      root.section("icp").finish();
      root.finish();
      ADD_FAILURE() << yaml;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("fuzzed.yaml"), std::string::npos) << e.what();
    }
  }
}

TEST(ObjectCatalog, MalformedShapesAreBadInput) {
  for (const char* yaml :
       {"builtin:\n  - {name: b, shape: box, Size: [0.06, 0.15, 0.21], mass: 0.4}\n",
        "builtin: 5\n", "builtin:\n  - 7\n",
        "builtin:\n  - {name: b, shape: box, size: {a: 1}, mass: 0.4}\n",
        "builtin:\n  - {? [x]: 1, name: b, shape: box, size: [1, 1, 1], mass: 1}\n",
        "mesh:\n  - [1, 2]\n"}) {
    try {
      parse_catalog(yaml, "cat.yaml", "/nonexistent");
      ADD_FAILURE() << yaml;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cat.yaml"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace posetriage::experiments::config
