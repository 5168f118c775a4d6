#include "robot/view_source.hpp"

namespace posetriage::robot {

RobotViewSource::RobotViewSource(Robot& robot, RobotViewSourceConfig config)
    : robot_(robot), config_(std::move(config)) {}

const Eigen::Isometry3d& RobotViewSource::T_ee_cam() {
  if (!T_ee_cam_) {
    // The mounting from where the camera is while the TCP is where the arm says.
    const Frame frame = robot_.wrist_camera().capture();
    T_ee_cam_ = robot_.arm().state().T_world_ee.inverse() * frame.T_world_cam;
  }
  return *T_ee_cam_;
}

Eigen::Isometry3d RobotViewSource::current_view() {
  return robot_.arm().state().T_world_ee * T_ee_cam();
}

core::mitigation::ViewAttempt RobotViewSource::capture_from(const Eigen::Isometry3d& T_world_cam) {
  core::mitigation::ViewAttempt attempt;
  const Eigen::Isometry3d T_cam_ee = T_ee_cam().inverse();
  std::string reasons;
  for (double roll : config_.rolls) {
    // The TCP pose that puts the camera there, turned about its optical axis.
    const Eigen::Isometry3d T_world_cam_rolled =
        T_world_cam * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d T_world_ee = T_world_cam_rolled * T_cam_ee;
    std::string why = safety_violation(T_world_ee, config_.motion, config_.safety);
    if (why.empty()) {
      const MotionResult motion = robot_.arm().move_to(T_world_ee, config_.motion);
      if (motion.status == MotionStatus::reached) {
        // Capture and back-project into the world at the pose the camera reached.
        Frame frame = robot_.wrist_camera().capture();
        if (config_.simulate_sensor) {
          frame.depth =
              sim::apply_depth_sensor(frame.depth, frame.K, nullptr, Eigen::Isometry3d::Identity(),
                                      config_.sensor, config_.seed * 1000003ULL + captures_);
          frame.xyz.clear();
        }
        ++captures_;
        core::mitigation::View view;
        view.T_world_cam = frame.T_world_cam;
        view.camera = frame.K;
        view.points_world = core::geometry::transformed(frame_points(frame), frame.T_world_cam);
        last_frame_ = std::move(frame);
        attempt.view = std::move(view);
        return attempt;
      }
      why = to_string(motion.status) + ": " + motion.message;
    } else {
      why = "refused: " + why;
    }
    reasons += (reasons.empty() ? "" : "; ") + ("roll " + std::to_string(roll) + " " + why);
  }
  attempt.reason = reasons;
  return attempt;
}

}  // namespace posetriage::robot
