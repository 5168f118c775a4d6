#include "experiments/config/nbv_config.hpp"

#include <sstream>

#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

// An optional list of numbers under `key`.
void read_numbers(YamlReader& r, const std::string& key, std::vector<double>& values) {
  const YAML::Node node = r.take(key);
  if (!node) return;
  if (!node.IsSequence()) r.fail(key, "must be a list of numbers");
  values.clear();
  for (const YAML::Node& item : node) values.push_back(r.convert<double>(item, key));
}

void read_occluders(YamlReader r, core::mitigation::OccluderConfig& c) {
  r.read("cone_margin", c.cone_margin)
      .read("depth_margin", c.depth_margin)
      .read("ray_bin", c.ray_bin)
      .read("table_clearance", c.table_clearance)
      .read("voxel_size", c.voxel_size)
      .read("cluster_distance", c.cluster_distance)
      .read("min_cluster_points", c.min_cluster_points)
      .read("grow_margin", c.grow_margin)
      .read("grow_reach", c.grow_reach)
      .read("grow_depth", c.grow_depth);
  require_non_negative(r, "cone_margin", c.cone_margin);
  require_non_negative(r, "depth_margin", c.depth_margin);
  require_positive(r, "ray_bin", c.ray_bin);
  require_positive(r, "voxel_size", c.voxel_size);
  require_positive(r, "cluster_distance", c.cluster_distance);
  require_positive(r, "min_cluster_points", c.min_cluster_points);
  require_non_negative(r, "grow_margin", c.grow_margin);
  require_non_negative(r, "grow_reach", c.grow_reach);
  require_non_negative(r, "grow_depth", c.grow_depth);
  r.finish();
}

void read_field(YamlReader r, core::mitigation::ViewFieldConfig& c) {
  r.read("radius", c.radius)
      .read("min_elevation", c.min_elevation)
      .read("equator_band", c.equator_band)
      .read("gain", c.gain)
      .read("max_step", c.max_step)
      .read("stagnation", c.stagnation)
      .read("max_steps", c.max_steps);
  require_positive(r, "radius", c.radius);
  if (!(c.min_elevation >= 0.0 && c.min_elevation < M_PI / 2))
    r.fail("min_elevation", "must lie in [0, pi/2) rad");
  require_non_negative(r, "equator_band", c.equator_band);
  require_positive(r, "gain", c.gain);
  require_positive(r, "max_step", c.max_step);
  require_positive(r, "stagnation", c.stagnation);
  require_non_negative(r, "max_steps", c.max_steps);
  r.finish();
}

void read_discrete(YamlReader r, core::mitigation::DiscreteViewConfig& c) {
  r.read("radius", c.radius)
      .read("azimuths", c.azimuths)
      .read("include_top", c.include_top)
      .read("voxel_size", c.voxel_size)
      .read("surface_margin", c.surface_margin)
      .read("table_clearance", c.table_clearance)
      .read("model_points", c.model_points);
  read_numbers(r, "elevations", c.elevations);
  require_positive(r, "radius", c.radius);
  require_positive(r, "azimuths", c.azimuths);
  require_positive(r, "voxel_size", c.voxel_size);
  require_non_negative(r, "surface_margin", c.surface_margin);
  require_positive(r, "model_points", c.model_points);
  for (double e : c.elevations) {
    if (!(e > 0.0 && e < M_PI / 2))
      r.fail("elevations", "every elevation must lie in (0, pi/2) rad");
  }
  if (c.elevations.empty() && !c.include_top)
    r.fail("elevations", "no candidate views (and include_top is off)");
  r.finish();
}

void read_camera(YamlReader r, robot::RobotViewSourceConfig& c) {
  r.read("max_linear_speed", c.motion.max_linear_speed)
      .read("max_angular_speed", c.motion.max_angular_speed)
      .read("simulate_sensor", c.simulate_sensor)
      .read("seed", c.seed);
  read_numbers(r, "rolls", c.rolls);
  require_positive(r, "max_linear_speed", c.motion.max_linear_speed);
  require_positive(r, "max_angular_speed", c.motion.max_angular_speed);
  if (c.rolls.empty()) r.fail("rolls", "must hold at least one roll (0 for the planned pose)");
  r.finish();
}

}  // namespace

void read_nbv_section(YamlReader& root, NbvSettings& settings) {
  YamlReader r = root.section("next_best_view");
  core::mitigation::NextBestViewConfig& c = settings.mitigation;
  std::string planner(core::mitigation::to_string(c.planner));
  r.read("planner", planner)
      .read("max_views", c.max_views)
      .read("max_attempts", c.max_attempts)
      .read("fuse", c.fuse)
      .read("crop_margin", c.crop_margin)
      .read("table_clearance", c.table_clearance)
      .read("occluder_depth", c.occluder_depth)
      .read("occluder_margin", c.occluder_margin)
      .read("min_points", c.min_points)
      .read("path_spacing", c.path_spacing)
      .read("restart_from_hypothesis", c.restart_from_hypothesis)
      .read("occluders_at_hypothesis", c.occluders_at_hypothesis)
      .read("centroid_starts", c.centroid_starts)
      .read("refine_rounds", c.refine_rounds);
  read_numbers(r, "trim_distances", c.trim_distances);
  for (double d : c.trim_distances) {
    if (!(d > 0.0)) r.fail("trim_distances", "every distance must be > 0 m");
  }
  const auto parsed = core::mitigation::view_planner_from_string(planner);
  if (!parsed) r.fail("planner", "must be field or discrete, got '" + planner + "'");
  c.planner = *parsed;
  if (c.centroid_starts < 0 || c.centroid_starts > 36)
    r.fail("centroid_starts", "must be in [0, 36] (0: none)");
  require_positive(r, "max_views", c.max_views);
  require_positive(r, "max_attempts", c.max_attempts);
  require_non_negative(r, "crop_margin", c.crop_margin);
  require_non_negative(r, "table_clearance", c.table_clearance);
  require_non_negative(r, "occluder_depth", c.occluder_depth);
  require_non_negative(r, "occluder_margin", c.occluder_margin);
  require_non_negative(r, "min_points", c.min_points);
  require_non_negative(r, "path_spacing", c.path_spacing);
  require_positive(r, "refine_rounds", c.refine_rounds);
  read_occluders(r.section("occluders"), c.occluders);
  read_field(r.section("field"), c.field);
  read_discrete(r.section("discrete"), c.discrete);
  read_camera(r.section("camera"), settings.camera);
  r.finish();
}

NbvSettings load_nbv_config(const std::string& file) {
  YamlReader root = YamlReader::load_file(file);
  NbvSettings settings;
  read_nbv_section(root, settings);  // other sections of the file are not this reader's
  return settings;
}

}  // namespace posetriage::experiments::config
