#include "core/registration/model_index.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::core {

ModelIndex::ModelIndex(std::vector<Eigen::Vector3d> model_points, const ModelIndexConfig& config)
    : tree_(std::move(model_points)) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d>& points = tree_.points();
  assert(!points.empty() && "ModelIndex over an empty model");
  assert(config.grid_resolution > 0.0 && config.graph_neighbors >= 1);

  // Refinement graph: each point's nearest neighbours, itself excluded.
  graph_neighbors_ = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(config.graph_neighbors), points.size() - 1));
  graph_.reserve(points.size() * graph_neighbors_);
  for (const auto& p : points) {
    const auto neighbors = tree_.knn(p, graph_neighbors_ + 1);
    int added = 0;
    for (const auto& n : neighbors) {
      if (added == graph_neighbors_) break;
      if (&points[n.index] == &p) continue;
      graph_.push_back(static_cast<std::uint32_t>(n.index));
      ++added;
    }
    // Duplicated points can push the point itself out of its own kNN list; pad with itself.
    for (; added < graph_neighbors_; ++added) {
      graph_.push_back(static_cast<std::uint32_t>(&p - points.data()));
    }
  }

  // Grid over the padded bounds, coarsened until it fits the cell budget.
  const Eigen::AlignedBox3d box = bounds(points);
  const Eigen::Vector3d lo = box.min().array() - config.grid_margin;
  const Eigen::Vector3d size = box.sizes().array() + 2.0 * config.grid_margin;
  resolution_ = config.grid_resolution;
  for (;;) {
    dims_ = (size / resolution_).array().ceil().cast<int>().max(1);
    const double cells = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
    if (cells <= static_cast<double>(config.max_grid_cells)) break;
    resolution_ *= std::cbrt(cells / static_cast<double>(config.max_grid_cells)) * 1.01;
  }
  inv_resolution_ = 1.0 / resolution_;
  origin_ = lo;

  // Exact nearest model point of every cell centre.
  cells_.resize(static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z());
  std::size_t c = 0;
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      for (int x = 0; x < dims_.x(); ++x, ++c) {
        const Eigen::Vector3d centre = origin_ + resolution_ * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        cells_[c] = static_cast<std::uint32_t>(tree_.nearest(centre).index);
      }
    }
  }
  build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

ModelIndex::Match ModelIndex::descend(const Eigen::Vector3d& q, std::uint32_t start) const {
  const std::vector<Eigen::Vector3d>& points = tree_.points();
  Match best{start, (points[start] - q).squaredNorm()};
  if (graph_neighbors_ == 0) return best;
  // Move to a closer graph neighbour until none is closer (a local minimum of the distance).
  for (;;) {
    const std::uint32_t* neighbors = &graph_[static_cast<std::size_t>(best.index) * graph_neighbors_];
    const std::uint32_t from = best.index;
    for (int j = 0; j < graph_neighbors_; ++j) {
      const double d = (points[neighbors[j]] - q).squaredNorm();
      if (d < best.squared_distance) best = {neighbors[j], d};
    }
    if (best.index == from) return best;
  }
}

}  // namespace posetriage::core
