#include "experiments/config/bo_icp_config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {
namespace {

core::mitigation::BoIcpConfig read_text(const std::string& yaml) {
  YamlReader root = YamlReader::load_text(yaml, "mitigation.yaml");
  YamlReader section = root.section("bo_icp");
  return read_bo_icp_config(section);
}

// The message of the error `yaml` raises ("" if none).
std::string error_of(const std::string& yaml) {
  try {
    read_text(yaml);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(BoIcpConfig, ShippedFileEqualsTheBuiltInDefaults) {
  const auto shipped =
      load_bo_icp_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/mitigation.yaml");
  EXPECT_EQ(to_yaml(shipped), to_yaml(core::mitigation::BoIcpConfig{}));
}

TEST(BoIcpConfig, ValuesAreRead) {
  const auto c = read_text(
      "bo_icp:\n  rotation_samples: 7\n  yaw_range: 1.5\n  target_score: 0.3\n  seed: 42\n");
  EXPECT_EQ(c.rotation_samples, 7);
  EXPECT_DOUBLE_EQ(c.yaw_range, 1.5);
  EXPECT_DOUBLE_EQ(c.target_score, 0.3);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.rotation_iterations, core::mitigation::BoIcpConfig{}.rotation_iterations);
}

TEST(BoIcpConfig, MisspelledKeyIsAnErrorNamingIt) {
  const std::string message = error_of("bo_icp:\n  rotation_sampels: 7\n");
  EXPECT_NE(message.find("mitigation.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("bo_icp.rotation_sampels"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown key"), std::string::npos) << message;
}

TEST(BoIcpConfig, BadValuesAreErrorsNamingTheKey) {
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"bo_icp:\n  yaw_range: 4\n", "bo_icp.yaw_range"},
           {"bo_icp:\n  inner_icp_iterations: 0\n", "bo_icp.inner_icp_iterations"},
           {"bo_icp:\n  rotation_samples: many\n", "bo_icp.rotation_samples"},
           {"bo_icp:\n  seed: -1\n", "bo_icp.seed"},
           {"bo_icp:\n  max_seconds: -2\n", "bo_icp.max_seconds"}}) {
    const std::string message = error_of(yaml);
    EXPECT_NE(message.find(key), std::string::npos) << yaml << " -> " << message;
    EXPECT_NE(message.find("mitigation.yaml"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace posetriage::experiments::config
