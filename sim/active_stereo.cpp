#include "sim/active_stereo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/timing.hpp"
#include "sim/depth_sensor.hpp"
#include "sim/parallel.hpp"
#include "sim/random.hpp"
#include "sim/stereo_rectification.hpp"

namespace posetriage::sim {

namespace {

using core::ms_since;

// The projector's dot pattern: a fixed random binary image (the same for every frame, like
// the diffractive element of a real projector).
std::vector<float> make_dot_pattern(int width, int height, double density) {
  PixelRng rng(0x5eedd075ULL);
  std::vector<float> dots(static_cast<std::size_t>(width) * height);
  for (float& p : dots) p = rng.uniform() < density ? 1.0f : 0.0f;
  // Each dot is a small blob, not a hard pixel: 3 x 3 binomial blur.
  std::vector<float> pattern(dots.size(), 0.0f);
  const float weight[3] = {0.25f, 0.5f, 0.25f};
  for (int v = 1; v + 1 < height; ++v) {
    for (int u = 1; u + 1 < width; ++u) {
      float sum = 0.0f;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          sum += weight[du + 1] * weight[dv + 1] *
                 dots[static_cast<std::size_t>(v + dv) * width + u + du];
        }
      }
      pattern[static_cast<std::size_t>(v) * width + u] = 4.0f * sum;  // a lone dot peaks at 1
    }
  }
  return pattern;
}

// The pattern of the last size and density asked for on this thread: it only depends on them.
const std::vector<float>& dot_pattern(int width, int height, double density) {
  struct Cached {
    int width = 0, height = 0;
    double density = 0.0;
    std::vector<float> pattern;
  };
  thread_local Cached cached;
  if (cached.width != width || cached.height != height || cached.density != density) {
    cached.pattern = make_dot_pattern(width, height, density);
    cached.width = width;
    cached.height = height;
    cached.density = density;
  }
  return cached.pattern;
}

// The residual of the last unit and IR camera asked for on this thread: it is fixed per unit.
const RectificationResidual& unit_residual(const core::geometry::PinholeCamera& K,
                                           const StereoSensorConfig& config) {
  struct Cached {
    core::geometry::PinholeCamera K;
    double rms_x = -1.0, rms_y = -1.0;
    std::uint64_t unit = 0;
    RectificationResidual residual;
  };
  thread_local Cached cached;
  const bool same = cached.K.width == K.width && cached.K.height == K.height &&
                    cached.K.fx == K.fx && cached.K.fy == K.fy && cached.K.cx == K.cx &&
                    cached.K.cy == K.cy && cached.rms_x == config.rectification_x &&
                    cached.rms_y == config.rectification_y && cached.unit == config.unit_seed;
  if (!same) {
    cached.residual =
        rectification_residual(K, config.rectification_x, config.rectification_y, config.unit_seed);
    cached.K = K;
    cached.rms_x = config.rectification_x;
    cached.rms_y = config.rectification_y;
    cached.unit = config.unit_seed;
  }
  return cached.residual;
}

// The pattern as one IR pixel records it: the bilinear interpolant of the projector's pixels
// (continuous, as light is), integrated over the pixel's footprint, about one projector pixel
// wide since both share focal length and resolution. The box integral of a bilinear interpolant
// is the quadratic B-spline of the samples: three weights per axis, round the nearest sample.
// Sampling the interpolant at the pixel centre instead aliases the dots, and makes the matched
// disparity lock to the dots' phase (-0.2 px at 0.5 m).
double sample(const std::vector<float>& pattern, int width, int height, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x + 0.5)), y0 = static_cast<int>(std::floor(y + 0.5));
  if (x0 < 1 || y0 < 1 || x0 + 1 >= width || y0 + 1 >= height) return 0.0;
  const double tx = x - x0, ty = y - y0;
  const double wx[3] = {0.5 * (0.5 - tx) * (0.5 - tx), 0.75 - tx * tx,
                        0.5 * (0.5 + tx) * (0.5 + tx)};
  const double wy[3] = {0.5 * (0.5 - ty) * (0.5 - ty), 0.75 - ty * ty,
                        0.5 * (0.5 + ty) * (0.5 + ty)};
  double sum = 0.0;
  for (int j = 0; j < 3; ++j) {
    const float* row = &pattern[static_cast<std::size_t>(y0 - 1 + j) * width + x0 - 1];
    sum += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2]);
  }
  return sum;
}

// Infrared image of one IR camera: at each pixel the surface point it sees, lit by the
// projector where the projector sees that point (its own depth image gives the shadows):
// I = albedo (ambient + power * dot * cos(incidence) / d^2), then speckle and thermal noise.
// `residual` (may be null) is where the pixels really look: pixel (u, v) sees the ray through
// (u + dx, v + dy), at the depth rendered for (u, v) (the offsets are a fraction of a pixel).
GrayImage infrared(const LabeledView& view, const LabeledView& projector,
                   const std::vector<float>& pattern, const StereoSensorConfig& config,
                   PixelRng& rng, const std::function<int(const Eigen::Vector3d&)>& reflective,
                   const Eigen::Isometry3d& T_object_view, const RectificationResidual* residual) {
  const core::geometry::PinholeCamera& K = view.camera;
  const Eigen::Isometry3d T_projector_view = projector.T_world_cam.inverse() * view.T_world_cam;
  const std::vector<float> cos_view = incidence_cosines(view.depth, K);
  const bool speckled = config.speckle_sigma > 0.0;
  GrayImage image{K.width, K.height,
                  std::vector<std::uint8_t>(static_cast<std::size_t>(K.width) * K.height)};
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      const double z = view.depth.depth[i];
      double intensity = 0.0;
      if (z > 0.0) {
        const double ru = residual ? u + residual->dx[i] : u,
                     rv = residual ? v + residual->dy[i] : v;
        const Eigen::Vector3d p_view((ru - K.cx) * z / K.fx, (rv - K.cy) * z / K.fy, z);
        const Eigen::Vector3d p = T_projector_view * p_view;
        double lit = 0.0;
        const double px = K.fx * p.x() / p.z() + K.cx, py = K.fy * p.y() / p.z() + K.cy;
        const int pu = static_cast<int>(std::floor(px + 0.5)),
                  pv = static_cast<int>(std::floor(py + 0.5));
        if (p.z() > 0.0 && pu >= 0 && pv >= 0 && pu < K.width && pv < K.height) {
          // Lit only where the projector sees this very point (else it is in the projector's
          // shadow).
          const float zp = projector.depth.depth[static_cast<std::size_t>(pv) * K.width + pu];
          if (zp > 0.0f && std::abs(zp - p.z()) < 0.01 + 0.01 * p.z()) {
            // The view's own incidence angle stands in for the projector's (they are centimetres
            // apart).
            const double c = std::isnan(cos_view[i]) ? 1.0 : cos_view[i];
            lit = config.projector_power * sample(pattern, K.width, K.height, px, py) * c /
                  p.squaredNorm();
          }
        }
        intensity = config.albedo * (config.ambient + lit);
        // Reflective target surface: the dots are scattered away, or the projector is mirrored
        // straight into the camera.
        const int mode =
            reflective && view.object_id[i] == 1 ? reflective(T_object_view * p_view) : 0;
        if (mode == 1) intensity = config.albedo * (config.ambient + 0.05 * lit);
        if (mode == 2) intensity = 255.0;
      }
      // Speckle with mean 1 and standard deviation speckle_sigma. A Gamma(k, 1/k) law with
      // k = 1/sigma^2 ~ 1,400 is indistinguishable from this normal one at sigma = 0.027.
      const double speckle =
          speckled ? std::max(0.0, 1.0 + config.speckle_sigma * rng.normal()) : 1.0;
      const double value = intensity * speckle + config.thermal_sigma * rng.normal();
      image.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
  return image;
}

}  // namespace

void validate(const StereoSensorConfig& c) {
  const auto require = [](bool ok, const std::string& key, const std::string& message) {
    if (!ok) throw core::InputError("stereo." + key, message);
  };
  require(c.pattern_density > 0.0 && c.pattern_density < 1.0, "pattern_density",
          "must be in (0, 1)");
  require(c.projector_power > 0.0, "projector_power", "must be > 0");
  require(c.ambient >= 0.0, "ambient", "must be >= 0");
  require(c.min_signal >= 0.0, "min_signal", "must be >= 0");
  require(c.albedo > 0.0 && c.albedo <= 1.0, "albedo", "must be in (0, 1]");
  require(c.speckle_sigma >= 0.0 && c.thermal_sigma >= 0.0, "speckle_sigma",
          "noise sigmas must be >= 0");
  require(c.min_depth > 0.0 && c.max_depth > c.min_depth, "max_depth", "must be > min_depth > 0");
  // Beyond a couple of pixels the residual is no longer a residual, and no longer small next to
  // the pixel that the rendered depth stands for.
  require(c.rectification_x >= 0.0 && c.rectification_x <= 2.0, "rectification_x",
          "must be in [0, 2] px");
  require(c.rectification_y >= 0.0 && c.rectification_y <= 2.0, "rectification_y",
          "must be in [0, 2] px");
  validate(c.matcher);
}

StereoPreset stereo_preset(const std::string& name) {
  if (name == "fast") return {name, 640, 360, 460.0, 0.0545};
  if (name == "d415") return {name, 1280, 720, 920.0, 0.0545};
  if (name == "d435") return {name, 848, 480, 430.0, 0.050};
  throw core::InputError("stereo.preset", "must be fast, d415 or d435, got '" + name + "'");
}

StereoFrame stereo_depth(SimWorld& world, const core::geometry::PinholeCamera& camera,
                         const StereoSensorConfig& config, std::uint64_t seed,
                         const std::function<int(const Eigen::Vector3d&)>& reflective) {
  StereoFrame frame;
  auto start = std::chrono::steady_clock::now();
  const scenes::CameraSpec& spec = world.spec().camera;
  // Object ids are needed only to find the reflective target.
  const bool labels = static_cast<bool>(reflective);
  const LabeledView left =
      world.render_camera(scenes::kIrLeftName, spec.ir_width, spec.ir_height, false, true, labels);
  const LabeledView right =
      world.render_camera(scenes::kIrRightName, spec.ir_width, spec.ir_height, false, true, labels);
  const LabeledView projector = world.render_camera(scenes::kIrProjectorName, spec.ir_width,
                                                    spec.ir_height, false, true, false);
  frame.render_ms = ms_since(start);

  start = std::chrono::steady_clock::now();
  const std::vector<float>& pattern =
      dot_pattern(spec.ir_width, spec.ir_height, config.pattern_density);
  const bool has_target = std::any_of(world.spec().objects.begin(), world.spec().objects.end(),
                                      [](const scenes::PlacedObject& o) { return o.id == 1; });
  const Eigen::Isometry3d T_object_world =
      has_target ? world.T_world_object(1).inverse() : Eigen::Isometry3d::Identity();
  // The right camera's rectification residual: one field per camera unit. It acts on the IR
  // image, not on depth, so that the matcher meets it as a real unit's matcher does.
  const RectificationResidual& residual = unit_residual(right.camera, config);
  // The two IR images draw from streams of their own, so they can be made side by side.
  parallel_bands(config.matcher.threads, 2, [&](int begin, int end, int) {
    for (int camera = begin; camera < end; ++camera) {
      const LabeledView& view = camera == 0 ? left : right;
      PixelRng rng(seed ^ (camera == 0 ? 0x1eULL : 0x2eULL));
      (camera == 0 ? frame.left : frame.right) = infrared(
          view, projector, pattern, config, rng, reflective, T_object_world * view.T_world_cam,
          camera == 1 && !residual.empty() ? &residual : nullptr);
    }
  });
  frame.infrared_ms = ms_since(start);

  start = std::chrono::steady_clock::now();
  thread_local StereoMatcher matcher(config.matcher);
  matcher.set_config(config.matcher);
  std::vector<float> disparity = matcher.match(frame.left, frame.right);
  frame.match_ms = ms_since(start);
  start = std::chrono::steady_clock::now();

  // Where the left image holds no light (no surface, or deep shadow) the match is noise: a
  // sensor rejects it. Mean brightness over 7 x 7 from an integral image.
  {
    const int w = frame.left.width, h = frame.left.height, r = 3;
    std::vector<double> integral(static_cast<std::size_t>(w + 1) * (h + 1), 0.0);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        integral[static_cast<std::size_t>(v + 1) * (w + 1) + u + 1] =
            frame.left.at(u, v) + integral[static_cast<std::size_t>(v) * (w + 1) + u + 1] +
            integral[static_cast<std::size_t>(v + 1) * (w + 1) + u] -
            integral[static_cast<std::size_t>(v) * (w + 1) + u];
      }
    }
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const int u0 = std::max(0, u - r), u1 = std::min(w, u + r + 1), v0 = std::max(0, v - r),
                  v1 = std::min(h, v + r + 1);
        const double sum = integral[static_cast<std::size_t>(v1) * (w + 1) + u1] -
                           integral[static_cast<std::size_t>(v0) * (w + 1) + u1] -
                           integral[static_cast<std::size_t>(v1) * (w + 1) + u0] +
                           integral[static_cast<std::size_t>(v0) * (w + 1) + u0];
        if (sum / ((u1 - u0) * (v1 - v0)) < config.min_signal)
          disparity[static_cast<std::size_t>(v) * w + u] = 0.0f;
      }
    }
  }

  // Depth z = f b / d in the left IR camera, then resampled into the depth camera: both share
  // the optical centre and orientation, so each depth pixel's ray meets one IR pixel.
  const core::geometry::PinholeCamera& K_ir = left.camera;
  frame.depth.width = camera.width;
  frame.depth.height = camera.height;
  frame.depth.depth.assign(static_cast<std::size_t>(camera.width) * camera.height, 0.0f);
  const double fb = K_ir.fx * spec.ir_baseline;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const int iu =
          static_cast<int>(std::floor(K_ir.fx * (u - camera.cx) / camera.fx + K_ir.cx + 0.5));
      const int iv =
          static_cast<int>(std::floor(K_ir.fy * (v - camera.cy) / camera.fy + K_ir.cy + 0.5));
      if (iu < 0 || iv < 0 || iu >= K_ir.width || iv >= K_ir.height) continue;
      const float d = disparity[static_cast<std::size_t>(iv) * K_ir.width + iu];
      if (!(d > 0.0f)) continue;
      const double z = fb / d;
      if (z >= config.min_depth && z <= config.max_depth) {
        frame.depth.depth[static_cast<std::size_t>(v) * camera.width + u] = static_cast<float>(z);
      }
    }
  }
  frame.depth_ms = ms_since(start);
  return frame;
}

}  // namespace posetriage::sim
