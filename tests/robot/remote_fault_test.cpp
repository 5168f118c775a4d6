// Faults of the robot server as the client meets them (issue 19): a server process killed with
// SIGKILL while it executes each request type, and a server slower than the client's timeout.
// The server runs in a child process over a scripted robot that stalls inside the call; the
// client must end with a ConnectionError naming the call (at once for a killed server, at its
// timeout for a slow one; times asserted with a generous margin) and, once a server answers
// again, work on a fresh connection.

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <string>
#include <thread>

#include "robot/remote/remote_robot.hpp"
#include "robot/remote/robot_server.hpp"
#include "tests/robot/fake_robot.hpp"

namespace posetriage::robot {
namespace {

using fakes::FakeRobot;

// One request type: the name the fake robot's hook sees, and the client call that sends it.
struct CallCase {
  std::string name;  // test name
  std::string hook;  // FakeRobot::on_call's name for the backend call it reaches
  std::function<void(RemoteRobot&)> call;
};

std::ostream& operator<<(std::ostream& os, const CallCase& c) { return os << c.name; }

// A robot server in a child process whose robot stalls `stall` s inside the first call named
// `hook`, writing one byte to `entered` as it enters.
class ChildServer {
 public:
  ChildServer(const std::string& hook, double stall) {
    int ready[2], entered[2];
    if (pipe(ready) != 0 || pipe(entered) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      close(ready[0]);
      close(entered[0]);
      int code = 0;
      try {
        FakeRobot robot;
        bool stalled = false;
        robot.on_call = [&](const std::string& call) {
          if (call != hook || stalled) return;
          stalled = true;
          const char byte = 'x';
          if (write(entered[1], &byte, 1) != 1) _exit(4);
          std::this_thread::sleep_for(std::chrono::duration<double>(stall));
        };
        ServerConfig config;
        config.bind = "tcp://127.0.0.1:*";
        config.backend = "child";
        RobotServer server(robot, config);
        const std::string line = server.endpoint() + "\n";
        if (write(ready[1], line.data(), line.size()) != static_cast<ssize_t>(line.size()))
          _exit(4);
        std::atomic<bool> stop{false};
        server.serve(stop);
      } catch (...) {
        code = 3;
      }
      _exit(code);
    }
    close(ready[1]);
    close(entered[1]);
    entered_ = entered[0];
    char c = 0;
    while (read(ready[0], &c, 1) == 1 && c != '\n') endpoint_ += c;
    close(ready[0]);
  }
  ~ChildServer() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(entered_);
  }

  const std::string& endpoint() const { return endpoint_; }
  /// True once the robot entered the stalling call (waits at most `seconds`).
  bool wait_entered(double seconds) {
    pollfd item{entered_, POLLIN, 0};
    if (poll(&item, 1, static_cast<int>(1000 * seconds)) != 1) return false;
    char c = 0;
    return read(entered_, &c, 1) == 1;
  }
  void kill_now() { kill(pid_, SIGKILL); }
  /// The signal that ended the child (waits for it), or 0.
  int end_signal() {
    int status = 0;
    if (waitpid(pid_, &status, 0) != pid_) return 0;
    pid_ = -1;
    return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }

 private:
  pid_t pid_ = -1;
  int entered_ = -1;
  std::string endpoint_;
};

RemoteConfig client(const std::string& endpoint, double timeout) {
  RemoteConfig c;
  c.endpoint = endpoint;
  c.timeout = c.motion_timeout = timeout;
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

class ServerFault : public ::testing::TestWithParam<CallCase> {};

// Killed inside the call: the reply never comes, the connection closes, and the client says so
// at once instead of waiting out its timeout (10 s here, 60 s for a motion by default).
TEST_P(ServerFault, AServerKilledDuringTheCallEndsItAtOnceWithAConnectionError) {
  const CallCase& c = GetParam();
  ChildServer server(c.hook, 30.0);
  ASSERT_FALSE(server.endpoint().empty());
  constexpr double kTimeout = 10.0;
  RemoteRobot remote(client(server.endpoint(), kTimeout));
  std::atomic<bool> killed{false};
  std::thread killer([&] {
    if (server.wait_entered(10.0)) {
      server.kill_now();
      killed = true;
    }
  });
  const auto start = std::chrono::steady_clock::now();
  try {
    c.call(remote);
    ADD_FAILURE() << c.name << " returned from a killed server";
  } catch (const ConnectionError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no reply for"), std::string::npos) << what;
    EXPECT_NE(what.find("the connection closed during the call"), std::string::npos) << what;
    EXPECT_NE(what.find(server.endpoint()), std::string::npos) << what;
  }
  const double waited = seconds_since(start);
  killer.join();
  EXPECT_TRUE(killed) << "the robot never entered " << c.hook;
  EXPECT_EQ(server.end_signal(), SIGKILL);
  EXPECT_LT(waited, 3.0);  // milliseconds here; the rest is margin for a loaded machine
  // The next call finds no server: it is reported within the connection timeout.
  RemoteRobot again(client(server.endpoint(), 0.3));
  EXPECT_THROW(again.heartbeat(), ConnectionError);
}

// Slower than the timeout: the client stops waiting at its timeout, and works again on a fresh
// connection once the server is free.
TEST_P(ServerFault, ASlowServerMeetsTheClientTimeoutAndTheNextCallReconnects) {
  const CallCase& c = GetParam();
  constexpr double kStall = 1.5, kTimeout = 0.4;
  ChildServer server(c.hook, kStall);
  RemoteRobot remote(client(server.endpoint(), kTimeout));
  const auto start = std::chrono::steady_clock::now();
  try {
    c.call(remote);
    ADD_FAILURE() << c.name << " returned within " << kTimeout << " s from a server stalling "
                  << kStall << " s";
  } catch (const ConnectionError& e) {
    EXPECT_NE(std::string(e.what()).find("no reply"), std::string::npos) << e.what();
  }
  const double waited = seconds_since(start);
  EXPECT_TRUE(server.wait_entered(5.0));
  EXPECT_GT(waited, 0.9 * kTimeout);
  EXPECT_LT(waited, kTimeout + 1.0);
  // The stalled call ends on the server; the same client then gets answers again.
  std::this_thread::sleep_for(std::chrono::duration<double>(kStall + 0.2 - waited));
  EXPECT_EQ(remote.heartbeat(), "child");
  EXPECT_DOUBLE_EQ(remote.arm().state().q[2], 0.2);
}

INSTANTIATE_TEST_SUITE_P(
    EveryRequestType, ServerFault,
    ::testing::Values(
        CallCase{"heartbeat", "heartbeat", [](RemoteRobot& r) { r.heartbeat(); }},
        CallCase{"capture", "capture", [](RemoteRobot& r) { r.wrist_camera().capture(); }},
        CallCase{"move_to", "move_to",
                 [](RemoteRobot& r) { r.arm().move_to(fakes::some_pose(), MotionLimits{}); }},
        CallCase{"gripper_open", "gripper", [](RemoteRobot& r) { r.gripper().open(); }},
        CallCase{"gripper_close", "gripper", [](RemoteRobot& r) { r.gripper().close(40.0); }},
        CallCase{"state", "state", [](RemoteRobot& r) { r.arm().state(); }},
        CallCase{"hold", "hold", [](RemoteRobot& r) { r.arm().hold(0.1); }},
        CallCase{"prepare", "prepare",
                 [](RemoteRobot& r) {
                   r.prepare({"cracker_box", "none", 1});
                 }},
        CallCase{"truth", "truth", [](RemoteRobot& r) { r.truth()->T_world_object(1); }}),
    [](const ::testing::TestParamInfo<CallCase>& info) { return info.param.name; });

}  // namespace
}  // namespace posetriage::robot
