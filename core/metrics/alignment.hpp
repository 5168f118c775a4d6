#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/point_blocks.hpp"

namespace posetriage::core::metrics {

/// Thresholds of the alignment metrics (paper Sec. III-B).
struct AlignmentMetricsConfig {
  double fitness_threshold_1 = 0.01;  ///< m, tau_1 of F_tau1
  double fitness_threshold_2 = 0.02;  ///< m, tau_2 of F_tau2
  /// m, tau_3 of RMSE_inlier. The paper leaves it open; 5 mm is about 2.5 sigma of a depth
  /// camera's axial noise at 1 m (Nguyen et al.: 1.9 mm), so it keeps the model points that
  /// sit on the measured surface and excludes misaligned parts and structural artifacts,
  /// which F_tau1 and F_tau2 already count.
  double rmse_inlier_threshold = 0.005;
};

/// How well the model, placed at an estimate, explains the scene. Distances in metres.
struct AlignmentMetrics {
  double fitness_1 = 0.0;      ///< F_tau1: share of model points within tau_1 of a scene point
  double fitness_2 = 0.0;      ///< F_tau2
  double rmse_inlier = 0.0;    ///< RMSE_inlier,tau3 over model points within tau_3; 0 if none
  double d_model_scene = 0.0;  ///< D(P_M -> P): mean nearest-scene distance of model points
  double d_scene_model = 0.0;  ///< D(P -> P_M): mean nearest-model distance of scene points
  double chamfer = 0.0;        ///< D(P_M -> P) + D(P -> P_M)
};

/// The paper's metrics for model points (in the model frame, indexed by `model_tree`) placed in
/// the scene by T_scene_model, against the scene points. Both clouds must be non-empty.
AlignmentMetrics alignment_metrics(const geometry::KdTree& model_tree,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config = {});

/// The same metrics with the model's exact search structure built once
/// (registration::ModelIndex::blocks()) and one over the scene built per call instead of kd-trees:
/// the same numbers (up to float near-ties, see geometry::PointBlocks) at a fraction of the cost.
/// Queries run in spatial order, each bounded by the previous answer.
AlignmentMetrics alignment_metrics(const geometry::PointBlocks& model_blocks,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config = {});

/// The same with the scene's blocks built by the caller (over the scene points, which it holds):
/// for a caller that builds them beside other work.
AlignmentMetrics alignment_metrics(const geometry::PointBlocks& model_blocks,
                                   const geometry::PointBlocks& scene_blocks,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config = {});

/// Convenience form that builds the model's kd-tree itself.
AlignmentMetrics alignment_metrics(const std::vector<Eigen::Vector3d>& model,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config = {});

}  // namespace posetriage::core::metrics
