#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

namespace posetriage::core::geometry {

/// Exact nearest-neighbour search over a fixed set of 3-D points (nanoflann kd-tree). The tree
/// keeps its own copy of the points.
class KdTree {
 public:
  explicit KdTree(std::vector<Eigen::Vector3d> points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  struct Neighbor {
    std::size_t index = 0;
    double squared_distance = 0.0;  ///< m^2
  };

  /// The closest point to `query`; the tree must not be empty.
  Neighbor nearest(const Eigen::Vector3d& query) const;

  /// Up to `k` closest points, nearest first.
  std::vector<Neighbor> knn(const Eigen::Vector3d& query, std::size_t k) const;

  const std::vector<Eigen::Vector3d>& points() const;
  std::size_t size() const { return points().size(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posetriage::core::geometry
