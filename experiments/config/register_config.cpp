#include "experiments/config/register_config.hpp"

#include <sstream>

#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

core::registration::CorrespondenceDirection parse_direction(YamlReader& r,
                                                            const std::string& text) {
  for (auto d : {core::registration::CorrespondenceDirection::scene_to_model,
                 core::registration::CorrespondenceDirection::model_to_scene}) {
    if (text == core::registration::to_string(d)) return d;
  }
  r.fail("direction", "must be scene_to_model or model_to_scene, got '" + text + "'");
}

}  // namespace

void read_register_sections(YamlReader& root, RegisterConfig& config) {
  YamlReader icp = root.section("icp");
  core::registration::IcpConfig& c = config.icp;
  int min_correspondences = static_cast<int>(c.min_correspondences);
  std::string direction(core::registration::to_string(c.direction));
  icp.read("max_correspondence_distance", c.max_correspondence_distance)
      .read("max_iterations", c.max_iterations)
      .read("translation_tolerance", c.translation_tolerance)
      .read("rotation_tolerance", c.rotation_tolerance)
      .read("relative_rmse_tolerance", c.relative_rmse_tolerance)
      .read("voxel_size", c.voxel_size)
      .read("min_correspondences", min_correspondences)
      .read("direction", direction);
  require_positive(icp, "max_correspondence_distance", c.max_correspondence_distance);
  require_non_negative(icp, "max_iterations", c.max_iterations);
  require_non_negative(icp, "translation_tolerance", c.translation_tolerance);
  require_non_negative(icp, "rotation_tolerance", c.rotation_tolerance);
  require_non_negative(icp, "relative_rmse_tolerance", c.relative_rmse_tolerance);
  require_non_negative(icp, "voxel_size", c.voxel_size);
  if (c.voxel_size > 0.0 && c.voxel_size < 1e-4) {
    icp.fail("voxel_size",
             "must be 0 (off) or >= 1e-4 m, got " + core::format_number(c.voxel_size));
  }
  if (c.max_iterations > 100000) {
    icp.fail("max_iterations", "must be <= 100000, got " + std::to_string(c.max_iterations));
  }
  if (min_correspondences < 3) {
    icp.fail("min_correspondences", "must be >= 3, got " + std::to_string(min_correspondences));
  }
  c.min_correspondences = static_cast<std::size_t>(min_correspondences);
  c.direction = parse_direction(icp, direction);
  icp.finish();

  YamlReader index = root.section("model_index");
  core::registration::ModelIndexConfig& m = config.index;
  int max_cells = static_cast<int>(m.max_grid_cells);
  index.read("grid_resolution", m.grid_resolution)
      .read("grid_margin", m.grid_margin)
      .read("max_grid_cells", max_cells);
  if (!(m.grid_resolution >= 1e-4)) {
    index.fail("grid_resolution",
               "must be >= 1e-4 m, got " + core::format_number(m.grid_resolution));
  }
  require_non_negative(index, "grid_margin", m.grid_margin);
  require_positive(index, "max_grid_cells", max_cells);
  m.max_grid_cells = static_cast<std::size_t>(max_cells);
  index.finish();

  YamlReader metrics = root.section("metrics");
  core::metrics::AlignmentMetricsConfig& a = config.metrics;
  metrics.read("fitness_threshold_1", a.fitness_threshold_1)
      .read("fitness_threshold_2", a.fitness_threshold_2)
      .read("rmse_inlier_threshold", a.rmse_inlier_threshold);
  require_positive(metrics, "fitness_threshold_1", a.fitness_threshold_1);
  require_positive(metrics, "fitness_threshold_2", a.fitness_threshold_2);
  require_positive(metrics, "rmse_inlier_threshold", a.rmse_inlier_threshold);
  metrics.finish();

  YamlReader model = root.section("model");
  int seed = static_cast<int>(config.model.seed);
  model.read("points", config.model.points).read("seed", seed);
  if (config.model.points < 3 || config.model.points > 10'000'000) {
    model.fail("points", "must be in [3, 10000000], got " + std::to_string(config.model.points));
  }
  require_non_negative(model, "seed", seed);
  config.model.seed = static_cast<std::uint64_t>(seed);
  model.finish();
}

RegisterConfig load_register_config(const std::string& file) {
  RegisterConfig config;
  YamlReader root = YamlReader::load_file(file);
  read_register_sections(root, config);
  root.finish();
  return config;
}

std::string to_yaml(const RegisterConfig& config) {
  std::ostringstream os;
  os.precision(10);
  const core::registration::IcpConfig& c = config.icp;
  os << "icp:\n"
     << "  max_correspondence_distance: " << c.max_correspondence_distance << "\n"
     << "  max_iterations: " << c.max_iterations << "\n"
     << "  translation_tolerance: " << c.translation_tolerance << "\n"
     << "  rotation_tolerance: " << c.rotation_tolerance << "\n"
     << "  relative_rmse_tolerance: " << c.relative_rmse_tolerance << "\n"
     << "  voxel_size: " << c.voxel_size << "\n"
     << "  min_correspondences: " << c.min_correspondences << "\n"
     << "  direction: " << core::registration::to_string(c.direction) << "\n";
  const core::registration::ModelIndexConfig& m = config.index;
  os << "model_index:\n"
     << "  grid_resolution: " << m.grid_resolution << "\n"
     << "  grid_margin: " << m.grid_margin << "\n"
     << "  max_grid_cells: " << m.max_grid_cells << "\n";
  const core::metrics::AlignmentMetricsConfig& a = config.metrics;
  os << "metrics:\n"
     << "  fitness_threshold_1: " << a.fitness_threshold_1 << "\n"
     << "  fitness_threshold_2: " << a.fitness_threshold_2 << "\n"
     << "  rmse_inlier_threshold: " << a.rmse_inlier_threshold << "\n";
  os << "model:\n"
     << "  points: " << config.model.points << "\n"
     << "  seed: " << config.model.seed << "\n";
  return os.str();
}

}  // namespace posetriage::experiments::config
