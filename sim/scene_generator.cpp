#include "sim/scene_generator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::sim {

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  // SplitMix64 over the three inputs: well-mixed, stable across platforms.
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(mix(seed) ^ index) ^ stream);
}

Eigen::Isometry3d nominal_target_pose(const scenes::ObjectSpec& target) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.0, scenes::resting_half_height(target));
  // A mesh whose origin is off its middle: its footprint's centre at the table centre.
  if (target.shape == scenes::ShapeKind::mesh) {
    const Eigen::AlignedBox3d box = core::geometry::bounds(scenes::surface_mesh(target).vertices);
    T.translation().head<2>() = -box.center().head<2>();
  }
  return T;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Image y points down: the component of -up orthogonal to the viewing direction.
  Eigen::Vector3d y = -up + up.dot(z) * z;
  if (y.norm() < 1e-9) y = Eigen::Vector3d::UnitY();
  y.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

scenes::SceneSpec generate_scene(const scenes::ObjectCatalog& catalog,
                                 const SceneGeneratorConfig& config, std::uint64_t seed,
                                 std::uint64_t index) {
  std::mt19937_64 rng(stream_seed(seed, index, 0));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  scenes::SceneSpec spec;
  spec.name = "scene_" + std::to_string(index);

  // Target: nominal pose, jittered on the table and about the vertical; dropped from 5 mm.
  scenes::PlacedObject target;
  target.object = catalog.find(config.target);
  target.id = 1;
  target.T_world_object = nominal_target_pose(target.object);
  target.T_world_object.translation() += Eigen::Vector3d(
      uniform(-1, 1) * config.position_jitter, uniform(-1, 1) * config.position_jitter, 0.005);
  target.T_world_object.linear() =
      Eigen::AngleAxisd(uniform(-1, 1) * config.yaw_jitter, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  // The camera looks at the middle of the target's bounding box (a mesh's origin can be off it).
  const Eigen::Vector3d centre =
      target.T_world_object *
      core::geometry::bounds(scenes::surface_mesh(target.object).vertices).center();
  spec.objects.push_back(target);

  // Camera on the spherical band round the target.
  const double azimuth = uniform(0.0, 2.0 * M_PI);
  const double elevation = uniform(config.camera_elevation_min, config.camera_elevation_max);
  const double distance = uniform(config.camera_distance_min, config.camera_distance_max);
  const Eigen::Vector3d eye =
      centre + distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                          std::cos(elevation) * std::sin(azimuth),
                                          std::sin(elevation));
  spec.camera.T_world_cam = look_at(eye, centre);
  spec.camera.fovy = config.fovy;
  spec.camera.width = config.width;
  spec.camera.height = config.height;
  spec.camera.baseline = config.baseline;

  // Distractors 22-30 cm from the target, on the side facing away from the camera, on the table
  // and clear of each other (footprints as circles; a few draws, then the distractor is left out).
  const auto footprint = [](const scenes::ObjectSpec& o) {
    return 0.5 * std::hypot(o.size.x(), o.size.y());
  };
  std::vector<std::pair<Eigen::Vector2d, double>> taken = {
      {centre.head<2>(), footprint(target.object)}};
  for (int k = 0; k < config.distractor_count && !config.distractors.empty(); ++k) {
    scenes::PlacedObject d;
    d.object = catalog.find(
        config.distractors[static_cast<std::size_t>(unit(rng) * config.distractors.size()) %
                           config.distractors.size()]);
    d.id = 2 + static_cast<int>(spec.objects.size()) - 1;
    const double radius = footprint(d.object);
    for (int attempt = 0; attempt < 10; ++attempt) {
      const double angle = azimuth + M_PI + uniform(-1.2, 1.2);
      const double r = uniform(0.22, 0.30);
      const Eigen::Vector2d xy(centre.x() + r * std::cos(angle), centre.y() + r * std::sin(angle));
      const bool on_table = std::abs(xy.x()) + radius < spec.table_size.x() / 2.0 &&
                            std::abs(xy.y()) + radius < spec.table_size.y() / 2.0;
      const bool clear = std::all_of(taken.begin(), taken.end(), [&](const auto& t) {
        return (t.first - xy).norm() > t.second + radius + 0.01;
      });
      if (!on_table || !clear) continue;
      d.T_world_object = nominal_target_pose(d.object);
      d.T_world_object.translation() += Eigen::Vector3d(xy.x(), xy.y(), 0.005);
      d.T_world_object.linear() =
          Eigen::AngleAxisd(uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      taken.emplace_back(xy, radius);
      spec.objects.push_back(d);
      break;
    }
  }
  return spec;
}

}  // namespace posetriage::sim
