// The reconstruction section of configs/mitigation.yaml: the shipped file states the built-in
// defaults, values are read into the struct, and bad values are errors naming the key.

#include "experiments/config/mitigation_config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {
namespace {

MitigationConfig parse(const std::string& yaml) {
  YamlReader root = YamlReader::load_text(yaml, "test.yaml");
  MitigationConfig c;
  read_mitigation_sections(root, c);
  root.finish();
  return c;
}

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MitigationConfig, TheShippedFileStatesTheReconstructionDefaults) {
  const MitigationConfig file =
      load_mitigation_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/mitigation.yaml");
  const core::mitigation::ReconstructionConfig d;
  const core::mitigation::ReconstructionConfig& c = file.reconstruction;
  EXPECT_EQ(c.start, d.start);
  EXPECT_EQ(c.rounds, d.rounds);
  EXPECT_EQ(c.data_starts, d.data_starts);
  EXPECT_EQ(c.yaw_starts, d.yaw_starts);
  EXPECT_EQ(c.converged_translation, d.converged_translation);
  EXPECT_EQ(c.converged_rotation, d.converged_rotation);
  EXPECT_EQ(c.keep_better, d.keep_better);
  EXPECT_EQ(c.max_scene_distance, d.max_scene_distance);
}

TEST(MitigationConfig, ReadsTheReconstructionRounds) {
  const MitigationConfig c = parse(
      "reconstruction:\n  start: estimate\n  rounds: 4\n  data_starts: true\n  yaw_starts: 2\n"
      "  converged_translation: 0.002\n  max_scene_distance: 0.004\n");
  EXPECT_EQ(c.reconstruction.start, core::mitigation::ReconstructionStart::estimate);
  EXPECT_EQ(c.reconstruction.rounds, 4);
  EXPECT_TRUE(c.reconstruction.data_starts);
  EXPECT_EQ(c.reconstruction.yaw_starts, 2);
  EXPECT_EQ(c.reconstruction.converged_translation, 0.002);
  EXPECT_EQ(c.reconstruction.max_scene_distance, 0.004);
}

TEST(MitigationConfig, BadReconstructionValuesNameTheKey) {
  for (const char* key : {"rounds: 0", "rounds: 21", "yaw_starts: 0", "converged_translation: -1",
                          "converged_rotation: -0.1", "max_scene_distance: -0.01"}) {
    const std::string yaml = std::string("reconstruction:\n  ") + key + "\n";
    const std::string name = std::string(key).substr(0, std::string(key).find(':'));
    EXPECT_NE(error_of(yaml).find("reconstruction." + name), std::string::npos)
        << key << ": " << error_of(yaml);
  }
  EXPECT_NE(error_of("reconstruction:\n  start: truth\n").find("reconstruction.start"),
            std::string::npos);
  EXPECT_NE(error_of("reconstruction:\n  round: 2\n").find("reconstruction.round"),
            std::string::npos);
}

}  // namespace
}  // namespace posetriage::experiments::config
