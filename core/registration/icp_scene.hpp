#pragma once

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::registration {

/// One scene cloud made ready for registration: NaN / Inf points dropped, voxel-downsampled,
/// reordered along a Z-order curve (so consecutive nearest-point queries stay in cache) and
/// packed for the queries. Built once per frame and reused by every ICP run on that frame
/// (BO-ICP runs hundreds); only read afterwards, so threads may share it.
class IcpScene {
 public:
  using PackedPoints = std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>>;

  /// `voxel_size` (m) <= 0 keeps every finite point. `with_tree` also builds a kd-tree over the
  /// points, which model-to-scene correspondences need.
  IcpScene(const geometry::PointCloud& scene, double voxel_size, bool with_tree = false);
  ~IcpScene();
  IcpScene(IcpScene&&) noexcept;
  IcpScene& operator=(IcpScene&&) noexcept;

  /// The points in use, scene frame, m.
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  /// The same points as single-precision x, y, z, 1.
  const PackedPoints& packed() const { return packed_; }
  /// Origin of the local frame: the per-axis median of the points, scene frame, m.
  const Eigen::Vector3d& centre() const { return centre_; }
  /// The points relative to centre() in single precision (clamped to +-1e15 m), one array per
  /// axis (x, y, z), padded with copies of the last point to a multiple of 4 entries.
  const float* local(int axis) const { return local_[axis].data(); }
  /// The kd-tree over points(); null unless built with `with_tree`.
  const geometry::KdTree* tree() const { return tree_.get(); }
  /// NaN / Inf points removed from the input.
  std::size_t dropped_points() const { return dropped_points_; }
  /// Wall time of the preparation, ms.
  double prepare_ms() const { return prepare_ms_; }

 private:
  std::vector<Eigen::Vector3d> points_;
  PackedPoints packed_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  std::vector<float, Eigen::aligned_allocator<float>> local_[3];
  std::unique_ptr<geometry::KdTree> tree_;
  std::size_t dropped_points_ = 0;
  double prepare_ms_ = 0.0;
};

}  // namespace posetriage::core::registration
