#include "sim/error_case.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "core/geometry/pose.hpp"

namespace posetriage::sim {

std::array<HypothesisOffset, 4> default_hypothesis_offsets() {
  const HypothesisOffset nominal{0.03, 0.05, 0.349, 0.611};
  const HypothesisOffset far{0.15, 0.30, 1.571, 3.1416};
  return {nominal, nominal, far, nominal};
}

std::array<HypothesisOffset, 4> near_hypothesis_offsets() {
  const HypothesisOffset nominal{0.0, 0.01, 0.0, 0.1745};
  const HypothesisOffset far{0.15, 0.30, 1.571, 3.1416};
  return {nominal, nominal, far, nominal};
}

void validate(const ErrorCaseConfig& c) {
  const auto require = [](bool ok, const std::string& key, const std::string& message) {
    if (!ok) throw core::InputError("cases." + key, message);
  };
  for (int k = 0; k < 4; ++k) {
    const HypothesisOffset& h = c.hypothesis[static_cast<std::size_t>(k)];
    const std::string key = "hypothesis." + to_string(static_cast<ErrorCase>(k));
    require(std::isfinite(h.translation_min) && std::isfinite(h.translation_max) &&
                h.translation_min >= 0 && h.translation_max >= h.translation_min &&
                h.translation_max <= 1.0,
            key + ".translation", "must be [min, max] with 0 <= min <= max <= 1 m");
    require(std::isfinite(h.rotation_min) && std::isfinite(h.rotation_max) && h.rotation_min >= 0 &&
                h.rotation_max >= h.rotation_min && h.rotation_max <= M_PI + 1e-3,
            key + ".rotation", "must be [min, max] with 0 <= min <= max <= pi rad");
  }
  require(c.visible_min > 0 && c.visible_max > c.visible_min && c.visible_max < 1, "visible_max",
          "must satisfy 0 < visible_min < visible_max < 1");
  require(c.occlusion_attempts >= 1, "occlusion_attempts", "must be >= 1");
  validate(c.noise);
}

Eigen::Isometry3d initial_hypothesis(ErrorCase error_case, const Eigen::Isometry3d& T_cam_object,
                                     const ErrorCaseConfig& config, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d direction = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  const HypothesisOffset& h = config.hypothesis[static_cast<std::size_t>(error_case)];
  const double translation =
      h.translation_min + (h.translation_max - h.translation_min) * unit(rng);
  const double angle = h.rotation_min + (h.rotation_max - h.rotation_min) * unit(rng);
  // The offset turns the object about its own centre and moves it in the camera frame.
  Eigen::Isometry3d T_init = T_cam_object;
  T_init.linear() = T_cam_object.linear() * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  T_init.translation() += translation * direction;
  return T_init;
}

TargetBounds target_bounds(const SimWorld& world, int target_id) {
  const scenes::PlacedObject* placed = nullptr;
  for (const auto& o : world.spec().objects) {
    if (o.id == target_id) placed = &o;
  }
  const Eigen::Isometry3d T = world.T_world_object(target_id);
  Eigen::AlignedBox3d box;
  for (const auto& v : scenes::surface_mesh(placed->object).vertices) box.extend(T * v);
  const Eigen::Vector3d c = T.translation();
  TargetBounds b;
  b.radius = std::hypot(std::max(box.max().x() - c.x(), c.x() - box.min().x()),
                        std::max(box.max().y() - c.y(), c.y() - box.min().y()));
  b.top = box.max().z();
  return b;
}

double place_occluder(SimWorld& world, int target_id, int occluder_id, double width,
                      const ErrorCaseConfig& config, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d eye = world.spec().camera.T_world_cam.translation();
  const Eigen::Vector3d target = world.T_world_object(target_id).translation();
  const TargetBounds bounds = target_bounds(world, target_id);
  // Table-plane directions: towards the camera, and sideways.
  Eigen::Vector3d toward(eye.x() - target.x(), eye.y() - target.y(), 0.0);
  const double horizontal = toward.norm();
  toward /= horizontal;
  const Eigen::Vector3d side(toward.y(), -toward.x(), 0.0);  // side x toward = up
  // How far the target reaches towards the camera from its centre.
  const scenes::PlacedObject& placed =
      *std::find_if(world.spec().objects.begin(), world.spec().objects.end(),
                    [&](const auto& o) { return o.id == target_id; });
  const Eigen::Isometry3d T_world_target = world.T_world_object(target_id);
  double front = 0.0;
  for (const auto& v : scenes::surface_mesh(placed.object).vertices) {
    front = std::max(front, (T_world_target * v - target).dot(toward));
  }
  const double full = static_cast<double>(world.render(false, false).pixels_of(target_id));
  if (full == 0.0) throw core::InputError("scene.camera", "the camera does not see the target");
  const double goal =
      config.visible_min + (config.visible_max - config.visible_min) * (0.2 + 0.6 * unit(rng));
  constexpr double kThickness = 0.03;

  int attempts = 0;
  double reached = 0.0;
  while (attempts < config.occlusion_attempts) {
    // A board standing just in front of the target, tall enough that, centred, it hides the
    // whole target: its top is on the line of sight to the target's far top edge.
    const double distance = front + kThickness / 2.0 + 0.003 + 0.015 * unit(rng);
    const double reach = distance + bounds.radius;
    const double slope = (eye.z() - bounds.top) / std::max(horizontal + bounds.radius, 0.05);
    const double height = std::min(0.6, bounds.top + reach * slope + 0.01);
    const Eigen::Vector3d size(width, kThickness, height);
    const double sign = unit(rng) < 0.5 ? -1.0 : 1.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = side;
    T.linear().col(1) = toward;
    T.linear().col(2) = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d base = target + distance * toward;
    // Sliding the board sideways from the centre uncovers the target: bisect on the slide.
    double lo = 0.0, hi = width / 2.0 + bounds.radius;
    for (int step = 0; step < 10 && attempts < config.occlusion_attempts; ++step, ++attempts) {
      const double mid = 0.5 * (lo + hi);
      T.translation() = Eigen::Vector3d(base.x(), base.y(), height / 2.0) + sign * mid * side;
      world.place_occluder(occluder_id, T, size);
      reached = world.render(false, true).pixels_of(target_id) / full;
      // Aim for the drawn goal so that the whole range is used; near the end of the budget,
      // anything inside the range will do.
      const bool in_range = reached >= config.visible_min && reached <= config.visible_max;
      const bool last_tries = attempts + 10 >= config.occlusion_attempts;
      if (in_range && (std::abs(reached - goal) < 0.05 || last_tries)) return reached;
      (reached < goal ? lo : hi) = mid;
    }
  }
  throw core::InputError(
      "cases.visible_min",
      "cannot place the occluder so that the target's visible fraction lies in [" +
          std::to_string(config.visible_min) + ", " + std::to_string(config.visible_max) +
          "] within " + std::to_string(config.occlusion_attempts) + " attempts (last " +
          std::to_string(reached) + ")");
}

}  // namespace posetriage::sim
