// The next_best_view section: configs/mitigation.yaml states the built-in defaults, values
// are read into the structs, and unknown keys or bad values are errors naming the key.

#include "experiments/config/nbv_config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {
namespace {

NbvSettings parse(const std::string& yaml) {
  YamlReader root = YamlReader::load_text(yaml, "test.yaml");
  NbvSettings settings;
  read_nbv_section(root, settings);
  root.finish();
  return settings;
}

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NbvConfig, TheShippedFileStatesTheDefaults) {
  const NbvSettings file =
      load_nbv_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/mitigation.yaml");
  const core::mitigation::NextBestViewConfig d;
  const core::mitigation::NextBestViewConfig& c = file.mitigation;
  EXPECT_EQ(c.planner, d.planner);
  EXPECT_EQ(c.max_views, d.max_views);
  EXPECT_EQ(c.max_attempts, d.max_attempts);
  EXPECT_EQ(c.fuse, d.fuse);
  EXPECT_EQ(c.crop_margin, d.crop_margin);
  EXPECT_EQ(c.occluder_depth, d.occluder_depth);
  EXPECT_EQ(c.trim_distances, d.trim_distances);
  EXPECT_EQ(c.refine_rounds, d.refine_rounds);
  EXPECT_EQ(c.centroid_starts, d.centroid_starts);
  EXPECT_EQ(c.restart_from_hypothesis, d.restart_from_hypothesis);
  EXPECT_EQ(c.occluders_at_hypothesis, d.occluders_at_hypothesis);
  EXPECT_EQ(c.occluders.depth_margin, d.occluders.depth_margin);
  EXPECT_EQ(c.occluders.min_cluster_points, d.occluders.min_cluster_points);
  EXPECT_EQ(c.field.radius, d.field.radius);
  EXPECT_EQ(c.field.stagnation, d.field.stagnation);
  EXPECT_EQ(c.field.max_steps, d.field.max_steps);
  EXPECT_EQ(c.discrete.elevations, d.discrete.elevations);
  EXPECT_EQ(c.discrete.azimuths, d.discrete.azimuths);
  EXPECT_EQ(file.camera.rolls.size(), robot::RobotViewSourceConfig{}.rolls.size());
  EXPECT_TRUE(file.camera.simulate_sensor);  // the one value the file sets for simulation
}

TEST(NbvConfig, ReadsValuesIntoTheStructs) {
  const NbvSettings s = parse(
      "next_best_view:\n  planner: discrete\n  max_views: 3\n  fuse: true\n"
      "  field: {radius: 0.35, max_steps: 40}\n  discrete: {elevations: [0.7, 1.2], azimuths: 8}\n"
      "  camera: {rolls: [0], simulate_sensor: true}\n");
  EXPECT_EQ(s.mitigation.planner, core::mitigation::ViewPlanner::discrete);
  EXPECT_EQ(s.mitigation.max_views, 3);
  EXPECT_TRUE(s.mitigation.fuse);
  EXPECT_EQ(s.mitigation.field.radius, 0.35);
  EXPECT_EQ(s.mitigation.field.max_steps, 40);
  EXPECT_EQ(s.mitigation.discrete.elevations, (std::vector<double>{0.7, 1.2}));
  EXPECT_EQ(s.mitigation.discrete.azimuths, 8);
  EXPECT_EQ(s.camera.rolls, std::vector<double>{0.0});
  EXPECT_TRUE(s.camera.simulate_sensor);
}

TEST(NbvConfig, UnknownKeysAndBadValuesNameTheKey) {
  EXPECT_NE(error_of("next_best_view:\n  max_view: 2\n").find("next_best_view.max_view"),
            std::string::npos)
      << error_of("next_best_view:\n  max_view: 2\n");
  EXPECT_NE(error_of("next_best_view:\n  field: {radius: 0.4, gian: 1}\n").find("gian"),
            std::string::npos);
  EXPECT_NE(error_of("next_best_view:\n  planner: spiral\n").find("planner"), std::string::npos);
  EXPECT_NE(error_of("next_best_view:\n  field: {radius: -1}\n").find("radius"), std::string::npos);
  EXPECT_NE(error_of("next_best_view:\n  discrete: {elevations: [2.0]}\n").find("elevations"),
            std::string::npos);
  EXPECT_NE(error_of("next_best_view:\n  camera: {rolls: []}\n").find("rolls"), std::string::npos);
  EXPECT_NE(error_of("next_best_view:\n  centroid_starts: -1\n").find("centroid_starts"),
            std::string::npos);
  EXPECT_EQ(parse("next_best_view:\n  centroid_starts: 6\n").mitigation.centroid_starts, 6);
}

}  // namespace
}  // namespace posetriage::experiments::config
