#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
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

/// The pixel form's test of remove_isolated_points, point by point, for callers that need the
/// verdict of a few points only (farthest_point_sampling_of_kept). Holds a reference to `cloud`,
/// which must outlive it.
class IsolatedPointTest {
 public:
  IsolatedPointTest(const PointCloud& cloud, const std::vector<std::uint32_t>& pixel,
                    const PinholeCamera& camera, double radius, int min_neighbours);
  /// False where the pixel form does not apply (a radius <= 0, min_neighbours < 1, too few points,
  /// pixels that repeat or do not match the points, a point within the radius of the camera's
  /// plane): keeps() must not be asked then.
  bool usable() const { return usable_; }
  /// Whether point i is kept: it is finite and has at least min_neighbours others within the
  /// radius. Safe to call from several threads at once.
  bool keeps(std::size_t i) const;

 private:
  const PointCloud& cloud_;
  PinholeCamera camera_;
  double radius_;
  int min_neighbours_;
  bool usable_ = false;
  std::vector<std::uint32_t> column_, row_;  // each point's pixel in the rectangle
  std::size_t width_ = 0, height_ = 0;       // the points' pixel rectangle
  std::vector<std::uint32_t> at_;            // its pixels' points (index + 1; 0: none)
};

/// farthest_point_sampling(kept, count) for the points i of `points` with keep(i) true, as
/// indices into `points`, asking keep() only of the points it is about to pick (and of those
/// before the first kept one): when few of many points are picked, most points are never
/// tested. The same picks as sampling the kept points alone, when at least `count` distinct
/// points are kept; otherwise (or if a point is not finite) nullopt, and the kept points must be
/// sampled directly.
std::optional<std::vector<std::size_t>> farthest_point_sampling_of_kept(
    const std::vector<Eigen::Vector3d>& points, std::size_t count,
    const std::function<bool(std::size_t)>& keep);

/// farthest_point_sampling(remove_isolated_points(cloud, pixel, camera, radius, min_neighbours)
/// .points, count) as indices into `cloud`: the same picks, but the isolated-point test runs
/// for the points the sampling is about to pick, and on the other thread for the rest in their
/// order until the sampling ends, instead of for every point first. nullopt where the pixel
/// form does not apply or farthest_point_sampling_of_kept cannot answer (then filter, and
/// sample the kept points).
std::optional<std::vector<std::size_t>> farthest_non_isolated_points(
    const PointCloud& cloud, const std::vector<std::uint32_t>& pixel, const PinholeCamera& camera,
    double radius, int min_neighbours, std::size_t count);

/// Copy of the cloud keeping only the points at `indices`.
PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices);

}  // namespace posetriage::core::geometry
