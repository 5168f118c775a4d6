#include "robot/remote/remote_robot.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <zmq.hpp>

#include "core/error.hpp"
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
    MotionResult move_to(const Eigen::Isometry3d& T, const MotionLimits& limits) override { return impl_.move_to(T, limits); }
    ArmState state() const override { return impl_.state(); }
    void hold(double seconds) override { impl_.hold(seconds); }

   private:
    Impl& impl_;
  };

  class GripperLink : public Gripper {
   public:
    explicit GripperLink(Impl& impl) : impl_(impl) {}
    GraspState open() override { return impl_.gripper(wire::GripperCommand::OPEN, 0.0); }
    GraspState close(double force) override { return impl_.gripper(wire::GripperCommand::CLOSE, force); }

   private:
    Impl& impl_;
  };

  class TruthLink : public Truth {
   public:
    explicit TruthLink(Impl& impl) : impl_(impl) {}
    Eigen::Isometry3d T_world_object(int id) const override { return impl_.truth(id).first; }
    bool fingers_touch(int id) const override { return impl_.truth(id).second; }

   private:
    Impl& impl_;
  };

  explicit Impl(RemoteConfig c)
      : config(std::move(c)), wrist(*this, wire::WRIST), scene(*this, wire::SCENE), arm(*this), hand(*this), truth_link(*this) {
    if (config.endpoint.empty()) throw core::InputError("--endpoint", "must name the robot server, e.g. tcp://HOST:5555");
    if (!(config.timeout > 0.0) || !(config.motion_timeout > 0.0)) {
      throw core::InputError("remote timeouts", "must be positive");
    }
  }

  std::string where() const { return "robot server " + config.endpoint; }

  // One request, one reply (ZeroMQ REQ). A missing reply closes the socket, so that the next
  // call starts on a fresh connection instead of a REQ socket stuck waiting.
  wire::Reply call(wire::Request& request, double timeout, const char* what) {
    request.set_version(kProtocolVersion);
    std::string bytes;
    request.SerializeToString(&bytes);
    if (!socket) {
      socket = std::make_unique<zmq::socket_t>(context, zmq::socket_type::req);
      socket->set(zmq::sockopt::linger, 0);
      try {
        socket->connect(config.endpoint);
      } catch (const zmq::error_t& e) {
        socket.reset();
        throw core::InputError("--endpoint", "'" + config.endpoint + "' is not a ZeroMQ endpoint (" + e.what() + ")");
      }
    }
    ++calls;
    const auto fail = [&](const std::string& why) {
      socket.reset();
      std::ostringstream text;
      text << where() << ": " << why << " for '" << what << "' (timeout " << timeout
           << " s); the next call reconnects";
      return ConnectionError(text.str());
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    const auto left = [&] {
      return std::max<long>(0, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
    };
    zmq::pollitem_t out_item{socket->handle(), 0, ZMQ_POLLOUT, 0};
    if (zmq::poll(&out_item, 1, std::chrono::milliseconds(left())) == 0) throw fail("could not send");
    if (!socket->send(zmq::buffer(bytes), zmq::send_flags::dontwait)) throw fail("could not send");
    zmq::pollitem_t in_item{socket->handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&in_item, 1, std::chrono::milliseconds(left())) == 0) throw fail("no reply");
    zmq::message_t message;
    if (!socket->recv(message, zmq::recv_flags::dontwait)) throw fail("no reply");
    wire::Reply reply;
    if (message.more() || !reply.ParseFromArray(message.data(), static_cast<int>(message.size()))) {
      socket.reset();
      throw RemoteCallError(where() + ": the reply to '" + what + "' is not a posetriage robot message");
    }
    if (reply.version() != kProtocolVersion) {
      throw RemoteCallError(where() + " speaks protocol version " + std::to_string(reply.version()) +
                            ", this client " + std::to_string(kProtocolVersion));
    }
    if (reply.status() == wire::UNSUPPORTED) throw UnsupportedError(where() + ": " + reply.error());
    if (reply.status() != wire::OK && reply.status() != wire::REFUSED) {
      throw RemoteCallError(where() + " answered '" + what + "' with " + remote::status_name(reply.status()) + ": " +
                            reply.error());
    }
    return reply;
  }

  // A reply body the protocol promises for an OK status; its absence breaks the protocol.
  template <typename Has>
  void expect(const wire::Reply& reply, Has has, const char* what) {
    if (reply.status() == wire::OK && !has(reply)) {
      throw RemoteCallError(where() + ": the reply to '" + what + "' carries no result");
    }
  }

  template <typename Decode>
  auto decoded(Decode decode, const char* what) -> decltype(decode()) {
    try {
      return decode();
    } catch (const remote::ProtocolError& e) {
      throw RemoteCallError(where() + ": the reply to '" + what + "' breaks the protocol: " + e.what());
    }
  }

  wire::Reply heartbeat() {
    wire::Request request;
    request.mutable_heartbeat();
    wire::Reply reply = call(request, config.timeout, "heartbeat");
    expect(reply, [](const wire::Reply& r) { return r.has_heartbeat(); }, "heartbeat");
    has_truth = reply.heartbeat().truth();
    return reply;
  }

  SceneInfo prepare(const SceneRequest& scene_request) {
    wire::Request request;
    wire::Prepare* p = request.mutable_prepare();
    p->set_object(scene_request.object);
    p->set_error_case(scene_request.error_case);
    p->set_seed(scene_request.seed);
    wire::Reply reply = call(request, config.motion_timeout, "prepare");
    expect(reply, [](const wire::Reply& r) { return r.has_scene(); }, "prepare");
    if (reply.status() == wire::REFUSED) throw RemoteCallError(where() + " refused 'prepare': " + reply.error());
    return decoded([&] { return remote::get_scene_info(reply.scene()); }, "prepare");
  }

  Frame capture(wire::Camera camera) {
    wire::Request request;
    wire::Capture* c = request.mutable_capture();
    c->set_camera(camera);
    c->set_encoding(wire::FLOAT32_M);
    c->set_with_rgb(true);
    c->set_with_segmentation(true);
    c->set_with_points(config.points);
    wire::Reply reply = call(request, config.timeout, "capture");
    expect(reply, [](const wire::Reply& r) { return r.has_frame(); }, "capture");
    return decoded([&] { return remote::get_frame(reply.frame()); }, "capture");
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
    wire::Reply reply = call(request, config.motion_timeout, "move_to");
    if (reply.status() == wire::REFUSED) {
      result.status = MotionStatus::refused;
      result.message = "the server refused: " + reply.error();
      return result;
    }
    expect(reply, [](const wire::Reply& r) { return r.has_motion(); }, "move_to");
    const wire::MotionReply& motion = reply.motion();
    switch (motion.status()) {
      case wire::REACHED:
        result.status = MotionStatus::reached;
        break;
      case wire::UNREACHABLE:
        result.status = MotionStatus::unreachable;
        break;
      case wire::COLLISION:
        result.status = MotionStatus::collision;
        break;
      default:
        throw RemoteCallError(where() + ": unknown motion status " + std::to_string(motion.status()));
    }
    result.message = motion.message();
    result.T_world_ee = decoded([&] { return remote::get_pose(motion.t_world_ee(), "motion.T_world_ee"); }, "move_to");
    result.duration = motion.duration();
    if (motion.contact_tcp_size() != 0) {
      const auto& c = motion.contact_tcp();
      if (c.size() != 3 || !std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
        throw RemoteCallError(where() + ": motion.contact_tcp must be three finite numbers");
      result.contact_tcp = Eigen::Vector3d(c[0], c[1], c[2]);
    }
    return result;
  }

  ArmState state() {
    wire::Request request;
    request.mutable_state();
    wire::Reply reply = call(request, config.timeout, "state");
    expect(reply, [](const wire::Reply& r) { return r.has_state(); }, "state");
    return decoded([&] { return remote::get_arm_state(reply.state()); }, "state");
  }

  void hold(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0.0 || seconds > 60.0) {
      throw core::InputError("hold", "seconds must lie in [0, 60], got " + std::to_string(seconds));
    }
    wire::Request request;
    request.mutable_hold()->set_seconds(seconds);
    const wire::Reply reply = call(request, config.motion_timeout + seconds, "hold");
    if (reply.status() == wire::REFUSED) throw RemoteCallError(where() + " refused 'hold': " + reply.error());
  }

  GraspState gripper(wire::GripperCommand::Action action, double force) {
    if (action == wire::GripperCommand::CLOSE && !(std::isfinite(force) && force > 0.0 && force <= config.safety.max_grip_force)) {
      throw core::InputError("gripper", "force must lie in (0, " + std::to_string(config.safety.max_grip_force) + "] N, got " +
                                            std::to_string(force));
    }
    wire::Request request;
    request.mutable_gripper()->set_action(action);
    request.mutable_gripper()->set_force(force);
    const char* what = action == wire::GripperCommand::OPEN ? "gripper open" : "gripper close";
    wire::Reply reply = call(request, config.motion_timeout, what);
    if (reply.status() == wire::REFUSED) throw RemoteCallError(where() + " refused '" + what + "': " + reply.error());
    expect(reply, [](const wire::Reply& r) { return r.has_gripper(); }, what);
    return {reply.gripper().width(), reply.gripper().in_contact()};
  }

  std::pair<Eigen::Isometry3d, bool> truth(int object_id) {
    wire::Request request;
    request.mutable_truth()->set_object_id(object_id);
    wire::Reply reply = call(request, config.timeout, "truth");
    expect(reply, [](const wire::Reply& r) { return r.has_truth(); }, "truth");
    const Eigen::Isometry3d T =
        decoded([&] { return remote::get_pose(reply.truth().t_world_object(), "truth.T_world_object"); }, "truth");
    return {T, reply.truth().fingers_touch()};
  }

  RemoteConfig config;
  zmq::context_t context;
  std::unique_ptr<zmq::socket_t> socket;
  std::size_t calls = 0, refused = 0;
  std::optional<bool> has_truth;
  Camera wrist, scene;
  ArmLink arm;
  GripperLink hand;
  TruthLink truth_link;
};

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
std::string RemoteRobot::heartbeat() { return impl_->heartbeat().heartbeat().backend(); }
std::size_t RemoteRobot::calls() const { return impl_->calls; }
std::size_t RemoteRobot::refused_locally() const { return impl_->refused; }

}  // namespace posetriage::robot
