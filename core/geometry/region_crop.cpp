#include "core/geometry/region_crop.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "core/parallel.hpp"

namespace posetriage::core::geometry {

namespace {

// Strictly inside the region, for camera-frame points; the world height first: most of a frame
// is table or background and fails it.
class RegionTest {
 public:
  RegionTest(const Eigen::Isometry3d& T_world_cam, const CropRegion& region)
      : R_(T_world_cam.linear()),
        t_(T_world_cam.translation()),
        region_(region),
        radius_sq_(region.radius * region.radius) {}

  bool inside(const Eigen::Vector3d& p) const {
    const double z = R_(2, 0) * p.x() + R_(2, 1) * p.y() + R_(2, 2) * p.z() + t_.z();
    if (!(z > region_.z_min && z < region_.z_max)) return false;
    const double dx =
        R_(0, 0) * p.x() + R_(0, 1) * p.y() + R_(0, 2) * p.z() + t_.x() - region_.centre.x();
    const double dy =
        R_(1, 0) * p.x() + R_(1, 1) * p.y() + R_(1, 2) * p.z() + t_.y() - region_.centre.y();
    return dx * dx + dy * dy < radius_sq_;
  }

 private:
  Eigen::Matrix3d R_;
  Eigen::Vector3d t_;
  CropRegion region_;
  double radius_sq_;
};

// Pixel bounds [u0, u1) x [v0, v1) that hold the projection of every point of the region.
struct PixelRect {
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
};

PixelRect region_pixels(const PinholeCamera& camera, const Eigen::Isometry3d& T_world_cam,
                        const CropRegion& region) {
  const PixelRect whole{0, camera.width, 0, camera.height};
  if (!(region.radius > 0.0) || !(region.z_max > region.z_min)) return {};
  // A point on a pixel's ray projects onto that pixel, and the projection of the region's
  // bounding box (convex, in front of the camera) is the hull of its corners' projections.
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d world(region.centre.x() + (corner & 1 ? region.radius : -region.radius),
                                region.centre.y() + (corner & 2 ? region.radius : -region.radius),
                                corner & 4 ? region.z_max : region.z_min);
    const Eigen::Vector3d p = T_cam_world * world;
    if (!(p.z() > 1e-6)) return whole;  // behind or on the camera's plane: no bounded image
    const double u = camera.fx * p.x() / p.z() + camera.cx;
    const double v = camera.fy * p.y() / p.z() + camera.cy;
    u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
  }
  if (!std::isfinite(u_lo + u_hi + v_lo + v_hi)) return whole;
  // One pixel of margin for rounding in the back-projection and the projection.
  const auto clamp = [](double x, int hi) {
    return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(hi)));
  };
  PixelRect r;
  r.u0 = clamp(std::floor(u_lo) - 1.0, camera.width);
  r.u1 = clamp(std::ceil(u_hi) + 2.0, camera.width);
  r.v0 = clamp(std::floor(v_lo) - 1.0, camera.height);
  r.v1 = clamp(std::ceil(v_hi) + 2.0, camera.height);
  return r;
}

}  // namespace

PointCloud crop_to_region(const PointCloud& cloud, const Eigen::Isometry3d& T_world_cam,
                          const CropRegion& region) {
  PointCloud cropped;
  const RegionTest test(T_world_cam, region);
  for (const Eigen::Vector3d& p_cam : cloud.points) {
    if (test.inside(p_cam)) cropped.points.push_back(p_cam);
  }
  return cropped;
}

DepthCrop crop_depth_to_region(const DepthImage& depth, const PinholeCamera& camera,
                               const Eigen::Isometry3d& T_world_cam, const CropRegion& region) {
  assert(depth.width == camera.width && depth.height == camera.height);
  DepthCrop crop;
  const RegionTest test(T_world_cam, region);
  const PixelRect rect = region_pixels(camera, T_world_cam, region);
  if (rect.u1 <= rect.u0 || rect.v1 <= rect.v0) return crop;
  // A pixel's world height and offset from the axis are linear in its depth along the ray:
  // h = z (a_u + b_v) + t_z with per-column and per-row terms. Rounded differently from the
  // exact test, so they only reject pixels clearly outside (by more than kMargin, far above
  // the rounding of either); the rest are back-projected and tested exactly.
  constexpr double kMargin = 1e-7;  // m
  const Eigen::Matrix3d& R = T_world_cam.linear();
  const Eigen::Vector3d& t = T_world_cam.translation();
  const std::size_t columns = static_cast<std::size_t>(rect.u1 - rect.u0);
  std::vector<double> ray_x(3 * columns);  // per column: the x term of world x, y, z
  for (int u = rect.u0; u < rect.u1; ++u) {
    const double a = (u - camera.cx) / camera.fx;
    for (int k = 0; k < 3; ++k) ray_x[3 * (u - rect.u0) + k] = R(k, 0) * a;
  }
  const double radius_out = region.radius + kMargin;
  // Bands of rows cut apart (parallel_for), joined in row order: the points in the order of one
  // pass over the image.
  constexpr int kBandRows = 16;
  const int bands = (rect.v1 - rect.v0 + kBandRows - 1) / kBandRows;
  std::vector<DepthCrop> band(static_cast<std::size_t>(bands));
  parallel_for(band.size(), [&](std::size_t k) {
    DepthCrop& out = band[k];
    const int v0 = rect.v0 + static_cast<int>(k) * kBandRows;
    for (int v = v0; v < std::min(rect.v1, v0 + kBandRows); ++v) {
      const double b = (v - camera.cy) / camera.fy;
      const double row[3] = {R(0, 1) * b + R(0, 2), R(1, 1) * b + R(1, 2), R(2, 1) * b + R(2, 2)};
      const float* line = depth.depth.data() + static_cast<std::size_t>(v) * depth.width;
      for (int u = rect.u0; u < rect.u1; ++u) {
        const double z = line[u];
        if (!(z > 0.0)) continue;
        const double* rx = &ray_x[3 * (u - rect.u0)];
        const double h = z * (rx[2] + row[2]) + t.z();
        if (!(h > region.z_min - kMargin && h < region.z_max + kMargin)) continue;
        const double dx = z * (rx[0] + row[0]) + t.x() - region.centre.x();
        const double dy = z * (rx[1] + row[1]) + t.y() - region.centre.y();
        if (!(std::abs(dx) < radius_out && std::abs(dy) < radius_out)) continue;
        // As back_project computes it, so the coordinates are the same to the last bit.
        const Eigen::Vector3d p((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy,
                                z);
        if (!test.inside(p)) continue;
        out.cloud.points.push_back(p);
        out.pixel.push_back(static_cast<std::uint32_t>(v) *
                                static_cast<std::uint32_t>(depth.width) +
                            static_cast<std::uint32_t>(u));
      }
    }
  });
  std::size_t total = 0;
  for (const DepthCrop& b : band) total += b.pixel.size();
  crop.cloud.points.reserve(total);
  crop.pixel.reserve(total);
  for (const DepthCrop& b : band) {
    crop.cloud.points.insert(crop.cloud.points.end(), b.cloud.points.begin(), b.cloud.points.end());
    crop.pixel.insert(crop.pixel.end(), b.pixel.begin(), b.pixel.end());
  }
  return crop;
}

}  // namespace posetriage::core::geometry
