#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "robot/interfaces.hpp"

namespace posetriage::robot {

/// The robot server did not answer in time or could not be reached. The next call reconnects.
class ConnectionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The robot server answered with an error (malformed request, wrong version, backend failure).
class RemoteCallError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The longest timeout a client takes (s): a longer one is a mistake, not a slow robot.
constexpr double kMaxTimeout = 600.0;

/// Empty if `endpoint` is tcp://HOST:PORT with PORT in 1-65535 (or `*` where `bind`), ipc://PATH or
/// inproc://NAME; else why not.
std::string endpoint_problem(const std::string& endpoint, bool bind);

struct RemoteConfig {
  std::string endpoint = "tcp://127.0.0.1:5555";
  /// s for a reply to a call that does not move (capture, state, ...), and for the connection
  /// of any call to stand (an absent server is reported after this long); at most kMaxTimeout
  double timeout = 10.0;
  double motion_timeout =
      60.0;  ///< s for a reply to move_to, hold, gripper and prepare; at most kMaxTimeout
  SafetyLimits safety;  ///< checked before a motion is sent (the server checks again)
  bool points = true;   ///< ask cameras for their organised cloud where they have one
};

/// The remote backend: every call is one request to a robot server (robot/PROTOCOL.md) over
/// ZeroMQ. Calls time out (ConnectionError) instead of hanging; unsafe motions are refused here
/// before anything is sent. Truth is available where the server simulates. The constructor
/// throws core::InputError for a bad endpoint, timeout or safety limit (naming it).
class RemoteRobot : public Robot {
 public:
  explicit RemoteRobot(RemoteConfig config);
  ~RemoteRobot() override;
  RemoteRobot(const RemoteRobot&) = delete;
  RemoteRobot& operator=(const RemoteRobot&) = delete;

  SceneInfo prepare(const SceneRequest& request) override;
  Sensor& wrist_camera() override;
  /// The server's scene camera; the first capture says if it has none.
  Sensor* scene_camera() override;
  Arm& arm() override;
  Gripper& gripper() override;
  /// Forwards to the server; its queries throw UnsupportedError on hardware.
  const Truth* truth() const override;

  /// Round trip to the server: its backend name ("sim").
  std::string heartbeat();
  /// Requests sent so far, and motions refused here without sending.
  std::size_t calls() const;
  std::size_t refused_locally() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posetriage::robot
