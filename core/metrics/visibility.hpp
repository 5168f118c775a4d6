#pragma once

// Whether a pose estimate agrees with what the camera saw along its rays: a model point placed by
// the estimate where the camera measured something farther away lies in space the camera saw
// through, so the object cannot be there. The alignment metrics compare the model with the
// measured points only; this test also uses the free space in front of them, which tells apart
// an estimate that slid along an occluded or featureless length into space the camera saw empty.

#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "core/geometry/camera.hpp"

namespace posetriage::core::metrics {

/// Model points against one depth image.
struct Visibility {
  std::size_t measured = 0;      ///< points in front of the camera whose pixel has a depth
  std::size_t seen_through = 0;  ///< of them, with the depth farther than the point by > tolerance
  std::size_t occluded = 0;      ///< of them, with the depth nearer by > tolerance (something in
                                 ///< front, or the model's own near side for its far points)
  /// Of `measured`, the points on the model's near side (within twice the tolerance of its
  /// nearest point in their 16 x 16 pixel cell), and of these the occluded ones: what something in
  /// front of the object hides, as opposed to the model's far side that the object hides itself.
  std::size_t near_side = 0, near_side_occluded = 0;
  /// seen_through / measured; 0 when no point has a measurement.
  double seen_through_fraction() const {
    return measured == 0 ? 0.0 : static_cast<double>(seen_through) / static_cast<double>(measured);
  }
  /// near_side_occluded / near_side; 0 when no point is on the near side.
  double occluded_fraction() const {
    return near_side == 0
               ? 0.0
               : static_cast<double>(near_side_occluded) / static_cast<double>(near_side);
  }
};

/// Projects `model` (object frame), placed in the camera frame by T_cam_model, into `depth`
/// through `camera` (each point to the pixel it falls in) and compares each point's depth with
/// the measurement there. `tolerance` (m, > 0) absorbs sensor noise and small pose errors. A
/// depth image of another size than the camera's measures nothing.
Visibility visibility(const std::vector<Eigen::Vector3d>& model,
                      const Eigen::Isometry3d& T_cam_model, const geometry::DepthImage& depth,
                      const geometry::PinholeCamera& camera, double tolerance);

}  // namespace posetriage::core::metrics
