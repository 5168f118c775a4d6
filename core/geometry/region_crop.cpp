#include "core/geometry/region_crop.hpp"

#include <cmath>

namespace posetriage::core::geometry {

PointCloud crop_to_region(const PointCloud& cloud, const Eigen::Isometry3d& T_world_cam,
                          const CropRegion& region) {
  PointCloud cropped;
  const double radius_sq = region.radius * region.radius;
  // The world height first: most of a frame is table or background and fails it.
  const Eigen::Matrix3d& R = T_world_cam.linear();
  const Eigen::Vector3d& t = T_world_cam.translation();
  for (const Eigen::Vector3d& p_cam : cloud.points) {
    const double z = R(2, 0) * p_cam.x() + R(2, 1) * p_cam.y() + R(2, 2) * p_cam.z() + t.z();
    if (!(z > region.z_min && z < region.z_max)) continue;
    const double dx =
        R(0, 0) * p_cam.x() + R(0, 1) * p_cam.y() + R(0, 2) * p_cam.z() + t.x() - region.centre.x();
    const double dy =
        R(1, 0) * p_cam.x() + R(1, 1) * p_cam.y() + R(1, 2) * p_cam.z() + t.y() - region.centre.y();
    if (dx * dx + dy * dy < radius_sq) cropped.points.push_back(p_cam);
  }
  return cropped;
}

}  // namespace posetriage::core::geometry
