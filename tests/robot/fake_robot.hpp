#pragma once

// A scripted in-memory Robot for the protocol's tests and fuzz targets: fixed answers, counters
// of what reached it, and a hook that runs at the start of every call (to stall or to signal).

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "robot/interfaces.hpp"

namespace posetriage::robot::fakes {

inline Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.3, -0.1, 0.25);
  return T;
}

inline Frame some_frame() {
  Frame f;
  f.K.width = f.depth.width = 4;
  f.K.height = f.depth.height = 3;
  f.K.fx = 500.5;
  f.K.fy = 501.25;
  f.K.cx = 1.5;
  f.K.cy = 1.25;
  f.depth.depth = {0.0f,  0.5f,    0.5004f, 1.2346f, 2.0f,  0.0f,
                   0.75f, 0.3333f, 1.0f,    1.5f,    0.25f, 65.6f};
  f.rgb.assign(36, 7);
  f.segmentation = {0, 1, 1, 2, 0, 0, 1, 1, 2, 2, 0, -1};
  f.xyz.assign(36, 0.125f);
  f.xyz[0] = f.xyz[1] = f.xyz[2] = std::nanf("");
  f.T_world_cam = some_pose();
  f.stamp = 12.5;
  return f;
}

// A robot whose answers are scripted, counting what reaches it. Objects 1 and 2 exist.
class FakeRobot : public Robot, public Sensor, public Arm, public Gripper, public Truth {
 public:
  SceneInfo prepare(const SceneRequest& request) override {
    enter("prepare");
    if (request.object == "teapot")
      throw core::InputError("scene request", "unknown object '" + request.object + "'");
    SceneInfo info;
    info.object = request.object;
    info.region_radius = 0.1;
    info.region_z_max = 0.3;
    info.T_world_object_init = some_pose();
    return info;
  }
  Sensor& wrist_camera() override { return *this; }
  Sensor* scene_camera() override { return nullptr; }
  Arm& arm() override { return *this; }
  Gripper& gripper() override { return *this; }
  const Truth* truth() const override {
    enter("heartbeat");  // the server asks this in a heartbeat (and before a truth query)
    return has_truth ? this : nullptr;
  }

  Frame capture() override {
    enter("capture");
    return some_frame();
  }
  MotionResult move_to(const Eigen::Isometry3d& T, const MotionLimits& limits) override {
    enter("move_to");
    if (limits.plan_only) {
      ++plans;
      return {MotionStatus::unreachable, "planned only", some_pose(), 0.0, std::nullopt};
    }
    ++moves;
    if (T.translation().x() > 0.4) throw std::runtime_error(failure_text);
    if (T.translation().y() > 0.3) {
      return {MotionStatus::collision, "the left jaw touched", T, 0.5,
              Eigen::Vector3d(0.002, 0.041, 0.009)};
    }
    return {MotionStatus::reached, "", T, 1.5, std::nullopt};
  }
  ArmState state() const override {
    enter("state");
    std::this_thread::sleep_for(std::chrono::duration<double>(state_delay.load()));
    ArmState s;
    for (int i = 0; i < 7; ++i) s.q[i] = 0.1 * i;
    s.T_world_ee = some_pose();
    s.T_world_base.translation() = Eigen::Vector3d(-0.5, 0, 0);
    return s;
  }
  void hold(double seconds) override {
    enter("hold");
    std::this_thread::sleep_for(std::chrono::duration<double>(time_scale * seconds));
  }
  GraspState open() override {
    enter("gripper");
    return {0.08, false};
  }
  GraspState close(double force) override {
    enter("gripper");
    return {force / 1000.0, true};
  }
  Eigen::Isometry3d T_world_object(int id) const override {
    enter("truth");
    if (!has_object(id))
      throw std::logic_error("T_world_object(" + std::to_string(id) + "): no such object");
    return some_pose();
  }
  bool fingers_touch(int id) const override { return id == 1; }
  bool has_object(int id) const override { return id == 1 || id == 2; }

  std::atomic<int> moves{0};
  std::atomic<int> plans{0};
  std::atomic<double> state_delay{0.0};
  bool has_truth = true;
  double time_scale = 1.0;  ///< hold() sleeps this times its seconds (0 in the fuzz target)
  std::string failure_text = "the fake arm broke";
  /// Runs at the start of every call with the request type's name ("move_to", "gripper", ...).
  std::function<void(const std::string&)> on_call;

 private:
  void enter(const std::string& call) const {
    if (on_call) on_call(call);
  }
};

}  // namespace posetriage::robot::fakes
