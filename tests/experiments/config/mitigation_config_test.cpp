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
  EXPECT_EQ(file.noise, NoiseMitigation::robust_icp);
  // The near protocol's file keeps everything but the noise mitigation.
  const MitigationConfig near =
      load_mitigation_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/mitigation_near.yaml");
  EXPECT_EQ(near.noise, NoiseMitigation::reconstruction);
  EXPECT_EQ(near.reconstruction_model, file.reconstruction_model);
  EXPECT_EQ(near.bo_icp.rotation_samples, file.bo_icp.rotation_samples);
  const core::mitigation::RobustIcpConfig rd;
  const core::mitigation::RobustIcpConfig& r = file.robust_icp;
  EXPECT_EQ(r.schedule, rd.schedule);
  EXPECT_EQ(r.stage_iterations, rd.stage_iterations);
  EXPECT_EQ(r.yaw_starts, rd.yaw_starts);
  EXPECT_EQ(r.depth_offsets, rd.depth_offsets);
  EXPECT_EQ(r.inlier_distance, rd.inlier_distance);
  EXPECT_EQ(r.image_evaluations, rd.image_evaluations);
  EXPECT_EQ(r.image_restarts, rd.image_restarts);
  EXPECT_EQ(r.cell_pixels, rd.cell_pixels);
  EXPECT_EQ(r.depth_weight, rd.depth_weight);
  EXPECT_EQ(r.support_weight, rd.support_weight);
  EXPECT_EQ(r.support_cap, rd.support_cap);
  EXPECT_EQ(r.depth_cap, rd.depth_cap);
  EXPECT_EQ(r.min_consensus, rd.min_consensus);
  EXPECT_EQ(r.views, rd.views);
  EXPECT_EQ(r.view_azimuths, rd.view_azimuths);
  EXPECT_EQ(r.view_elevation, rd.view_elevation);
  EXPECT_EQ(r.view_distance, rd.view_distance);
  EXPECT_EQ(r.view_margin, rd.view_margin);
  EXPECT_EQ(r.view_depth_slack, rd.view_depth_slack);
  EXPECT_EQ(r.table_clearance, rd.table_clearance);
}

TEST(MitigationConfig, ReadsTheNoiseMitigationAndItsSettings) {
  EXPECT_EQ(parse("noise:\n  method: reconstruction\n").noise, NoiseMitigation::reconstruction);
  const MitigationConfig c = parse(
      "noise:\n  method: robust_icp\nrobust_icp:\n  schedule: [0.02, 0.01]\n  yaw_starts: 6\n"
      "  depth_offsets: [0.25]\n  image_evaluations: 0\n  cell_pixels: 4\n  depth_cap: 0.02\n"
      "  image_restarts: 3\n  depth_weight: 0.25\n  support_weight: 0.75\n  support_cap: 0.02\n"
      "  views: 1\n  view_azimuths: [45, -45]\n  view_elevation: 60\n  view_distance: 0.5\n"
      "  view_margin: 0.02\n  view_depth_slack: 0.08\n  table_clearance: 0.004\n");
  EXPECT_EQ(c.noise, NoiseMitigation::robust_icp);
  EXPECT_EQ(c.robust_icp.schedule, (std::vector<double>{0.02, 0.01}));
  EXPECT_EQ(c.robust_icp.yaw_starts, 6);
  EXPECT_EQ(c.robust_icp.depth_offsets, (std::vector<double>{0.25}));
  EXPECT_EQ(c.robust_icp.image_evaluations, 0);
  EXPECT_EQ(c.robust_icp.cell_pixels, 4);
  EXPECT_EQ(c.robust_icp.depth_cap, 0.02);
  EXPECT_EQ(c.robust_icp.image_restarts, 3);
  EXPECT_EQ(c.robust_icp.depth_weight, 0.25);
  EXPECT_EQ(c.robust_icp.support_weight, 0.75);
  EXPECT_EQ(c.robust_icp.support_cap, 0.02);
  EXPECT_EQ(c.robust_icp.views, 1);
  EXPECT_EQ(c.robust_icp.view_azimuths, (std::vector<double>{45.0, -45.0}));
  EXPECT_EQ(c.robust_icp.view_elevation, 60.0);
  EXPECT_EQ(c.robust_icp.view_distance, 0.5);
  EXPECT_EQ(c.robust_icp.view_margin, 0.02);
  EXPECT_EQ(c.robust_icp.view_depth_slack, 0.08);
  EXPECT_EQ(c.robust_icp.table_clearance, 0.004);
}

TEST(MitigationConfig, BadNoiseMitigationValuesNameTheKey) {
  EXPECT_NE(error_of("noise:\n  method: denoise\n").find("noise.method"), std::string::npos);
  EXPECT_NE(error_of("noise:\n  methods: robust_icp\n").find("noise.methods"), std::string::npos);
  for (const char* key : {"schedule: [0.01, 0.02]",
                          "schedule: []",
                          "stage_iterations: 0",
                          "yaw_starts: 40",
                          "depth_offsets: [-1]",
                          "inlier_distance: 0",
                          "image_evaluations: -3",
                          "cell_pixels: 0",
                          "depth_cap: -0.01",
                          "min_consensus: 2",
                          "image_restarts: 30",
                          "depth_weight: -1",
                          "support_weight: -1",
                          "support_cap: 0",
                          "views: 12",
                          "view_azimuths: [270]",
                          "view_elevation: 5",
                          "view_distance: 3",
                          "view_margin: -1",
                          "view_depth_slack: 1",
                          "table_clearance: -0.001",
                          "radius: 1"}) {
    const std::string yaml = std::string("robust_icp:\n  ") + key + "\n";
    const std::string name = std::string(key).substr(0, std::string(key).find(':'));
    EXPECT_NE(error_of(yaml).find("robust_icp." + name), std::string::npos)
        << key << ": " << error_of(yaml);
  }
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
