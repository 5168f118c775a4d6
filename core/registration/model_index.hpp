#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/kdtree.hpp"

namespace posetriage::core {

/// How the per-object nearest-point structure is laid out.
struct ModelIndexConfig {
  double grid_resolution = 0.004;  ///< m, edge of a lookup cell
  double grid_margin = 0.03;       ///< m, how far the grid reaches beyond the model's bounds
  std::size_t max_grid_cells = 4'000'000;  ///< resolution is coarsened to stay below this
  int graph_neighbors = 8;  ///< neighbours per model point in the refinement graph
};

/// Everything ICP needs about one object model, built once before any scene is seen and shared
/// (read-only) by every registration of that object, across frames and threads.
///
/// Nearest-model-point queries run in near-constant time: a dense grid over the model's bounds
/// stores, for each cell centre, its exact nearest model point; a query starts from its cell's
/// entry and walks a k-nearest-neighbour graph of the model downhill to the closest point.
/// The start is at most one cell diagonal farther than the true nearest point, and the walk
/// removes most of that gap (measured in tests against brute force).
class ModelIndex {
 public:
  ModelIndex(std::vector<Eigen::Vector3d> model_points, const ModelIndexConfig& config = {});

  struct Match {
    std::uint32_t index = 0;
    double squared_distance = 0.0;  ///< m^2
  };

  /// The (near-)nearest model point to `q_model`, a point in the model frame.
  Match nearest(const Eigen::Vector3d& q_model) const {
    const std::uint32_t start = cells_[cell_of(q_model)];
    return descend(q_model, start);
  }

  const std::vector<Eigen::Vector3d>& points() const { return tree_.points(); }
  /// Exact kd-tree over the model points, for metrics that must be exact.
  const KdTree& tree() const { return tree_; }
  /// Wall time spent building the index, ms.
  double build_ms() const { return build_ms_; }
  double resolution() const { return resolution_; }
  std::size_t cell_count() const { return cells_.size(); }

 private:
  std::size_t cell_of(const Eigen::Vector3d& q) const {
    const Eigen::Vector3d f = (q - origin_) * inv_resolution_;
    const auto clamp = [](double v, int n) {
      const int i = static_cast<int>(v);
      return v < 0.0 ? 0 : (i >= n ? n - 1 : i);
    };
    return (static_cast<std::size_t>(clamp(f.z(), dims_.z())) * dims_.y() +
            clamp(f.y(), dims_.y())) * dims_.x() + clamp(f.x(), dims_.x());
  }

  Match descend(const Eigen::Vector3d& q, std::uint32_t start) const;

  KdTree tree_;
  std::vector<std::uint32_t> graph_;    // graph_neighbors_ entries per point
  int graph_neighbors_ = 0;
  std::vector<std::uint32_t> cells_;    // nearest model point of each cell centre
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double resolution_ = 0.0;
  double inv_resolution_ = 0.0;
  double build_ms_ = 0.0;
};

}  // namespace posetriage::core
