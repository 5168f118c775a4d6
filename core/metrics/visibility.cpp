#include "core/metrics/visibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace posetriage::core::metrics {

Visibility visibility(const std::vector<Eigen::Vector3d>& model,
                      const Eigen::Isometry3d& T_cam_model, const geometry::DepthImage& depth,
                      const geometry::PinholeCamera& camera, double tolerance) {
  Visibility v;
  if (depth.width != camera.width || depth.height != camera.height ||
      depth.depth.size() != static_cast<std::size_t>(depth.width) * depth.height) {
    return v;  // no image for this camera: nothing measured
  }
  // Each point's pixel and depth; the model's own near side per cell of kCell x kCell pixels
  // (its nearest point there), so that the far side, hidden by the object itself, is told apart
  // from what something else hides.
  constexpr int kCell = 16;
  struct Projected {
    int u, w;
    double z;
  };
  std::vector<Projected> projected;
  projected.reserve(model.size());
  int u_lo = depth.width, u_hi = -1, w_lo = depth.height, w_hi = -1;
  for (const Eigen::Vector3d& p_model : model) {
    const Eigen::Vector3d p = T_cam_model * p_model;
    if (!(p.z() > 0.0)) continue;
    const double u = std::floor(camera.fx * p.x() / p.z() + camera.cx + 0.5);
    const double w = std::floor(camera.fy * p.y() / p.z() + camera.cy + 0.5);
    if (!(u >= 0.0 && u < depth.width && w >= 0.0 && w < depth.height)) continue;
    projected.push_back({static_cast<int>(u), static_cast<int>(w), p.z()});
    u_lo = std::min(u_lo, projected.back().u), u_hi = std::max(u_hi, projected.back().u);
    w_lo = std::min(w_lo, projected.back().w), w_hi = std::max(w_hi, projected.back().w);
  }
  if (projected.empty()) return v;
  const int cells_u = (u_hi - u_lo) / kCell + 1, cells_w = (w_hi - w_lo) / kCell + 1;
  std::vector<double> nearest(static_cast<std::size_t>(cells_u) * cells_w,
                              std::numeric_limits<double>::infinity());
  const auto cell = [&](const Projected& q) -> double& {
    return nearest[static_cast<std::size_t>((q.w - w_lo) / kCell) * cells_u + (q.u - u_lo) / kCell];
  };
  for (const Projected& q : projected) cell(q) = std::min(cell(q), q.z);
  for (const Projected& q : projected) {
    const double measured = depth.at(q.u, q.w);
    if (!(measured > 0.0) || !std::isfinite(measured)) continue;
    ++v.measured;
    const bool near_side = q.z <= cell(q) + 2.0 * tolerance;
    v.near_side += near_side;
    if (measured > q.z + tolerance) {
      ++v.seen_through;
    } else if (measured < q.z - tolerance) {
      ++v.occluded;
      v.near_side_occluded += near_side;
    }
  }
  return v;
}

}  // namespace posetriage::core::metrics
