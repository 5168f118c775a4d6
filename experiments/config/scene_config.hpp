#pragma once

// The scene config: what a scene is made of and seen with (the render sections), how it is
// registered (the register sections), what `generate` writes (dataset) and the robot (robot).
// `generate`, `run`, `benchmark`, `mitigate`, `refine` and `robot-server` all read it, so the
// training data and the loop are made with the same settings.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/pipeline/features.hpp"
#include "experiments/config/register_config.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/robot_config.hpp"

namespace posetriage::experiments::config {

/// What `posetriage generate` draws and writes besides the scene and sensor settings.
struct DatasetSettings {
  int num_samples = 1000;  ///< sample indices 0 .. num_samples - 1 (rejected ones are left out)
  int points = 2048;       ///< N: scene and clean clouds are resampled to this many points (FPS)
  int chunk_size = 20;     ///< samples committed together (one BOP scene folder, one file)
  std::vector<std::string> objects;  ///< targets, drawn uniformly; empty: scene.target only
  /// Weights of none, noise, bad_init, occlusion (the sim::ErrorCase order).
  std::array<double, 4> case_weights{1.0, 1.0, 1.0, 1.0};
  /// Before sampling, scene points with fewer than isolated_neighbours others within
  /// isolated_radius are dropped (flying pixels, speckle): farthest point sampling would favour
  /// them. isolated_radius 0 keeps every point.
  double isolated_radius = 0.005;  ///< m
  int isolated_neighbours = 6;
  double depth_scale = 0.1;  ///< mm per unit of the BOP depth PNGs (0.1: 0.1 mm steps, to 6.5 m)
  /// Execute a grasp with each sample's plain-ICP estimate in the simulated arm and store its
  /// outcome (the failure detector's label); costs about one more simulation per sample.
  bool grasp_labels = false;
};

/// configs/dataset.yaml: the render sections (scene, sensor, stereo, cases, objects, simulation),
/// the register sections (icp, model_index, metrics, model), `dataset` and `robot`. The register
/// sections are the one place the project's registrations are configured: the model cloud
/// (model.points, model.seed) and ICP that made the training data are the ones the loop serves.
struct SceneConfig {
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
SceneConfig load_scene_config(const std::string& file);

/// The same from YAML text (`where` names it in errors).
SceneConfig parse_scene_config(const std::string& yaml, const std::string& where);

/// The effective config as YAML text; parsing it gives the same config.
std::string to_yaml(const SceneConfig& config);

/// A hex digest of the effective config: two runs may share an output folder only if it matches.
std::string config_hash(const SceneConfig& config);

}  // namespace posetriage::experiments::config
