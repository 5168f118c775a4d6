#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/kdtree.hpp"

namespace posetriage::core {

/// How the per-object nearest-point structure is laid out.
struct ModelIndexConfig {
  double grid_resolution = 0.003;  ///< m, edge of a lookup cell
  double grid_margin = 0.03;       ///< m, how far the grid reaches beyond the model's bounds
  std::size_t max_grid_cells = 4'000'000;  ///< resolution is coarsened to stay below this
};

/// Everything ICP needs about one object model, built once before any scene is seen and shared
/// (read-only) by every registration of that object, across frames and threads.
///
/// Nearest-model-point queries run in near-constant time. A dense grid covers the model's
/// bounds plus a margin; each cell lists the exact nearest model points of its eight corners
/// and its centre (2-3 distinct points on average), and a query takes the closest of its
/// cell's list. Voronoi regions are convex, so a cell whose corners share one nearest point
/// lies inside that point's region and the answer is exact; elsewhere it is exact for more than
/// 99 % of queries near the surface and never farther than one cell diagonal beyond the true
/// nearest distance (the centre's nearest point is in the list). Queries outside the grid use
/// the closest boundary cell. tree() answers exactly where that matters (metrics).
class ModelIndex {
 public:
  ModelIndex(std::vector<Eigen::Vector3d> model_points, const ModelIndexConfig& config = {});

  struct Match {
    std::uint32_t index = 0;
    double squared_distance = 0.0;  ///< m^2 (single-precision arithmetic)
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< the model point (float-rounded, m)
  };

  /// The nearest model point (see the class comment) to `q_model`, a point in the model frame.
  Match nearest(const Eigen::Vector3d& q_model) const {
    const std::size_t cell = cell_of(q_model);
    const Candidate* c = &candidates_[offsets_[cell]];
    const Candidate* const end = &candidates_[0] + offsets_[cell + 1];
    const float x = static_cast<float>(q_model.x());
    const float y = static_cast<float>(q_model.y());
    const float z = static_cast<float>(q_model.z());
    const Candidate* best = c;
    float best_sq = (c->x - x) * (c->x - x) + (c->y - y) * (c->y - y) + (c->z - z) * (c->z - z);
    for (++c; c < end; ++c) {
      const float sq = (c->x - x) * (c->x - x) + (c->y - y) * (c->y - y) + (c->z - z) * (c->z - z);
      if (sq < best_sq) {
        best_sq = sq;
        best = c;
      }
    }
    return {best->index, best_sq, Eigen::Vector3d(best->x, best->y, best->z)};
  }

  const std::vector<Eigen::Vector3d>& points() const { return tree_.points(); }
  /// Exact kd-tree over the model points, for metrics that must be exact.
  const KdTree& tree() const { return tree_; }
  /// Wall time spent building the index, ms.
  double build_ms() const { return build_ms_; }
  double resolution() const { return resolution_; }
  std::size_t cell_count() const { return offsets_.size() - 1; }
  /// Mean length of the cells' candidate lists.
  double mean_candidates() const {
    return static_cast<double>(candidates_.size()) / static_cast<double>(cell_count());
  }

 private:
  // A model point as packed floats with its index, 16 bytes.
  struct Candidate {
    float x, y, z;
    std::uint32_t index;
  };

  std::size_t cell_of(const Eigen::Vector3d& q) const {
    const Eigen::Vector3d f = (q - origin_) * inv_resolution_;
    const auto clamp = [](double v, int n) {
      const int i = static_cast<int>(v);
      return v < 0.0 ? 0 : (i >= n ? n - 1 : i);
    };
    return (static_cast<std::size_t>(clamp(f.z(), dims_.z())) * dims_.y() +
            clamp(f.y(), dims_.y())) * dims_.x() + clamp(f.x(), dims_.x());
  }

  KdTree tree_;
  std::vector<std::uint32_t> offsets_;  // cell c's candidates: [offsets_[c], offsets_[c + 1])
  std::vector<Candidate> candidates_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double resolution_ = 0.0;
  double inv_resolution_ = 0.0;
  double build_ms_ = 0.0;
};

}  // namespace posetriage::core
