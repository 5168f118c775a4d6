#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>

#include "core/geometry/camera.hpp"

namespace posetriage::experiments::io {

/// Smallest and largest valid depth of an image (m); (1e9, 0) if it has none.
inline std::pair<float, float> depth_range(const core::geometry::DepthImage& depth) {
  float lo = 1e9f, hi = 0.0f;
  for (float z : depth.depth) {
    if (z > 0.0f) lo = std::min(lo, z), hi = std::max(hi, z);
  }
  return {lo, hi};
}

/// The preview colour of depth z on the scale [lo, hi], for people: near is yellow, far is
/// blue; pixels without depth are left as they are.
inline void colour_depth(float z, float lo, float hi, std::uint8_t* rgb) {
  if (!(z > 0.0f)) return;
  const double t = hi > lo ? std::clamp((z - lo) / (hi - lo), 0.0f, 1.0f) : 0.0;
  rgb[0] = static_cast<std::uint8_t>(255 * (1.0 - t));
  rgb[1] = static_cast<std::uint8_t>(255 * (1.0 - 0.6 * t));
  rgb[2] = static_cast<std::uint8_t>(255 * t);
}

}  // namespace posetriage::experiments::io
