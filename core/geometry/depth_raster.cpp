#include "core/geometry/depth_raster.hpp"

#include <algorithm>
#include <cmath>

namespace posetriage::core::geometry {

DepthImage render_depth(const TriangleMesh& mesh, const Eigen::Isometry3d& T_cam_mesh,
                        const PinholeCamera& camera, double near) {
  DepthImage image;
  image.width = camera.width;
  image.height = camera.height;
  image.depth.assign(static_cast<std::size_t>(camera.width) * camera.height, 0.0f);

  for (const auto& t : mesh.triangles) {
    // Camera-frame vertices and their pixel projections.
    Eigen::Vector3d p[3];
    Eigen::Vector2d px[3];
    bool in_front = true;
    for (int i = 0; i < 3; ++i) {
      p[i] = T_cam_mesh * mesh.vertices[t[i]];
      in_front = in_front && p[i].z() > near;
      px[i] = {camera.fx * p[i].x() / p[i].z() + camera.cx,
               camera.fy * p[i].y() / p[i].z() + camera.cy};
    }
    if (!in_front) continue;
    const double area =
        (px[1] - px[0]).x() * (px[2] - px[0]).y() - (px[1] - px[0]).y() * (px[2] - px[0]).x();
    if (std::abs(area) < 1e-12) continue;

    // Pixel centres inside the triangle's bounding box.
    const int u0 =
        std::max(0, static_cast<int>(std::floor(std::min({px[0].x(), px[1].x(), px[2].x()}))));
    const int u1 = std::min(
        camera.width - 1, static_cast<int>(std::ceil(std::max({px[0].x(), px[1].x(), px[2].x()}))));
    const int v0 =
        std::max(0, static_cast<int>(std::floor(std::min({px[0].y(), px[1].y(), px[2].y()}))));
    const int v1 =
        std::min(camera.height - 1,
                 static_cast<int>(std::ceil(std::max({px[0].y(), px[1].y(), px[2].y()}))));
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        // Screen-space barycentrics; 1/z is linear in screen space (perspective-correct depth).
        const Eigen::Vector2d q(u, v);
        const auto edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / area;
        };
        const double w0 = edge(px[1], px[2]), w1 = edge(px[2], px[0]), w2 = edge(px[0], px[1]);
        if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
        const double z = 1.0 / (w0 / p[0].z() + w1 / p[1].z() + w2 / p[2].z());
        float& d = image.depth[static_cast<std::size_t>(v) * camera.width + u];
        if (d == 0.0f || z < d) d = static_cast<float>(z);
      }
    }
  }
  return image;
}

}  // namespace posetriage::core::geometry
