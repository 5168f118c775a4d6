#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/pipeline/features.hpp"
#include "experiments/config/register_config.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/robot_config.hpp"

namespace posetriage::experiments {

/// What `posetriage generate` draws and writes besides the scene and sensor settings.
struct DatasetSettings {
  int num_samples = 1000;   ///< sample indices 0 .. num_samples - 1 (rejected ones are left out)
  int points = 2048;        ///< N: scene and clean clouds are resampled to this many points (FPS)
  int model_points = 2048;  ///< points of each object's model cloud (area-uniform surface samples)
  int chunk_size = 20;      ///< samples committed together (one BOP scene folder, one file)
  std::vector<std::string> objects;  ///< targets, drawn uniformly; empty: scene.target only
  /// Weights of none, noise, bad_init, occlusion (the sim::ErrorCase order).
  std::array<double, 4> case_weights{1.0, 1.0, 1.0, 1.0};
  /// Before sampling, scene points with fewer than isolated_neighbours others within
  /// isolated_radius are dropped (flying pixels, speckle): farthest point sampling would favour
  /// them. isolated_radius 0 keeps every point.
  double isolated_radius = 0.005;  ///< m
  int isolated_neighbours = 6;
  double depth_scale = 0.1;
  /// Execute a grasp with each sample's plain-ICP estimate in the simulated arm and store its
  /// outcome (the failure detector's label); costs about one more simulation per sample.
  bool grasp_labels =
      false;  ///< mm per unit of the BOP depth PNGs (0.1: 0.1 mm steps, up to 6.5 m)
};

/// configs/dataset.yaml: the render sections (scene, sensor, stereo, cases, objects, simulation),
/// the register sections (icp, model_index, metrics, model), `dataset` and `robot`.
struct DatasetConfig {
  RenderConfig render;
  RegisterConfig registration;
  DatasetSettings dataset;
  RobotSettings robot;
};

/// How the generator (and the live loop, which must see what the models were trained on) cuts
/// the target cloud from a crop.
inline core::pipeline::TargetCloudConfig target_cloud_config(const DatasetSettings& d) {
  return {static_cast<std::size_t>(d.points), d.isolated_radius, d.isolated_neighbours};
}

/// Reads and validates a dataset config (absent keys keep their defaults); throws
/// core::InputError naming the file and key.
DatasetConfig load_dataset_config(const std::string& file);

/// The same from YAML text (`where` names it in errors).
DatasetConfig parse_dataset_config(const std::string& yaml, const std::string& where);

/// The effective config as YAML text; parsing it gives the same config.
std::string to_yaml(const DatasetConfig& config);

/// A hex digest of the effective config: two runs may share an output folder only if it matches.
std::string config_hash(const DatasetConfig& config);

}  // namespace posetriage::experiments
