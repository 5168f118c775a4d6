#include "core/registration/icp.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/pose.hpp"
#include "core/parallel.hpp"
#include "core/registration/icp_pairs.hpp"

namespace posetriage::core::registration {

std::string_view to_string(CorrespondenceDirection direction) {
  switch (direction) {
    case CorrespondenceDirection::scene_to_model:
      return "scene_to_model";
    case CorrespondenceDirection::model_to_scene:
      return "model_to_scene";
  }
  return "unknown";
}

std::string_view to_string(IcpStatus status) {
  switch (status) {
    case IcpStatus::converged:
      return "converged";
    case IcpStatus::max_iterations:
      return "max_iterations";
    case IcpStatus::too_few_points:
      return "too_few_points";
    case IcpStatus::too_few_correspondences:
      return "too_few_correspondences";
  }
  return "unknown";
}

namespace {

// Pairs each model point, placed by T_scene_model, with its nearest scene point.
PairSums pair_model_to_scene(const ModelIndex& model, const IcpScene& scene,
                             const Eigen::Isometry3d& T_scene_model, double max_sq) {
  const geometry::KdTree& scene_tree = *scene.tree();
  const std::vector<Eigen::Vector3d>& points = scene_tree.points();
  const Eigen::Vector3d& model_centre = model.local_grid().centre;
  PairSums sums;
  for (const Eigen::Vector3d& m : model.points()) {
    const geometry::KdTree::Neighbor n = scene_tree.nearest(T_scene_model * m);
    if (n.squared_distance <= max_sq) {
      sums.add(m - model_centre, points[n.index] - scene.centre(), n.squared_distance);
    }
  }
  return sums;
}

}  // namespace

IcpScene prepare_scene(const geometry::PointCloud& scene, const IcpConfig& config) {
  return IcpScene(scene, config.voxel_size,
                  config.direction == CorrespondenceDirection::model_to_scene);
}

IcpResult icp(const ModelIndex& model, const geometry::PointCloud& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  parallel_wake();  // the passes are parallel: the helper wakes while the scene is prepared
  const IcpScene prepared = prepare_scene(scene, config);
  IcpResult result = icp(model, prepared, T_scene_model_init, config);
  result.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

IcpResult icp(const ModelIndex& model, const IcpScene& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config) {
  assert(config.max_iterations >= 0 && config.max_correspondence_distance > 0.0);
  assert((config.direction == CorrespondenceDirection::scene_to_model || scene.tree() != nullptr) &&
         "model_to_scene needs an IcpScene built with its kd-tree");
  const auto start = std::chrono::steady_clock::now();
  IcpResult result;
  result.T_scene_model = T_scene_model_init;
  result.dropped_points = scene.dropped_points();
  result.scene_points = scene.points().size();
  const auto finish = [&](IcpStatus status) {
    result.status = status;
    result.converged = status == IcpStatus::converged;
    result.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (scene.points().size() < 3 || model.points().size() < 3)
    return finish(IcpStatus::too_few_points);

  const double max_sq = config.max_correspondence_distance * config.max_correspondence_distance;
  const std::size_t min_pairs = std::max<std::size_t>(3, config.min_correspondences);
  const ModelIndex::LocalGrid grid = model.local_grid();
  const auto pair = [&](const Eigen::Isometry3d& T) {
    return config.direction == CorrespondenceDirection::scene_to_model
               ? pair_scene_to_model(grid, scene, T, max_sq)
               : pair_model_to_scene(model, scene, T, max_sq);
  };

  // Alternate pairing and the closed-form fit until a step falls below the tolerances.
  IcpStatus status = IcpStatus::max_iterations;
  PairSums sums = pair(result.T_scene_model);
  while (result.iterations < config.max_iterations) {
    if (sums.count < min_pairs) {
      status = IcpStatus::too_few_correspondences;
      break;
    }
    const Eigen::Isometry3d T_next = sums.fit(grid.centre, scene.centre());
    const geometry::PoseDelta step = geometry::pose_delta(result.T_scene_model, T_next);
    const double rmse_before = sums.rmse();
    result.T_scene_model = T_next;
    ++result.iterations;
    sums = pair(result.T_scene_model);
    const bool small_step =
        step.translation < config.translation_tolerance && step.angle < config.rotation_tolerance;
    const bool steady_fit =
        sums.count >= min_pairs &&
        std::abs(sums.rmse() - rmse_before) < config.relative_rmse_tolerance * rmse_before;
    if (small_step || steady_fit) {
      status = IcpStatus::converged;
      break;
    }
  }
  // The pairs at the final estimate give its inlier count and RMSE.
  result.inliers = sums.count;
  result.rmse = sums.rmse();
  if (status != IcpStatus::too_few_correspondences && sums.count < min_pairs) {
    status = IcpStatus::too_few_correspondences;
  }
  return finish(status);
}

}  // namespace posetriage::core::registration
