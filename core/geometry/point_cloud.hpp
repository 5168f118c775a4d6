#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace posetriage::core::geometry {

/// A set of 3-D points in one frame, metres. `normals` is empty or holds one unit normal per
/// point.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
};

/// The cloud mapped by T_b_a from its frame a into frame b (normals rotated).
PointCloud transformed(const PointCloud& cloud_a, const Eigen::Isometry3d& T_b_a);

/// Points mapped by T_b_a from frame a into frame b.
std::vector<Eigen::Vector3d> transformed(const std::vector<Eigen::Vector3d>& points_a,
                                         const Eigen::Isometry3d& T_b_a);

/// Removes points with a NaN or infinite coordinate (and their normals); returns how many.
std::size_t drop_non_finite(PointCloud& cloud);

/// Mean of the points; zero for an empty set.
Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& points);

/// Axis-aligned bounds of a non-empty point set.
Eigen::AlignedBox3d bounds(const std::vector<Eigen::Vector3d>& points);

}  // namespace posetriage::core::geometry
