#include "sim/stereo_rectification.hpp"

#include <array>
#include <cmath>

#include "sim/random.hpp"

namespace posetriage::sim {

namespace {

// The displacement (normalised image units) that a unit error of one calibration parameter of
// the right camera leaves at the normalised image point (x, y), for small errors:
// principal point x and y, pitch a, yaw b and roll c of the camera
// (dx = b (1 + x^2) - a x y - c y, dy = -a (1 + y^2) + b x y + c x), focal length (x, y) and the
// first radial distortion coefficient r^2 (x, y).
constexpr int kParameters = 7;

std::array<double, 2> basis(int parameter, double x, double y) {
  const double r2 = x * x + y * y;
  switch (parameter) {
    case 0:
      return {1.0, 0.0};
    case 1:
      return {0.0, 1.0};
    case 2:
      return {-x * y, -(1.0 + y * y)};
    case 3:
      return {1.0 + x * x, x * y};
    case 4:
      return {-y, x};
    case 5:
      return {x, y};
    default:
      return {r2 * x, r2 * y};
  }
}

}  // namespace

RectificationResidual rectification_residual(const core::geometry::PinholeCamera& camera,
                                             double rms_x, double rms_y, std::uint64_t unit_seed) {
  RectificationResidual field;
  if (!(rms_x > 0.0) && !(rms_y > 0.0)) return field;
  const int w = camera.width, h = camera.height;
  const auto normalised = [&](int u, int v) {
    return std::array<double, 2>{(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy};
  };

  // Each parameter error is drawn from a normal law whose spread makes its displacement field
  // equally large over the image, so that no shape dominates by construction.
  PixelRng rng(unit_seed ^ 0x7ec71f1ca7105ULL);
  std::array<double, kParameters> weight{};
  for (int p = 0; p < kParameters; ++p) {
    double sum = 0.0;
    int n = 0;
    for (int v = 0; v < h; v += 8) {
      for (int u = 0; u < w; u += 8, ++n) {
        const auto [x, y] = normalised(u, v);
        const auto b = basis(p, x, y);
        sum += b[0] * b[0] + b[1] * b[1];
      }
    }
    weight[p] = rng.normal() / std::sqrt(sum / n);
  }

  // The field, then each axis scaled to its RMS over the image.
  field.width = w;
  field.height = h;
  field.dx.resize(static_cast<std::size_t>(w) * h);
  field.dy.resize(field.dx.size());
  double sum_x = 0.0, sum_y = 0.0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto [x, y] = normalised(u, v);
      double dx = 0.0, dy = 0.0;
      for (int p = 0; p < kParameters; ++p) {
        const auto b = basis(p, x, y);
        dx += weight[p] * b[0];
        dy += weight[p] * b[1];
      }
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      field.dx[i] = static_cast<float>(dx);
      field.dy[i] = static_cast<float>(dy);
      sum_x += dx * dx;
      sum_y += dy * dy;
    }
  }
  const double n = static_cast<double>(field.dx.size());
  const double scale_x = sum_x > 0.0 ? rms_x / std::sqrt(sum_x / n) : 0.0;
  const double scale_y = sum_y > 0.0 ? rms_y / std::sqrt(sum_y / n) : 0.0;
  for (std::size_t i = 0; i < field.dx.size(); ++i) {
    field.dx[i] = static_cast<float>(scale_x * field.dx[i]);
    field.dy[i] = static_cast<float>(scale_y * field.dy[i]);
  }
  return field;
}

}  // namespace posetriage::sim
