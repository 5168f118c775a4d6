#include "core/metrics/alignment.hpp"

#include <cassert>
#include <cmath>

#include "core/parallel.hpp"

namespace posetriage::core::metrics {

namespace {

// The metrics from the two directions' squared nearest distances, accumulated one by one.
class MetricsSums {
 public:
  explicit MetricsSums(const AlignmentMetricsConfig& config)
      : tau1_sq_(config.fitness_threshold_1 * config.fitness_threshold_1),
        tau2_sq_(config.fitness_threshold_2 * config.fitness_threshold_2),
        tau3_sq_(config.rmse_inlier_threshold * config.rmse_inlier_threshold) {}

  // A model point's squared distance to its nearest scene point.
  void add_model(double sq) {
    ++model_points_;
    within_1_ += sq < tau1_sq_;
    within_2_ += sq < tau2_sq_;
    if (sq < tau3_sq_) {
      ++within_3_;
      inlier_sq_sum_ += sq;
    }
    model_distance_sum_ += std::sqrt(sq);
  }
  // A scene point's squared distance to its nearest model point.
  void add_scene(double sq) {
    ++scene_points_;
    scene_distance_sum_ += std::sqrt(sq);
  }

  AlignmentMetrics metrics() const {
    const double n_model = static_cast<double>(model_points_);
    AlignmentMetrics m;
    m.fitness_1 = within_1_ / n_model;  // F_tau (Sec. III-B)
    m.fitness_2 = within_2_ / n_model;
    m.rmse_inlier = within_3_ ? std::sqrt(inlier_sq_sum_ / within_3_) : 0.0;     // RMSE_inlier,tau
    m.d_model_scene = model_distance_sum_ / n_model;                             // D(P_M -> P)
    m.d_scene_model = scene_distance_sum_ / static_cast<double>(scene_points_);  // D(P -> P_M)
    m.chamfer = m.d_model_scene + m.d_scene_model;  // D_Chamfer (Sec. III-D)
    return m;
  }

 private:
  double tau1_sq_, tau2_sq_, tau3_sq_;
  std::size_t model_points_ = 0, scene_points_ = 0, within_1_ = 0, within_2_ = 0, within_3_ = 0;
  double inlier_sq_sum_ = 0.0, model_distance_sum_ = 0.0, scene_distance_sum_ = 0.0;
};

// alignment_metrics' arrays over PointBlocks.
struct MetricsWorkspace {
  std::vector<Eigen::Vector3d> placed, in_model;
  std::vector<geometry::PointBlocks::Neighbor> to_scene, to_model;
};

}  // namespace

AlignmentMetrics alignment_metrics(const geometry::KdTree& model_tree,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  const std::vector<Eigen::Vector3d>& model = model_tree.points();
  assert(!model.empty() && !scene.empty() && "alignment metrics need two non-empty clouds");
  const geometry::KdTree scene_tree(scene);
  MetricsSums sums(config);
  // Model -> scene: fitness counts, inlier RMSE and D(P_M -> P) from one nearest-neighbour pass.
  for (const auto& m : model)
    sums.add_model(scene_tree.nearest(T_scene_model * m).squared_distance);
  // Scene -> model, in the model frame where the model's tree lives (distances are invariant).
  const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
  for (const auto& s : scene)
    sums.add_scene(model_tree.nearest(T_model_scene * s).squared_distance);
  return sums.metrics();
}

AlignmentMetrics alignment_metrics(const geometry::PointBlocks& model_blocks,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  // The scene's blocks are kept by the calling thread between calls (no allocation per frame).
  static thread_local geometry::PointBlocks scene_blocks;
  scene_blocks.assign(scene);
  return alignment_metrics(model_blocks, scene_blocks, T_scene_model, config);
}

AlignmentMetrics alignment_metrics(const geometry::PointBlocks& model_blocks,
                                   const geometry::PointBlocks& scene_blocks,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  const std::vector<Eigen::Vector3d>& model = model_blocks.points();
  const std::vector<Eigen::Vector3d>& scene = scene_blocks.points();
  assert(!model.empty() && !scene.empty() && "alignment metrics need two non-empty clouds");
  // The two directions are independent: one task each (parallel_for), summed afterwards in the
  // serial order, so the numbers do not depend on the thread count. The per-call arrays are
  // kept by the calling thread between calls.
  static thread_local MetricsWorkspace work;
  MetricsWorkspace& w = work;
  parallel_for(2, [&](std::size_t direction) {
    if (direction == 0) {
      // Model -> scene, the model points placed in the scene and visited in their spatial order.
      w.placed.resize(model.size());
      for (std::size_t i = 0; i < model.size(); ++i) w.placed[i] = T_scene_model * model[i];
      scene_blocks.nearest_all(w.placed, model_blocks.order(), w.to_scene);
    } else {
      // Scene -> model in the model frame, the scene points in their spatial order.
      const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
      w.in_model.resize(scene.size());
      for (std::size_t i = 0; i < scene.size(); ++i) w.in_model[i] = T_model_scene * scene[i];
      model_blocks.nearest_all(w.in_model, scene_blocks.order(), w.to_model);
    }
  });
  MetricsSums sums(config);
  for (const geometry::PointBlocks::Neighbor& n : w.to_scene) sums.add_model(n.squared_distance);
  for (const geometry::PointBlocks::Neighbor& n : w.to_model) sums.add_scene(n.squared_distance);
  return sums.metrics();
}

AlignmentMetrics alignment_metrics(const std::vector<Eigen::Vector3d>& model,
                                   const std::vector<Eigen::Vector3d>& scene,
                                   const Eigen::Isometry3d& T_scene_model,
                                   const AlignmentMetricsConfig& config) {
  return alignment_metrics(geometry::KdTree(model), scene, T_scene_model, config);
}

}  // namespace posetriage::core::metrics
