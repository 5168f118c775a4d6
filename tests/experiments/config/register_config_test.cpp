#include "experiments/config/register_config.hpp"
#include "experiments/config/render_config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments::config {
namespace {

using testing::TempDir;
using testing::write_text;

std::string error_of(const std::string& yaml) {
  TempDir dir;
  const std::string path = dir.file("icp.yaml");
  write_text(path, yaml);
  try {
    load_register_config(path);
  } catch (const core::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    return message;
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return "";
}

TEST(RegisterConfig, ShippedFileEqualsTheBuiltInDefaults) {
  // configs/icp.yaml documents the defaults: loading it must change nothing.
  const RegisterConfig shipped =
      load_register_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/icp.yaml");
  EXPECT_EQ(to_yaml(shipped), to_yaml(RegisterConfig{}));
}

TEST(RenderConfig, ShippedFileEqualsTheBuiltInDefaults) {
  // configs/render.yaml documents the defaults; only the mesh folder is set.
  const RenderConfig shipped =
      load_render_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/render.yaml");
  RenderConfig defaults;
  defaults.mesh_dir = "../shared/ycb";
  EXPECT_EQ(to_yaml(shipped), to_yaml(defaults));
  const sim::ReflectiveConfig& a = shipped.sample.cases.noise;
  const sim::ReflectiveConfig b;
  EXPECT_EQ(a.radius_max, b.radius_max);
  EXPECT_EQ(a.shift_max, b.shift_max);
  EXPECT_EQ(a.nearer_probability, b.nearer_probability);
  EXPECT_EQ(shipped.sample.sensor.dropout_grazing, sim::DepthSensorConfig{}.dropout_grazing);
  EXPECT_EQ(shipped.sample.crop_margin, sim::SampleConfig{}.crop_margin);
}

TEST(RenderConfig, BuiltInCatalogHasThePublishedObjects) {
  const scenes::ObjectCatalog catalog = load_catalog(RenderConfig{});
  for (const char* name :
       {"master_chef_can", "cracker_box", "sugar_box", "tomato_soup_can", "mustard_bottle",
        "gelatin_box", "potted_meat_can", "foam_brick", "ycb_cracker_box"}) {
    EXPECT_NO_THROW(catalog.find(name)) << name;
  }
  EXPECT_EQ(catalog.find("cracker_box").size, Eigen::Vector3d(0.060, 0.158, 0.210));
  EXPECT_EQ(catalog.find("tomato_soup_can").shape, scenes::ShapeKind::cylinder);
  EXPECT_DOUBLE_EQ(catalog.find("sugar_box").mass, 0.514);
  EXPECT_THROW(catalog.find("teapot"), core::InputError);
}

TEST(RenderConfig, BadCatalogEntriesNameTheirPlace) {
  try {
    parse_catalog("builtin:\n  - {name: x, shape: sphere, size: [1, 1, 1]}\n", "cat.yaml", "");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("builtin[0].shape must be box, cylinder or open_cylinder"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_catalog("builtin:\n  - {name: x, shape: box, size: [1, -1, 1]}\n", "c", ""),
               core::InputError);
  EXPECT_THROW(parse_catalog("mesh:\n  - {name: y, mass: 1}\n", "c", ""), core::InputError);
  EXPECT_THROW(
      parse_catalog("builtin:\n  - {name: x, shape: box, size: [1, 1, 1], colour: red}\n", "c", ""),
      core::InputError);
}

TEST(RegisterConfig, ValuesAreRead) {
  TempDir dir;
  write_text(dir.file("c.yaml"),
             "icp:\n  max_iterations: 7\n  direction: model_to_scene\n  voxel_size: 0\n"
             "metrics:\n  rmse_inlier_threshold: 0.004\nmodel:\n  points: 512\n  seed: 9\n");
  const RegisterConfig c = load_register_config(dir.file("c.yaml"));
  EXPECT_EQ(c.icp.max_iterations, 7);
  EXPECT_EQ(c.icp.direction, core::registration::CorrespondenceDirection::model_to_scene);
  EXPECT_EQ(c.icp.voxel_size, 0.0);
  EXPECT_EQ(c.metrics.rmse_inlier_threshold, 0.004);
  EXPECT_EQ(c.model.points, 512);
  EXPECT_EQ(c.model.seed, 9u);
  EXPECT_EQ(c.icp.max_correspondence_distance,
            core::registration::IcpConfig{}.max_correspondence_distance);
}

TEST(RegisterConfig, EmptyFileIsAllDefaults) {
  TempDir dir;
  write_text(dir.file("empty.yaml"), "");
  EXPECT_EQ(to_yaml(load_register_config(dir.file("empty.yaml"))), to_yaml(RegisterConfig{}));
}

TEST(RegisterConfig, BadInputNamesTheKey) {
  EXPECT_NE(error_of("icp:\n  max_iteration: 5\n").find("icp.max_iteration unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("icpp:\n  max_iterations: 5\n").find("icpp unknown key"), std::string::npos);
  EXPECT_NE(error_of("icp:\n  max_correspondence_distance: -3\n")
                .find("icp.max_correspondence_distance must be > 0, got -3"),
            std::string::npos);
  EXPECT_NE(
      error_of("icp:\n  max_iterations: many\n").find("icp.max_iterations cannot read 'many'"),
      std::string::npos);
  EXPECT_NE(error_of("icp:\n  direction: sideways\n").find("icp.direction must be"),
            std::string::npos);
  EXPECT_NE(
      error_of("icp:\n  min_correspondences: 2\n").find("icp.min_correspondences must be >= 3"),
      std::string::npos);
  EXPECT_NE(error_of("icp: 5\n").find("icp must be a mapping"), std::string::npos);
  EXPECT_NE(error_of("model:\n  points: 2\n").find("model.points must be in [3, 10000000]"),
            std::string::npos);
  EXPECT_NE(error_of("model:\n  points: 2000000000\n").find("model.points must be in"),
            std::string::npos);
  EXPECT_NE(error_of("model_index:\n  grid_resolution: 1.0e-12\n")
                .find("model_index.grid_resolution must be >= 1e-4"),
            std::string::npos);
  EXPECT_NE(
      error_of("icp:\n  voxel_size: 1.0e-12\n").find("icp.voxel_size must be 0 (off) or >= 1e-4"),
      std::string::npos);
  EXPECT_NE(error_of("metrics:\n  fitness_threshold_1: 0\n").find("metrics.fitness_threshold_1"),
            std::string::npos);
  EXPECT_NE(error_of("icp:\n  max_iterations:\n").find("icp.max_iterations has no value"),
            std::string::npos);
  EXPECT_NE(error_of("icp: [1, 2\n").find("invalid YAML"), std::string::npos);
  EXPECT_NE(error_of("- 1\n- 2\n").find("top level must be a mapping"), std::string::npos);
  EXPECT_NE(error_of("icp:\n  voxel_size: [1]\n").find("icp.voxel_size must be a single value"),
            std::string::npos);
}

TEST(RegisterConfig, MissingFile) {
  EXPECT_THROW(load_register_config("/nonexistent/icp.yaml"), core::InputError);
}

}  // namespace
}  // namespace posetriage::experiments::config
