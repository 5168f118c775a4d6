#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry/camera.hpp"

namespace posetriage::sim {

/// What is left of a real stereo unit's calibration error after rectification: where each
/// pixel of the rectified right IR image really looks, relative to where the matcher assumes it
/// looks. A unit is calibrated once, so the field is fixed per unit (drawn from its seed) and
/// smooth over the image: it is a random mix of the displacements that small errors of the
/// right camera's calibration leave behind (principal point, roll, pitch and yaw to second
/// order, focal length, radial distortion), scaled to a given RMS over the image.
/// The horizontal part adds to every disparity (a depth bias that grows with z^2); the vertical
/// part misaligns the rows that the matcher compares, which makes matching noisier.
struct RectificationResidual {
  int width = 0;
  int height = 0;
  std::vector<float> dx;  ///< px, row-major: the right image's pixel (u, v) sees (u + dx, v + dy)
  std::vector<float> dy;  ///< px, row-major

  bool empty() const { return dx.empty(); }
};

/// The residual of camera unit `unit_seed` for the right IR camera `camera`: RMS over the whole
/// image `rms_x` (horizontal) and `rms_y` (vertical), px. Empty when both are 0. Depends only on
/// its arguments.
RectificationResidual rectification_residual(const core::geometry::PinholeCamera& camera,
                                             double rms_x, double rms_y, std::uint64_t unit_seed);

}  // namespace posetriage::sim
