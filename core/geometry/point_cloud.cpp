#include "core/geometry/point_cloud.hpp"

#include <cassert>

namespace posetriage::core::geometry {

PointCloud transformed(const PointCloud& cloud_a, const Eigen::Isometry3d& T_b_a) {
  PointCloud cloud_b;
  cloud_b.points = transformed(cloud_a.points, T_b_a);
  cloud_b.normals.reserve(cloud_a.normals.size());
  const Eigen::Matrix3d R_b_a = T_b_a.linear();
  for (const auto& n : cloud_a.normals) cloud_b.normals.push_back(R_b_a * n);
  return cloud_b;
}

std::vector<Eigen::Vector3d> transformed(const std::vector<Eigen::Vector3d>& points_a,
                                         const Eigen::Isometry3d& T_b_a) {
  std::vector<Eigen::Vector3d> points_b;
  points_b.reserve(points_a.size());
  for (const auto& p : points_a) points_b.push_back(T_b_a * p);
  return points_b;
}

std::size_t drop_non_finite(PointCloud& cloud) {
  const bool with_normals = cloud.has_normals();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    cloud.points[kept] = cloud.points[i];
    if (with_normals) cloud.normals[kept] = cloud.normals[i];
    ++kept;
  }
  const std::size_t dropped = cloud.points.size() - kept;
  cloud.points.resize(kept);
  if (with_normals) cloud.normals.resize(kept);
  return dropped;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p;
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

Eigen::AlignedBox3d bounds(const std::vector<Eigen::Vector3d>& points) {
  assert(!points.empty() && "bounds of an empty point set");
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  return box;
}

}  // namespace posetriage::core::geometry
