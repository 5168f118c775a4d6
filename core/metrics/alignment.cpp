#include "core/metrics/alignment.hpp"

#include <cassert>
#include <cmath>

namespace posetriage::core {

AlignmentMetrics alignment_metrics(const KdTree& model_tree,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  const std::vector<Eigen::Vector3d>& model = model_tree.points();
  assert(!model.empty() && !scene.empty() && "alignment metrics need two non-empty clouds");
  const KdTree scene_tree(scene);
  const double tau1_sq = config.fitness_threshold_1 * config.fitness_threshold_1;
  const double tau2_sq = config.fitness_threshold_2 * config.fitness_threshold_2;
  const double tau3_sq = config.rmse_inlier_threshold * config.rmse_inlier_threshold;

  // Model -> scene: fitness counts, inlier RMSE and D(P_M -> P) from one nearest-neighbour pass.
  std::size_t within_1 = 0, within_2 = 0, within_3 = 0;
  double inlier_sq_sum = 0.0, model_distance_sum = 0.0;
  for (const auto& m : model) {
    const double sq = scene_tree.nearest(T_scene_model * m).squared_distance;
    within_1 += sq < tau1_sq;
    within_2 += sq < tau2_sq;
    if (sq < tau3_sq) {
      ++within_3;
      inlier_sq_sum += sq;
    }
    model_distance_sum += std::sqrt(sq);
  }

  // Scene -> model, in the model frame where the model's tree lives (distances are invariant).
  const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
  double scene_distance_sum = 0.0;
  for (const auto& s : scene) {
    scene_distance_sum += std::sqrt(model_tree.nearest(T_model_scene * s).squared_distance);
  }

  const double n_model = static_cast<double>(model.size());
  AlignmentMetrics metrics;
  metrics.fitness_1 = within_1 / n_model;  // F_tau (Sec. III-B)
  metrics.fitness_2 = within_2 / n_model;
  metrics.rmse_inlier = within_3 ? std::sqrt(inlier_sq_sum / within_3) : 0.0;  // RMSE_inlier,tau
  metrics.d_model_scene = model_distance_sum / n_model;                        // D(P_M -> P)
  metrics.d_scene_model = scene_distance_sum / static_cast<double>(scene.size());  // D(P -> P_M)
  metrics.chamfer = metrics.d_model_scene + metrics.d_scene_model;  // D_Chamfer (Sec. III-D)
  return metrics;
}

AlignmentMetrics alignment_metrics(const PointBlocks& model_blocks,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  const std::vector<Eigen::Vector3d>& model = model_blocks.points();
  assert(!model.empty() && !scene.empty() && "alignment metrics need two non-empty clouds");
  const PointBlocks scene_blocks(scene);
  const double tau1_sq = config.fitness_threshold_1 * config.fitness_threshold_1;
  const double tau2_sq = config.fitness_threshold_2 * config.fitness_threshold_2;
  const double tau3_sq = config.rmse_inlier_threshold * config.rmse_inlier_threshold;

  // Model -> scene, the model points placed in the scene and visited in their spatial order.
  std::vector<Eigen::Vector3d> placed(model.size());
  for (std::size_t i = 0; i < model.size(); ++i) placed[i] = T_scene_model * model[i];
  std::vector<PointBlocks::Neighbor> nearest;
  scene_blocks.nearest_all(placed, model_blocks.order(), nearest);
  std::size_t within_1 = 0, within_2 = 0, within_3 = 0;
  double inlier_sq_sum = 0.0, model_distance_sum = 0.0;
  for (const PointBlocks::Neighbor& n : nearest) {
    const double sq = n.squared_distance;
    within_1 += sq < tau1_sq;
    within_2 += sq < tau2_sq;
    if (sq < tau3_sq) {
      ++within_3;
      inlier_sq_sum += sq;
    }
    model_distance_sum += std::sqrt(sq);
  }

  // Scene -> model in the model frame, the scene points in their spatial order.
  const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
  std::vector<Eigen::Vector3d> in_model(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i) in_model[i] = T_model_scene * scene[i];
  model_blocks.nearest_all(in_model, scene_blocks.order(), nearest);
  double scene_distance_sum = 0.0;
  for (const PointBlocks::Neighbor& n : nearest)
    scene_distance_sum += std::sqrt(n.squared_distance);

  const double n_model = static_cast<double>(model.size());
  AlignmentMetrics metrics;
  metrics.fitness_1 = within_1 / n_model;  // F_tau (Sec. III-B)
  metrics.fitness_2 = within_2 / n_model;
  metrics.rmse_inlier = within_3 ? std::sqrt(inlier_sq_sum / within_3) : 0.0;  // RMSE_inlier,tau
  metrics.d_model_scene = model_distance_sum / n_model;                        // D(P_M -> P)
  metrics.d_scene_model = scene_distance_sum / static_cast<double>(scene.size());  // D(P -> P_M)
  metrics.chamfer = metrics.d_model_scene + metrics.d_scene_model;  // D_Chamfer (Sec. III-D)
  return metrics;
}

AlignmentMetrics alignment_metrics(const std::vector<Eigen::Vector3d>& model,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  return alignment_metrics(KdTree(model), scene, T_scene_model, config);
}

}  // namespace posetriage::core
