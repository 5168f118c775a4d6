#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::geometry {

/// `count` points drawn uniformly by area over the mesh surface, with the face normals; the
/// same seed gives the same points.
PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

/// Indices of `count` points chosen by farthest point sampling, starting at `first`; all indices
/// if `count` >= the number of points. Distances are compared in float32 (relative to the first
/// point), ties go to the lowest index.
std::vector<std::size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points,
                                                 std::size_t count, std::size_t first = 0);
/// The same, updating distances at most `max_lanes` points at a time (4, or 8 and 16 where the
/// processor has AVX2 and AVX-512; the widest it has by default): the same indices with any, so
/// that tests can check each form.
std::vector<std::size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points,
                                                 std::size_t count, std::size_t first,
                                                 int max_lanes);

/// One point per occupied cubic voxel of edge `voxel_size` (m): the mean of its points (normals
/// averaged and renormalised). `voxel_size` <= 0 returns the cloud unchanged.
PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size);

/// The points that have at least `min_neighbours` other points within `radius` (m): drops the
/// isolated returns of a depth sensor (flying pixels, speckle) and keeps surfaces, including
/// displaced ones. `radius` <= 0 or `min_neighbours` < 1 returns the cloud unchanged.
PointCloud remove_isolated_points(const PointCloud& cloud, double radius, int min_neighbours);

/// remove_isolated_points for the points of one depth image, each back-projected along its
/// pixel's ray through `camera` (as back_project and crop_depth_to_region make them): `pixel[i]`
/// is point i's pixel (v * width + u), one point per pixel. The same points are kept; a point's
/// neighbours are looked for only in the image window that can hold every point within
/// `radius` of it, nearest pixels first. Falls back to the general form where that window is
/// unbounded (a point within `radius` of the camera's plane), where pixels repeat, or where
/// `pixel` does not hold one entry per point.
PointCloud remove_isolated_points(const PointCloud& cloud, const std::vector<std::uint32_t>& pixel,
                                  const PinholeCamera& camera, double radius, int min_neighbours);

/// Copy of the cloud keeping only the points at `indices`.
PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices);

}  // namespace posetriage::core::geometry
