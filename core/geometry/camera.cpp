#include "core/geometry/camera.hpp"

#include <cassert>

namespace posetriage::core::geometry {

PointCloud back_project(const DepthImage& image, const PinholeCamera& camera, int stride) {
  assert(stride >= 1 && image.width == camera.width && image.height == camera.height);
  PointCloud cloud;
  for (int v = 0; v < image.height; v += stride) {
    for (int u = 0; u < image.width; u += stride) {
      const double z = image.at(u, v);
      if (!(z > 0.0)) continue;
      cloud.points.emplace_back((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy,
                                z);
    }
  }
  return cloud;
}

}  // namespace posetriage::core::geometry
