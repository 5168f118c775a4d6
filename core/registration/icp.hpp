#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string_view>

#include "core/geometry/point_cloud.hpp"
#include "core/registration/icp_scene.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::registration {

/// Which cloud's points look for partners in the other.
enum class CorrespondenceDirection {
  /// Every scene point pairs with its nearest model point. A partial view then only pulls on
  /// the model surface it actually sees (the default; see README "ICP bias").
  scene_to_model,
  /// Every model point pairs with its nearest scene point (classic Besl-McKay, as PCL does).
  /// Model points on the unseen side pull the estimate towards the camera.
  model_to_scene,
};

std::string_view to_string(CorrespondenceDirection direction);

/// Point-to-point ICP settings.
struct IcpConfig {
  double max_correspondence_distance = 0.05;  ///< m, pairs farther apart are ignored
  int max_iterations = 100;                   ///< hard cap on iterations
  double translation_tolerance = 1e-5;  ///< m, converged when one step moves less than this...
  double rotation_tolerance = 1e-4;     ///< rad, ...and turns less than this
  /// Also converged when one step changes the pairs' RMSE by less than this fraction: a
  /// symmetric object creeping about its axis keeps turning but no longer changes the fit.
  double relative_rmse_tolerance = 1e-5;
  double voxel_size = 0.003;  ///< m, scene voxel downsampling inside icp(); 0 disables it
  std::size_t min_correspondences = 10;  ///< fewer pairs than this stops ICP (>= 3)
  CorrespondenceDirection direction = CorrespondenceDirection::scene_to_model;
};

/// Why ICP stopped.
enum class IcpStatus {
  converged,                ///< the last step was below the tolerances
  max_iterations,           ///< ran max_iterations without converging
  too_few_points,           ///< fewer than 3 finite scene or model points
  too_few_correspondences,  ///< fewer than min_correspondences pairs within reach
};

std::string_view to_string(IcpStatus status);

/// Outcome of one registration. Non-convergence is reported here, never thrown.
struct IcpResult {
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< model frame -> scene
  bool converged = false;
  IcpStatus status = IcpStatus::too_few_points;
  int iterations = 0;              ///< update steps taken
  std::size_t inliers = 0;         ///< pairs within max_correspondence_distance at T_scene_model
  double rmse = 0.0;               ///< m, RMS distance of those pairs
  std::size_t scene_points = 0;    ///< scene points used, after dropping and downsampling
  std::size_t dropped_points = 0;  ///< NaN / Inf scene points removed
  double time_ms = 0.0;            ///< wall time of icp() (see the overloads for what it covers)
};

/// The scene as icp() prepares it for `config`: voxelled at config.voxel_size, with the kd-tree
/// that the model_to_scene direction needs.
IcpScene prepare_scene(const geometry::PointCloud& scene, const IcpConfig& config);

/// Aligns the model (prepared once in `model`) to one scene cloud, starting from T_init
/// (T_scene_model): prepares the scene (IcpScene with config.voxel_size) and runs the
/// iterations; time_ms covers both. Single-threaded; `model` is only read, so threads may
/// share it.
IcpResult icp(const ModelIndex& model, const geometry::PointCloud& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config = {});

/// The same on a scene prepared once for many runs; time_ms covers the iterations only and
/// config.voxel_size is not used. With model_to_scene the scene must have its kd-tree.
IcpResult icp(const ModelIndex& model, const IcpScene& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config = {});

}  // namespace posetriage::core::registration
