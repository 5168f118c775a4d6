#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace posetriage::core::geometry {

/// Exact nearest-neighbour search over a fixed set of 3-D points, built in one sort: the points
/// in Z-order, cut into leaves of kLeaf points and groups of kGroup leaves, each with its bounding
/// box. A query visits the groups and leaves whose box is nearer than the best point found so
/// far; queries in spatial order (order()) start from the previous answer and visit one or two
/// leaves. Cheap enough to build per frame (a 2,048-point scene crop in well under 0.1 ms), so
/// the alignment metrics need no k-d tree. Distances are compared in single precision relative to
/// the cloud's centre (ties closer than float rounding may pick either point); the returned
/// squared distance is recomputed in double for the point found.
class PointBlocks {
 public:
  static constexpr std::size_t kLeaf = 16;
  static constexpr std::size_t kGroup = 8;  ///< leaves per group

  PointBlocks() = default;
  explicit PointBlocks(const std::vector<Eigen::Vector3d>& points);
  /// Rebuilt over `points`, reusing the storage of the points held before (a per-frame cloud
  /// then allocates nothing once the storage is large enough).
  void assign(const std::vector<Eigen::Vector3d>& points);

  struct Neighbor {
    std::size_t index = 0;          ///< into the points given to the constructor
    double squared_distance = 0.0;  ///< m^2, in double precision
  };

  /// The closest point to `query`; the cloud must not be empty. `bound_sq` is an upper bound on
  /// the squared nearest distance, if one is known (it only saves work; a wrong one is detected
  /// and the search repeated without it).
  Neighbor nearest(const Eigen::Vector3d& query, double bound_sq = kNoBound) const;

  /// Nearest neighbours of many queries, answered in the order given by `visit` (indices into
  /// `queries`, best spatially coherent), each search starting in the previous answer's leaf and
  /// bounded by the distance to the previous answer. `out` gets one answer per query, at the
  /// query's index.
  void nearest_all(const std::vector<Eigen::Vector3d>& queries,
                   const std::vector<std::uint32_t>& visit, std::vector<Neighbor>& out) const;

  /// Indices of the points in Z-order (visiting them in this order is spatially coherent).
  const std::vector<std::uint32_t>& order() const { return index_; }
  std::size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }

  static constexpr double kNoBound = 1e300;

 private:
  // The index (into Z-order) of the nearest point to q (relative to centre_, float), searching
  // below bound (squared), leaf `hint` first if it is one; -1 if nothing is nearer than the bound.
  std::ptrdiff_t search(const float q[3], float bound, std::size_t hint) const;
  // The Z-order position of the nearest point to `query`, with an upper bound on its squared
  // distance (kNoBound: none) and a leaf to look in first.
  std::size_t find(const Eigen::Vector3d& query, double bound_sq, std::size_t hint) const;

  std::vector<Eigen::Vector3d> points_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  std::vector<std::uint32_t> index_;  // Z-order position -> input index
  std::vector<float> x_, y_, z_;      // relative to centre_, in Z-order, padded to whole leaves
  // Leaf and group boxes, structure of arrays: lo x, y, z then hi x, y, z.
  std::vector<float> leaf_box_[6], group_box_[6];
  std::size_t leaves_ = 0, groups_ = 0;
};

}  // namespace posetriage::core::geometry
