#include "sim/artifacts.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "core/error.hpp"

namespace posetriage::sim {

namespace {

void require(bool ok, const std::string& key, const std::string& message) {
  if (!ok) throw core::InputError("noise." + key, message);
}

// An irregular patch outline: the radius varies with the direction round the centre.
struct Patch {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis_u, axis_v;  // directions spanning the outline's plane
  double radius = 0.0;
  double wobble[3] = {0.0, 0.0, 0.0};  // amplitudes of harmonics 2, 3, 5
  double phase = 0.0;
  double displacement = 0.0;
  Eigen::Vector3d tilt = Eigen::Vector3d::Zero();  // relative change of the displacement per metre

  bool contains(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - centre;
    const double a = std::atan2(d.dot(axis_v), d.dot(axis_u)) + phase;
    const double r = radius * (1.0 + wobble[0] * std::sin(2 * a) + wobble[1] * std::sin(3 * a) +
                               wobble[2] * std::sin(5 * a));
    return d.norm() < r;
  }
};

Patch random_patch(std::mt19937_64& rng, const Eigen::Vector3d& centre, double r_min,
                   double r_max) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Patch p;
  p.centre = centre;
  const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  p.axis_u = n.unitOrthogonal();
  p.axis_v = n.cross(p.axis_u);
  p.radius = r_min + (r_max - r_min) * unit(rng);
  for (double& w : p.wobble) w = 0.25 * unit(rng);
  p.phase = 2.0 * M_PI * unit(rng);
  return p;
}

// Patches centred on random visible surface points, each with one coherent displacement (the
// draws are the same for apply_reflective_patches and reflective_region).
std::vector<Patch> draw_patches(const std::vector<Eigen::Vector3d>& surface,
                                const ReflectiveConfig& config, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const int count = config.patches_min +
                    static_cast<int>(unit(rng) * (config.patches_max - config.patches_min + 1));
  std::vector<Patch> patches;
  for (int k = 0; k < count; ++k) {
    const std::size_t pick =
        std::min(surface.size() - 1, static_cast<std::size_t>(unit(rng) * surface.size()));
    Patch p = random_patch(rng, surface[pick], config.radius_min, config.radius_max);
    // Mirror images appear behind the surface, interreflections in front of it: either sign.
    p.displacement =
        (unit(rng) < config.nearer_probability ? -1.0 : 1.0) *
        (config.displacement_min + (config.displacement_max - config.displacement_min) * unit(rng));
    // The displacement ramps across the patch (a warped mirror image), up to +-100 % at its rim.
    p.tilt = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() / p.radius;
    patches.push_back(p);
  }
  return patches;
}

// The target's surface points (object frame) of every target pixel with ideal depth.
std::vector<Eigen::Vector3d> target_surface(const core::geometry::DepthImage& ideal,
                                            const std::vector<std::int32_t>& object_id,
                                            int target_id, const core::geometry::PinholeCamera& K,
                                            const Eigen::Isometry3d& T_cam_object,
                                            std::vector<std::size_t>* pixels) {
  const Eigen::Isometry3d T_object_cam = T_cam_object.inverse();
  std::vector<Eigen::Vector3d> surface;
  for (int v = 0; v < ideal.height; ++v) {
    for (int u = 0; u < ideal.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * ideal.width + u;
      const double z = ideal.depth[i];
      if (object_id[i] != target_id || !(z > 0.0)) continue;
      if (pixels != nullptr) pixels->push_back(i);
      surface.push_back(T_object_cam *
                        Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z));
    }
  }
  return surface;
}

}  // namespace

void validate(const ReflectiveConfig& c) {
  require(c.patches_min >= 0 && c.patches_max >= c.patches_min, "patches_max",
          "must be >= patches_min >= 0");
  require(c.radius_min > 0 && c.radius_max >= c.radius_min, "radius_max",
          "must be >= radius_min > 0");
  require(c.displacement_max >= c.displacement_min, "displacement_max",
          "must be >= displacement_min");
  require(c.hole_probability >= 0 && c.hole_probability <= 1, "hole_probability",
          "must be in [0, 1]");
  require(c.nearer_probability >= 0 && c.nearer_probability <= 1, "nearer_probability",
          "must be in [0, 1]");
  require(c.outlier_probability >= 0 && c.outlier_probability <= 1, "outlier_probability",
          "must be in [0, 1]");
  require(c.hole_probability + c.outlier_probability <= 1, "outlier_probability",
          "plus hole_probability must be <= 1");
  require(c.outlier_range >= 0, "outlier_range", "must be >= 0");
  require(c.shifted_patches_min >= 0 && c.shifted_patches_max >= c.shifted_patches_min,
          "shifted_patches_max", "must be >= shifted_patches_min >= 0");
  require(c.shift_radius_min > 0 && c.shift_radius_max >= c.shift_radius_min, "shift_radius_max",
          "must be >= shift_radius_min > 0");
  require(c.shift_max >= c.shift_min && c.shift_min >= 0, "shift_max", "must be >= shift_min >= 0");
}

namespace {

// The patches of a scene and its interior's displacement, drawn in this order from `rng`.
struct DrawnPatches {
  std::vector<Patch> patches;
  Patch inside;  // the interior (if any) acts as one more patch covering exactly its points
};

DrawnPatches draw_all(const std::vector<Eigen::Vector3d>& surface, const ReflectiveConfig& config,
                      std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  DrawnPatches d;
  d.patches = draw_patches(surface, config, rng);
  d.inside.displacement =
      config.displacement_min + (config.displacement_max - config.displacement_min) * unit(rng);
  return d;
}

// Applies drawn patches to the target pixels of one view; per-pixel draws from `rng`.
std::size_t apply_drawn(const DrawnPatches& drawn, const ReflectiveConfig& config,
                        const std::function<bool(const Eigen::Vector3d&)>& interior,
                        const std::vector<std::size_t>& pixels,
                        const std::vector<Eigen::Vector3d>& surface,
                        core::geometry::DepthImage& measured,
                        const core::geometry::DepthImage& ideal,
                        const core::geometry::PinholeCamera& K, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::size_t affected = 0;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const double draw = unit(rng), spread = unit(rng);
    const bool in_interior = interior && interior(surface[k]);
    const Patch* hit = in_interior ? &drawn.inside : nullptr;
    for (const Patch& p : drawn.patches) {
      if (hit == nullptr && p.contains(surface[k])) hit = &p;
    }
    if (hit == nullptr) continue;
    float& z = measured.depth[pixels[k]];
    ++affected;
    if (draw < config.hole_probability) {
      z = 0.0f;
    } else if (draw < config.hole_probability + config.outlier_probability) {
      z = static_cast<float>(
          std::max(0.0, ideal.depth[pixels[k]] + (2.0 * spread - 1.0) * config.outlier_range));
    } else if (z > 0.0f) {
      // Along the viewing ray: depth grows in proportion to the ray length.
      const int u = static_cast<int>(pixels[k] % ideal.width),
                v = static_cast<int>(pixels[k] / ideal.width);
      const double ray =
          std::sqrt(1.0 + std::pow((u - K.cx) / K.fx, 2) + std::pow((v - K.cy) / K.fy, 2));
      const double ramp =
          in_interior ? 1.0 : std::clamp(1.0 + hit->tilt.dot(surface[k] - hit->centre), 0.0, 2.0);
      z = static_cast<float>(z + hit->displacement * ramp / ray);
    }
  }
  return affected;
}

}  // namespace

std::size_t apply_reflective_patches(core::geometry::DepthImage& measured,
                                     const core::geometry::DepthImage& ideal,
                                     const std::vector<std::int32_t>& object_id, int target_id,
                                     const core::geometry::PinholeCamera& K,
                                     const Eigen::Isometry3d& T_cam_object,
                                     const ReflectiveConfig& config, std::uint64_t seed,
                                     const std::function<bool(const Eigen::Vector3d&)>& interior) {
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> pixels;
  const std::vector<Eigen::Vector3d> surface =
      target_surface(ideal, object_id, target_id, K, T_cam_object, &pixels);
  if (pixels.empty()) return 0;
  const DrawnPatches drawn = draw_all(surface, config, rng);
  return apply_drawn(drawn, config, interior, pixels, surface, measured, ideal, K, rng);
}

struct ReflectiveSurface::Impl {
  DrawnPatches drawn;
  ReflectiveConfig config;
  std::function<bool(const Eigen::Vector3d&)> interior;
  std::uint64_t seed = 0;
};

ReflectiveSurface ReflectiveSurface::draw(
    const core::geometry::DepthImage& ideal, const std::vector<std::int32_t>& object_id,
    int target_id, const core::geometry::PinholeCamera& K, const Eigen::Isometry3d& T_cam_object,
    const ReflectiveConfig& config, std::uint64_t seed,
    const std::function<bool(const Eigen::Vector3d&)>& interior) {
  ReflectiveSurface s;
  const std::vector<Eigen::Vector3d> surface =
      target_surface(ideal, object_id, target_id, K, T_cam_object, nullptr);
  if (surface.empty()) return s;
  std::mt19937_64 rng(seed);
  auto impl = std::make_shared<Impl>();
  impl->drawn = draw_all(surface, config, rng);
  impl->config = config;
  impl->interior = interior;
  impl->seed = seed;
  s.impl_ = std::move(impl);
  return s;
}

std::size_t ReflectiveSurface::apply(core::geometry::DepthImage& measured,
                                     const core::geometry::DepthImage& ideal,
                                     const std::vector<std::int32_t>& object_id, int target_id,
                                     const core::geometry::PinholeCamera& K,
                                     const Eigen::Isometry3d& T_cam_object,
                                     std::uint64_t view) const {
  if (impl_ == nullptr) return 0;
  std::vector<std::size_t> pixels;
  const std::vector<Eigen::Vector3d> surface =
      target_surface(ideal, object_id, target_id, K, T_cam_object, &pixels);
  std::mt19937_64 rng(impl_->seed ^ ((view + 1) * 0x9E3779B97F4A7C15ULL));
  return apply_drawn(impl_->drawn, impl_->config, impl_->interior, pixels, surface, measured, ideal,
                     K, rng);
}

std::function<int(const Eigen::Vector3d&)> reflective_region(
    const core::geometry::DepthImage& ideal, const std::vector<std::int32_t>& object_id,
    int target_id, const core::geometry::PinholeCamera& K, const Eigen::Isometry3d& T_cam_object,
    const ReflectiveConfig& config, std::uint64_t seed) {
  const std::vector<Eigen::Vector3d> surface =
      target_surface(ideal, object_id, target_id, K, T_cam_object, nullptr);
  if (surface.empty()) return [](const Eigen::Vector3d&) { return 0; };
  std::mt19937_64 rng(seed);
  const std::vector<Patch> patches = draw_patches(surface, config, rng);
  // Each patch either scatters the pattern away (lost) or mirrors the projector into the camera
  // (saturated); which one depends on the patch.
  std::vector<int> modes;
  for (std::size_t k = 0; k < patches.size(); ++k) modes.push_back(k % 2 == 0 ? 1 : 2);
  return [patches, modes](const Eigen::Vector3d& p) {
    for (std::size_t k = 0; k < patches.size(); ++k) {
      if (patches[k].contains(p)) return modes[k];
    }
    return 0;
  };
}

std::size_t shift_point_patches(std::vector<Eigen::Vector3d>& points,
                                const ReflectiveConfig& config, std::uint64_t seed) {
  if (points.empty()) return 0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const int count =
      config.shifted_patches_min +
      static_cast<int>(unit(rng) * (config.shifted_patches_max - config.shifted_patches_min + 1));
  std::vector<bool> moved_flag(points.size(), false);
  for (int k = 0; k < count; ++k) {
    const std::size_t pick =
        std::min(points.size() - 1, static_cast<std::size_t>(unit(rng) * points.size()));
    const Patch p =
        random_patch(rng, points[pick], config.shift_radius_min, config.shift_radius_max);
    const Eigen::Vector3d shift =
        Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() *
        (config.shift_min + (config.shift_max - config.shift_min) * unit(rng));
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (p.contains(points[i])) {
        points[i] += shift;
        moved_flag[i] = true;
      }
    }
  }
  return static_cast<std::size_t>(std::count(moved_flag.begin(), moved_flag.end(), true));
}

}  // namespace posetriage::sim
