#include "sim/depth_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "sim/random.hpp"

namespace posetriage::sim {

namespace {

// Stream numbers of the stages' generators.
enum Stage : std::uint64_t { kLateral = 1, kAxial, kFlying, kDropout };

PixelRng stage_rng(std::uint64_t seed, Stage stage) {
  return PixelRng(seed ^ (0xa5a5a5a5ULL * stage));
}

// Where no normal could be estimated (a lone pixel) the angle-dependent terms are left out.
double known(float theta) { return std::isnan(theta) ? 0.0 : theta; }

// Keeps theta away from pi/2, where the formulas diverge.
double clamp_angle(double theta) { return std::min(theta, 1.5); }

void require(bool ok, const std::string& key, const std::string& message, double value) {
  if (ok) return;
  std::ostringstream os;
  os << message << ", got " << value;
  throw core::InputError("sensor." + key, os.str());
}

}  // namespace

double axial_sigma(double z, double theta) {
  theta = clamp_angle(theta);
  const double a = theta / (M_PI / 2.0 - theta);
  // Nguyen, Izadi, Lovell 2012, Eq. for sigma_z.
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4) + 0.0001 / std::sqrt(z) * a * a;
}

double lateral_sigma(double theta) {
  theta = clamp_angle(theta);
  return 0.8 + 0.035 * theta / (M_PI / 2.0 - theta);
}

void validate(const DepthSensorConfig& c) {
  require(c.subpixel > 0.0, "subpixel", "must be > 0", c.subpixel);
  require(c.baseline > 0.0, "baseline", "must be > 0", c.baseline);
  require(c.discontinuity > 0.0, "discontinuity", "must be > 0", c.discontinuity);
  require(c.flying_probability >= 0.0 && c.flying_probability <= 1.0, "flying_probability",
          "must be in [0, 1]", c.flying_probability);
  require(c.dropout_base >= 0.0 && c.dropout_base <= 1.0, "dropout_base", "must be in [0, 1]",
          c.dropout_base);
  require(c.dropout_grazing >= 0.0 && c.dropout_grazing <= 1.0, "dropout_grazing",
          "must be in [0, 1]", c.dropout_grazing);
  require(c.dropout_angle > 0.0 && c.dropout_angle < M_PI / 2.0, "dropout_angle",
          "must be in (0, pi/2)", c.dropout_angle);
  require(c.shadow_tolerance >= 0.0, "shadow_tolerance", "must be >= 0", c.shadow_tolerance);
  require(c.min_range >= 0.0, "min_range", "must be >= 0", c.min_range);
  require(c.max_range > c.min_range, "max_range",
          "must be > min_range (" + std::to_string(c.min_range) + ")", c.max_range);
}

namespace {

// Calls store(pixel index, cos(incidence angle)) for every pixel with a surface normal.
template <typename Store>
void for_each_incidence_cosine(const core::geometry::DepthImage& depth,
                               const core::geometry::PinholeCamera& K, Store&& store) {
  const int w = depth.width, h = depth.height;
  const auto point = [&](int u, int v) {
    const double z = depth.at(u, v);
    return Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
  };
  // A neighbour counts if it has depth and lies on the same surface (no depth edge between).
  const auto usable = [&](int u, int v, float z) {
    if (u < 0 || v < 0 || u >= w || v >= h) return false;
    const float n = depth.at(u, v);
    return n > 0.0f && std::abs(n - z) < 0.02f + 0.02f * z;
  };
  // Tangent along one image axis: central difference, or one-sided at borders and edges.
  const auto tangent = [&](int u, int v, int du, int dv, float z, Eigen::Vector3d& t) {
    const bool ahead = usable(u + du, v + dv, z), behind = usable(u - du, v - dv, z);
    if (ahead && behind)
      t = point(u + du, v + dv) - point(u - du, v - dv);
    else if (ahead)
      t = point(u + du, v + dv) - point(u, v);
    else if (behind)
      t = point(u, v) - point(u - du, v - dv);
    return ahead || behind;
  };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = depth.at(u, v);
      Eigen::Vector3d tu, tv;
      if (!(z > 0.0f) || !tangent(u, v, 1, 0, z, tu) || !tangent(u, v, 0, 1, z, tv)) continue;
      const Eigen::Vector3d n = tu.cross(tv);
      const Eigen::Vector3d ray = point(u, v);
      const double c = std::abs(n.dot(ray)) / (n.norm() * ray.norm());
      store(static_cast<std::size_t>(v) * w + u, std::clamp(c, 0.0, 1.0));
    }
  }
}

}  // namespace

std::vector<float> incidence_angles(const core::geometry::DepthImage& depth,
                                    const core::geometry::PinholeCamera& K) {
  std::vector<float> theta(depth.depth.size(), std::numeric_limits<float>::quiet_NaN());
  for_each_incidence_cosine(
      depth, K, [&](std::size_t i, double c) { theta[i] = static_cast<float>(std::acos(c)); });
  return theta;
}

std::vector<float> incidence_cosines(const core::geometry::DepthImage& depth,
                                     const core::geometry::PinholeCamera& K) {
  std::vector<float> cosine(depth.depth.size(), std::numeric_limits<float>::quiet_NaN());
  for_each_incidence_cosine(depth, K,
                            [&](std::size_t i, double c) { cosine[i] = static_cast<float>(c); });
  return cosine;
}

core::geometry::DepthImage apply_depth_sensor(const core::geometry::DepthImage& ideal,
                                              const core::geometry::PinholeCamera& K,
                                              const core::geometry::DepthImage* projector_depth,
                                              const Eigen::Isometry3d& T_cam_projector,
                                              const DepthSensorConfig& config, std::uint64_t seed) {
  const int w = ideal.width, h = ideal.height;
  const std::vector<float> theta = incidence_angles(ideal, K);
  const auto at = [w](int u, int v) { return static_cast<std::size_t>(v) * w + u; };
  core::geometry::DepthImage out = ideal;

  // Lateral noise: each pixel reads the ideal depth at a position jittered by sigma_L pixels.
  if (config.lateral_noise) {
    PixelRng rng = stage_rng(seed, kLateral);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const double s = lateral_sigma(known(theta[at(u, v)]));
        const int su =
            std::clamp(static_cast<int>(std::floor(u + s * rng.normal() + 0.5)), 0, w - 1);
        const int sv =
            std::clamp(static_cast<int>(std::floor(v + s * rng.normal() + 0.5)), 0, h - 1);
        out.depth[at(u, v)] = ideal.depth[at(su, sv)];
      }
    }
  }
  // Axial noise along the optical axis.
  if (config.axial_noise) {
    PixelRng rng = stage_rng(seed, kAxial);
    for (std::size_t i = 0; i < out.depth.size(); ++i) {
      const double z = out.depth[i];
      const double n = rng.normal();
      if (z > 0.0) out.depth[i] = static_cast<float>(z + axial_sigma(z, known(theta[i])) * n);
    }
  }
  // Disparity quantisation: z = f b / d with d on a 1/subpixel grid.
  if (config.quantization) {
    const double fb = K.fx * config.baseline;
    for (float& z : out.depth) {
      if (!(z > 0.0f)) continue;
      const double d = std::round(fb / z / config.subpixel) * config.subpixel;
      z = d > 0.0 ? static_cast<float>(fb / d) : 0.0f;
    }
  }
  // Flying pixels: at a depth edge, a pixel takes a depth between the two sides.
  if (config.flying_pixels) {
    PixelRng rng = stage_rng(seed, kFlying);
    const core::geometry::DepthImage before = out;
    for (int v = 1; v + 1 < h; ++v) {
      for (int u = 1; u + 1 < w; ++u) {
        const float z = before.depth[at(u, v)];
        const double draw = rng.uniform(), mix = rng.uniform();
        if (!(z > 0.0f)) continue;
        float far = z;
        for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
          const float n = before.depth[at(u + du, v + dv)];
          if (n > far) far = n;
        }
        if (far - z > config.discontinuity && draw < config.flying_probability) {
          out.depth[at(u, v)] = static_cast<float>(z + mix * (far - z));
        }
      }
    }
  }
  // Dropout: everywhere a little, more at grazing angles, in the projector's shadow, off range.
  if (config.dropout) {
    PixelRng rng = stage_rng(seed, kDropout);
    const Eigen::Isometry3d T_projector_cam = T_cam_projector.inverse();
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        float& z = out.depth[at(u, v)];
        const double draw = rng.uniform();
        if (!(z > 0.0f)) continue;
        const double t = known(theta[at(u, v)]);
        const double grazing =
            std::clamp((t - config.dropout_angle) / (M_PI / 2.0 - config.dropout_angle), 0.0, 1.0);
        const double p = config.dropout_base +
                         (config.dropout_grazing - config.dropout_base) * grazing * grazing;
        bool missing = draw < p || z < config.min_range || z > config.max_range;
        if (!missing && config.stereo_shadow && projector_depth != nullptr) {
          const double zi = ideal.depth[at(u, v)];
          if (zi > 0.0) {
            const Eigen::Vector3d p_cam((u - K.cx) * zi / K.fx, (v - K.cy) * zi / K.fy, zi);
            const Eigen::Vector3d p_proj = T_projector_cam * p_cam;
            const int pu =
                static_cast<int>(std::floor(K.fx * p_proj.x() / p_proj.z() + K.cx + 0.5));
            const int pv =
                static_cast<int>(std::floor(K.fy * p_proj.y() / p_proj.z() + K.cy + 0.5));
            if (pu < 0 || pv < 0 || pu >= w || pv >= h) {
              missing = true;  // outside the projector's field: no pattern
            } else {
              const float zp = projector_depth->depth[at(pu, pv)];
              missing = zp > 0.0f && zp < p_proj.z() - config.shadow_tolerance;
            }
          }
        }
        if (missing) z = 0.0f;
      }
    }
  }
  return out;
}

}  // namespace posetriage::sim
