#include "robot/remote/remote_robot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <zmq.hpp>

#include "core/error.hpp"
#include "robot/remote/replies.hpp"
#include "robot/remote/wire.hpp"

namespace posetriage::robot {

using remote::kProtocolVersion;

struct RemoteRobot::Impl {
  class Camera : public Sensor {
   public:
    Camera(Impl& impl, wire::Camera camera) : impl_(impl), camera_(camera) {}
    Frame capture() override { return impl_.capture(camera_); }

   private:
    Impl& impl_;
    wire::Camera camera_;
  };

  class ArmLink : public Arm {
   public:
    explicit ArmLink(Impl& impl) : impl_(impl) {}
    MotionResult move_to(const Eigen::Isometry3d& T, const MotionLimits& limits) override {
      return impl_.move_to(T, limits);
    }
    ArmState state() const override { return impl_.state(); }
    void hold(double seconds) override { impl_.hold(seconds); }

   private:
    Impl& impl_;
  };

  class GripperLink : public Gripper {
   public:
    explicit GripperLink(Impl& impl) : impl_(impl) {}
    GraspState open() override { return impl_.gripper(wire::GripperCommand::OPEN, 0.0); }
    GraspState close(double force) override {
      return impl_.gripper(wire::GripperCommand::CLOSE, force);
    }

   private:
    Impl& impl_;
  };

  class TruthLink : public Truth {
   public:
    explicit TruthLink(Impl& impl) : impl_(impl) {}
    Eigen::Isometry3d T_world_object(int id) const override { return impl_.truth(id).first; }
    bool fingers_touch(int id) const override { return impl_.truth(id).second; }
    /// Asks the server: an id it does not know is answered MALFORMED.
    bool has_object(int id) const override {
      try {
        impl_.truth(id);
        return true;
      } catch (const RemoteCallError&) {
        return false;
      }
    }

   private:
    Impl& impl_;
  };

  explicit Impl(RemoteConfig c)
      : config(std::move(c)),
        wrist(*this, wire::WRIST),
        scene(*this, wire::SCENE),
        arm(*this),
        hand(*this),
        truth_link(*this) {
    if (config.endpoint.empty())
      throw core::InputError("--endpoint", "must name the robot server, e.g. tcp://HOST:5555");
    const std::string bad = endpoint_problem(config.endpoint, false);
    if (!bad.empty()) throw core::InputError("--endpoint", bad);
    for (const auto& [key, value] :
         {std::pair<const char*, double>{"robot.remote.timeout", config.timeout},
          std::pair<const char*, double>{"robot.remote.motion_timeout", config.motion_timeout}}) {
      if (!(std::isfinite(value) && value > 0.0 && value <= kMaxTimeout)) {
        std::ostringstream text;
        text << "must lie in (0, " << kMaxTimeout << "] s, got " << value;
        throw core::InputError(key, text.str());
      }
    }
    if (const auto p = check_safety_limits(config.safety))
      throw core::InputError("robot.safety." + p->key, p->message);
  }

  std::string where() const { return "robot server " + config.endpoint; }

  // A REQ socket to the server and a monitor of its connection (ZeroMQ's socket monitor), so
  // that the server's end closing during a call (a killed process) ends the call at once.
  struct Link {
    Link(zmq::context_t& context, const std::string& endpoint, const std::string& monitor_endpoint)
        : req(context, zmq::socket_type::req), monitor(context, zmq::socket_type::pair) {
      req.set(zmq::sockopt::linger, 0);
      // Queue a request only on a completed connection: until then the socket is not writable.
      req.set(zmq::sockopt::immediate, 1);
      // A bigger reply makes ZeroMQ drop the connection before reading it.
      req.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(remote::kMaxReplyBytes));
      if (zmq_socket_monitor(req.handle(), monitor_endpoint.c_str(), ZMQ_EVENT_DISCONNECTED) != 0) {
        throw zmq::error_t();
      }
      monitor.set(zmq::sockopt::linger, 0);
      monitor.connect(monitor_endpoint);
      req.connect(endpoint);
    }
    // Reads the monitor's pending events (two frames each); true if a connection closed.
    bool closed() {
      bool any = false;
      zmq::message_t event;
      while (monitor.recv(event, zmq::recv_flags::dontwait)) {
        std::uint16_t id = 0;
        if (event.size() >= sizeof(id)) std::memcpy(&id, event.data(), sizeof(id));
        any = any || id == ZMQ_EVENT_DISCONNECTED;
        while (event.more() && monitor.recv(event, zmq::recv_flags::dontwait)) {
        }
      }
      return any;
    }
    zmq::socket_t req;
    zmq::socket_t monitor;
  };

  // One request, one reply (ZeroMQ REQ). The connection must stand within `timeout` (an absent
  // server is reported then, whatever the call), the reply must come within the call's
  // `timeout`, and a connection that closes meanwhile ends the call. Every failure closes the
  // socket, so that the next call starts on a fresh connection instead of a REQ socket stuck
  // waiting.
  wire::Reply call(wire::Request& request, double timeout, const char* what) {
    request.set_version(kProtocolVersion);
    std::string bytes;
    request.SerializeToString(&bytes);
    if (!link) {
      try {
        link =
            std::make_unique<Link>(context, config.endpoint,
                                   "inproc://posetriage-remote-monitor-" + std::to_string(++links));
      } catch (const zmq::error_t& e) {
        link.reset();
        throw core::InputError(
            "--endpoint", "'" + config.endpoint + "' is not a ZeroMQ endpoint (" + e.what() + ")");
      }
    }
    ++calls;
    const auto fail = [&](const std::string& why, double waited) {
      link.reset();
      std::ostringstream text;
      text << where() << ": no reply for '" << what << "' (" << why << waited
           << " s); the next call reconnects";
      return ConnectionError(text.str());
    };
    const auto now = std::chrono::steady_clock::now;
    const auto ms_until = [&](std::chrono::steady_clock::time_point t) {
      return std::chrono::milliseconds(std::max<long>(
          0, std::chrono::duration_cast<std::chrono::milliseconds>(t - now()).count()));
    };
    const double connect_timeout = std::min(timeout, config.timeout);
    const auto start = now();
    const auto connected_by =
        start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(connect_timeout));
    const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(timeout));
    // Connected, then sent; closings before this call are of no concern.
    zmq::pollitem_t out_item{link->req.handle(), 0, ZMQ_POLLOUT, 0};
    if (zmq::poll(&out_item, 1, ms_until(connected_by)) == 0) {
      throw fail("no connection within the timeout of ", connect_timeout);
    }
    link->closed();
    if (!link->req.send(zmq::buffer(bytes), zmq::send_flags::dontwait)) {
      throw fail("could not send within the timeout of ", connect_timeout);
    }
    // The reply, unless the connection closes first.
    zmq::pollitem_t items[2] = {{link->req.handle(), 0, ZMQ_POLLIN, 0},
                                {link->monitor.handle(), 0, ZMQ_POLLIN, 0}};
    for (;;) {
      if (zmq::poll(items, 2, ms_until(deadline)) == 0) throw fail("timeout ", timeout);
      if (items[0].revents & ZMQ_POLLIN) break;
      if (link->closed()) {
        throw fail("the connection closed during the call, after ",
                   std::chrono::duration<double>(now() - start).count());
      }
    }
    zmq::message_t message;
    if (!link->req.recv(message, zmq::recv_flags::dontwait)) throw fail("timeout ", timeout);
    if (message.more()) {
      link.reset();
      throw RemoteCallError(where() + ": the reply to '" + what + "' is not one message frame");
    }
    try {
      return remote::parse_reply(message.data(), message.size(), where(), what);
    } catch (const RemoteCallError&) {
      link.reset();  // whatever the server does, start afresh
      throw;
    }
  }

  wire::Reply heartbeat_reply() {
    wire::Request request;
    request.mutable_heartbeat();
    return call(request, config.timeout, "heartbeat");
  }

  remote::HeartbeatInfo heartbeat() {
    const remote::HeartbeatInfo info = remote::decode_heartbeat(heartbeat_reply(), where());
    has_truth = info.truth;
    return info;
  }

  SceneInfo prepare(const SceneRequest& scene_request) {
    wire::Request request;
    wire::Prepare* p = request.mutable_prepare();
    p->set_object(scene_request.object);
    p->set_error_case(scene_request.error_case);
    p->set_seed(scene_request.seed);
    return remote::decode_prepare(call(request, config.motion_timeout, "prepare"), where());
  }

  Frame capture(wire::Camera camera) {
    wire::Request request;
    wire::Capture* c = request.mutable_capture();
    c->set_camera(camera);
    c->set_encoding(wire::FLOAT32_M);
    c->set_with_rgb(true);
    c->set_with_segmentation(true);
    c->set_with_points(config.points);
    return remote::decode_capture(call(request, config.timeout, "capture"), where());
  }

  MotionResult move_to(const Eigen::Isometry3d& T, const MotionLimits& limits) {
    MotionResult result;
    result.message = safety_violation(T, limits, config.safety);
    if (!result.message.empty()) {
      // Refused here: nothing is sent.
      ++refused;
      result.status = MotionStatus::refused;
      result.T_world_ee = state().T_world_ee;
      return result;
    }
    wire::Request request;
    wire::MoveTo* m = request.mutable_move_to();
    remote::put_pose(T, m->mutable_t_world_ee());
    m->set_max_linear_speed(limits.max_linear_speed);
    m->set_max_angular_speed(limits.max_angular_speed);
    m->set_stop_on_contact(limits.stop_on_contact);
    m->set_plan_only(limits.plan_only);
    return remote::decode_move_to(call(request, config.motion_timeout, "move_to"), where());
  }

  ArmState state() {
    wire::Request request;
    request.mutable_state();
    return remote::decode_state(call(request, config.timeout, "state"), where());
  }

  void hold(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0.0 || seconds > 60.0) {
      std::ostringstream text;
      text << "seconds must lie in [0, 60], got " << seconds;
      throw core::InputError("hold", text.str());
    }
    wire::Request request;
    request.mutable_hold()->set_seconds(seconds);
    remote::decode_hold(call(request, config.motion_timeout + seconds, "hold"), where());
  }

  GraspState gripper(wire::GripperCommand::Action action, double force) {
    if (action == wire::GripperCommand::CLOSE &&
        !(std::isfinite(force) && force > 0.0 && force <= config.safety.max_grip_force)) {
      std::ostringstream text;
      text << "force must lie in (0, " << config.safety.max_grip_force << "] N, got " << force;
      throw core::InputError("gripper", text.str());
    }
    wire::Request request;
    request.mutable_gripper()->set_action(action);
    request.mutable_gripper()->set_force(force);
    const char* what = action == wire::GripperCommand::OPEN ? "gripper open" : "gripper close";
    return remote::decode_gripper(call(request, config.motion_timeout, what), where(), what);
  }

  std::pair<Eigen::Isometry3d, bool> truth(int object_id) {
    wire::Request request;
    request.mutable_truth()->set_object_id(object_id);
    return remote::decode_truth(call(request, config.timeout, "truth"), where());
  }

  RemoteConfig config;
  zmq::context_t context;
  std::unique_ptr<Link> link;
  std::size_t links = 0;  // sockets opened (names their monitors)
  std::size_t calls = 0, refused = 0;
  std::optional<bool> has_truth;
  Camera wrist, scene;
  ArmLink arm;
  GripperLink hand;
  TruthLink truth_link;
};

std::string endpoint_problem(const std::string& endpoint, bool bind) {
  const std::string usage =
      bind ? "tcp://HOST:PORT (PORT 1-65535, or * for a free one), ipc://PATH or inproc://NAME"
           : "tcp://HOST:PORT (PORT 1-65535), ipc://PATH or inproc://NAME";
  const auto bad = [&](const std::string& why) {
    return "'" + remote::clip_text(endpoint, remote::kMaxNameBytes) + "' " + why +
           "; an endpoint is " + usage;
  };
  for (const char* scheme : {"ipc://", "inproc://"}) {
    const std::string prefix = scheme;
    if (endpoint.rfind(prefix, 0) == 0)
      return endpoint.size() > prefix.size() ? "" : bad("names nothing");
  }
  if (endpoint.rfind("tcp://", 0) != 0) return bad("is not a ZeroMQ endpoint");
  const std::size_t colon = endpoint.rfind(':');
  if (colon < 6) return bad("has no port");
  const std::string host = endpoint.substr(6, colon - 6), port = endpoint.substr(colon + 1);
  if (host.empty()) return bad("names no host");
  if (bind && port == "*") return "";
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    return bad("has no port number");
  }
  const long number = std::stol(port);
  if (number < 1 || number > 65535) return bad("has port " + port + ", outside 1-65535");
  return "";
}

RemoteRobot::RemoteRobot(RemoteConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
RemoteRobot::~RemoteRobot() = default;

SceneInfo RemoteRobot::prepare(const SceneRequest& request) { return impl_->prepare(request); }
Sensor& RemoteRobot::wrist_camera() { return impl_->wrist; }
Sensor* RemoteRobot::scene_camera() { return &impl_->scene; }
Arm& RemoteRobot::arm() { return impl_->arm; }
Gripper& RemoteRobot::gripper() { return impl_->hand; }
const Truth* RemoteRobot::truth() const {
  if (!impl_->has_truth) impl_->heartbeat();
  return *impl_->has_truth ? &impl_->truth_link : nullptr;
}
std::string RemoteRobot::heartbeat() { return impl_->heartbeat().backend; }
std::size_t RemoteRobot::calls() const { return impl_->calls; }
std::size_t RemoteRobot::refused_locally() const { return impl_->refused; }

}  // namespace posetriage::robot
