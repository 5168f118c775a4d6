#include "robot/interfaces.hpp"

#include <cmath>
#include <sstream>
#include <utility>

namespace posetriage::robot {

std::string to_string(MotionStatus status) {
  switch (status) {
    case MotionStatus::reached:
      return "reached";
    case MotionStatus::unreachable:
      return "unreachable";
    case MotionStatus::collision:
      return "collision";
    case MotionStatus::refused:
      return "refused";
  }
  return "unknown";
}

namespace {

// A number as people read it: 1e-12 stays 1e-12, 0.5 stays 0.5.
std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

std::optional<LimitProblem> check_safety_limits(const SafetyLimits& s) {
  // Each limit: finite, positive, and at most the Panda's.
  const auto out_of = [](const std::string& key, double value, double hard, const char* unit,
                         const char* what) -> std::optional<LimitProblem> {
    if (std::isfinite(value) && value > 0.0 && value <= hard) return std::nullopt;
    return LimitProblem{key, "must lie in (0, " + number(hard) + "] " + unit + " (" + what +
                                 "), got " + number(value)};
  };
  if (auto p = out_of("max_linear_speed", s.max_linear_speed, HardLimits::max_linear_speed, "m/s",
                      "the Panda's Cartesian speed limit")) {
    return p;
  }
  if (auto p = out_of("max_angular_speed", s.max_angular_speed, HardLimits::max_angular_speed,
                      "rad/s", "the Panda's Cartesian rotation limit")) {
    return p;
  }
  if (auto p = out_of("max_grip_force", s.max_grip_force, HardLimits::max_grip_force, "N",
                      "the Panda hand's continuous force")) {
    return p;
  }
  // The box: finite, within reach of an arm near the origin, and ordered on every axis.
  const double extent = HardLimits::max_workspace_extent;
  for (const auto& [key, corner] :
       {std::pair<const char*, Eigen::Vector3d>{"workspace_min", s.workspace.min()},
        std::pair<const char*, Eigen::Vector3d>{"workspace_max", s.workspace.max()}}) {
    if (!corner.allFinite() || corner.cwiseAbs().maxCoeff() > extent) {
      return LimitProblem{key, "must lie within +-" + number(extent) +
                                   " m of the world origin on every axis (the Panda reaches "
                                   "0.855 m), got [" +
                                   number(corner.x()) + ", " + number(corner.y()) + ", " +
                                   number(corner.z()) + "]"};
    }
  }
  if (!(s.workspace.min().array() < s.workspace.max().array()).all()) {
    return LimitProblem{"workspace_max", "must exceed workspace_min on every axis"};
  }
  return std::nullopt;
}

std::string safety_violation(const Eigen::Isometry3d& T_world_ee, const MotionLimits& limits,
                             const SafetyLimits& safety) {
  if (!T_world_ee.matrix().allFinite()) return "the target pose is not finite";
  if (!std::isfinite(limits.max_linear_speed) || !std::isfinite(limits.max_angular_speed) ||
      !(limits.max_linear_speed > 0.0) || !(limits.max_angular_speed > 0.0)) {
    return "the speed limits must be finite and positive";
  }
  if (limits.max_linear_speed > safety.max_linear_speed) {
    return "linear speed " + number(limits.max_linear_speed) + " m/s exceeds the limit of " +
           number(safety.max_linear_speed);
  }
  if (limits.max_angular_speed > safety.max_angular_speed) {
    return "angular speed " + number(limits.max_angular_speed) + " rad/s exceeds the limit of " +
           number(safety.max_angular_speed);
  }
  if (!safety.workspace.contains(T_world_ee.translation()))
    return "the target lies outside the workspace box";
  return "";
}

core::geometry::PointCloud frame_points(const Frame& frame) {
  if (frame.xyz.empty()) return core::geometry::back_project(frame.depth, frame.K);
  core::geometry::PointCloud cloud;
  for (std::size_t i = 0; i + 2 < frame.xyz.size(); i += 3) {
    const Eigen::Vector3d p(frame.xyz[i], frame.xyz[i + 1], frame.xyz[i + 2]);
    if (p.allFinite()) cloud.points.push_back(p);
  }
  return cloud;
}

}  // namespace posetriage::robot
