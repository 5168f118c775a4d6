#include "core/geometry/region_crop.hpp"

#include <cmath>

namespace posetriage::core {

PointCloud crop_to_region(const PointCloud& cloud, const Eigen::Isometry3d& T_world_cam,
                          const CropRegion& region) {
  PointCloud cropped;
  const double radius_sq = region.radius * region.radius;
  for (const Eigen::Vector3d& p_cam : cloud.points) {
    const Eigen::Vector3d p = T_world_cam * p_cam;
    const double dx = p.x() - region.centre.x(), dy = p.y() - region.centre.y();
    if (p.z() > region.z_min && p.z() < region.z_max && dx * dx + dy * dy < radius_sq)
      cropped.points.push_back(p_cam);
  }
  return cropped;
}

}  // namespace posetriage::core
