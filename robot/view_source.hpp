#pragma once

// The robot's wrist camera as next-best-view's ViewSource: a camera pose becomes a TCP pose
// through the camera's mounting, the arm moves there, the wrist camera captures.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/mitigation/next_best_view.hpp"
#include "robot/interfaces.hpp"
#include "sim/depth_sensor.hpp"

namespace posetriage::robot {

/// How the wrist camera is moved and what its depth goes through.
struct RobotViewSourceConfig {
  MotionLimits motion;  ///< of every camera move
  SafetyLimits safety;  ///< checked before a move is sent
  /// rad, turns about the optical axis tried in this order when a pose cannot be reached (the
  /// view's content does not depend on them).
  std::vector<double> rolls{0.0, M_PI / 2, -M_PI / 2, M_PI};
  /// The wrist camera of the simulator renders ideal depth; pass it through the parametric depth
  /// model (without the stereo shadow, which needs a projector view). Off for a real camera.
  bool simulate_sensor = false;
  sim::DepthSensorConfig sensor;  ///< the model used when simulate_sensor is set
  std::uint64_t seed = 1;         ///< its noise draws from (seed, capture number)
};

/// A ViewSource over robot::Robot's arm and wrist camera. The camera's mounting on the TCP
/// (T_ee_cam) is taken from one wrist capture and the arm state at the first call.
class RobotViewSource : public core::mitigation::ViewSource {
 public:
  explicit RobotViewSource(Robot& robot, RobotViewSourceConfig config = {});

  Eigen::Isometry3d current_view() override;
  /// For each roll in turn: the TCP pose T_world_cam * Rz(roll) * T_ee_cam^-1, checked against the
  /// safety limits, then Arm::move_to; a refusal, an unreachable line or a contact skips to the
  /// next roll. Reached: a wrist capture back-projected into the world at the reached pose.
  core::mitigation::ViewAttempt capture_from(const Eigen::Isometry3d& T_world_cam) override;

  /// The camera on the TCP (OpenCV convention), measured at the first call.
  const Eigen::Isometry3d& T_ee_cam();
  /// The last capture's frame (depth, labels in simulation), for reports.
  const std::optional<Frame>& last_frame() const { return last_frame_; }
  int captures() const { return captures_; }

 private:
  Robot& robot_;
  RobotViewSourceConfig config_;
  std::optional<Eigen::Isometry3d> T_ee_cam_;
  std::optional<Frame> last_frame_;
  int captures_ = 0;
};

}  // namespace posetriage::robot
