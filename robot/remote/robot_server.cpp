#include "robot/remote/robot_server.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <iostream>
#include <mutex>
#include <sstream>
#include <utility>
#include <zmq.hpp>

#include "core/error.hpp"
#include "robot/remote/remote_robot.hpp"
#include "robot/remote/wire.hpp"

namespace posetriage::robot {

using remote::kProtocolVersion;

namespace {

// A reply other than OK: the status and the text for people.
struct Refusal {
  wire::Status status;
  std::string error;
};

const char* call_name(wire::Request::CallCase c) {
  switch (c) {
    case wire::Request::kHeartbeat:
      return "heartbeat";
    case wire::Request::kCapture:
      return "capture";
    case wire::Request::kMoveTo:
      return "move_to";
    case wire::Request::kGripper:
      return "gripper";
    case wire::Request::kState:
      return "state";
    case wire::Request::kHold:
      return "hold";
    case wire::Request::kPrepare:
      return "prepare";
    case wire::Request::kTruth:
      return "truth";
    case wire::Request::CALL_NOT_SET:
      break;
  }
  return "malformed";
}

}  // namespace

struct RobotServer::Impl {
  Impl(Robot& r, ServerConfig c)
      : robot(r), config(std::move(c)), socket(context, zmq::socket_type::rep) {
    const std::string bad_bind = endpoint_problem(config.bind, true);
    if (!bad_bind.empty()) throw core::InputError("--bind", bad_bind);
    if (const auto p = check_safety_limits(config.safety))
      throw core::InputError("robot.safety." + p->key, p->message);
    socket.set(zmq::sockopt::linger, 0);
    // A bigger request makes ZeroMQ drop that connection before reading it: nothing is allocated.
    socket.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(remote::kMaxRequestBytes));
    try {
      socket.bind(config.bind);
    } catch (const zmq::error_t& e) {
      throw core::InputError("--bind", "cannot bind '" + config.bind + "': " + e.what());
    }
  }

  void count(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    ++counts[name];
  }

  // The body of an OK reply, or throws Refusal.
  void answer(const wire::Request& request, wire::Reply& reply) {
    switch (request.call_case()) {
      case wire::Request::kHeartbeat: {
        wire::HeartbeatReply* h = reply.mutable_heartbeat();
        h->set_server("posetriage robot-server");
        h->set_backend(remote::clip_text(config.backend, remote::kMaxNameBytes));
        h->set_stamp(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
        h->set_calls(served);
        h->set_truth(robot.truth() != nullptr);
        return;
      }
      case wire::Request::kCapture: {
        const wire::Capture& c = request.capture();
        if (!wire::Camera_IsValid(c.camera()))
          throw Refusal{wire::MALFORMED, "capture.camera: unknown camera"};
        if (!wire::DepthEncoding_IsValid(c.encoding())) {
          throw Refusal{wire::MALFORMED, "capture.encoding: unknown encoding"};
        }
        Sensor* sensor = c.camera() == wire::WRIST ? &robot.wrist_camera() : robot.scene_camera();
        if (!sensor) throw Refusal{wire::UNSUPPORTED, "this robot has no scene camera"};
        remote::put_frame(sensor->capture(), c, reply.mutable_frame());
        return;
      }
      case wire::Request::kMoveTo: {
        const wire::MoveTo& m = request.move_to();
        if (!m.has_t_world_ee()) throw Refusal{wire::MALFORMED, "move_to.T_world_ee: missing"};
        // Finite values first (a NaN is unsafe, not merely malformed), then a proper rotation.
        for (const double v : m.t_world_ee().m()) {
          if (!std::isfinite(v)) throw Refusal{wire::REFUSED, "the target pose is not finite"};
        }
        const Eigen::Isometry3d T = remote::get_pose(m.t_world_ee(), "move_to.T_world_ee");
        MotionLimits limits;
        limits.max_linear_speed = m.max_linear_speed();
        limits.max_angular_speed = m.max_angular_speed();
        limits.stop_on_contact = m.stop_on_contact();
        limits.plan_only = m.plan_only();
        const std::string unsafe = safety_violation(T, limits, config.safety);
        if (!unsafe.empty()) throw Refusal{wire::REFUSED, unsafe};
        const MotionResult r = robot.arm().move_to(T, limits);
        if (r.status == MotionStatus::refused) throw Refusal{wire::REFUSED, r.message};
        wire::MotionReply* out = reply.mutable_motion();
        out->set_status(r.status == MotionStatus::reached       ? wire::REACHED
                        : r.status == MotionStatus::unreachable ? wire::UNREACHABLE
                                                                : wire::COLLISION);
        out->set_message(remote::clip_text(r.message, remote::kMaxErrorBytes));
        remote::put_pose(r.T_world_ee, out->mutable_t_world_ee());
        out->set_duration(r.duration);
        if (r.contact_tcp) {
          for (int k = 0; k < 3; ++k) out->add_contact_tcp((*r.contact_tcp)[k]);
        }
        return;
      }
      case wire::Request::kGripper: {
        const wire::GripperCommand& g = request.gripper();
        GraspState s;
        if (g.action() == wire::GripperCommand::OPEN) {
          s = robot.gripper().open();
        } else if (g.action() == wire::GripperCommand::CLOSE) {
          if (!(std::isfinite(g.force()) && g.force() > 0.0 &&
                g.force() <= config.safety.max_grip_force)) {
            std::ostringstream text;
            text << "gripper.force must lie in (0, " << config.safety.max_grip_force << "] N, got "
                 << g.force();
            throw Refusal{wire::REFUSED, text.str()};
          }
          s = robot.gripper().close(g.force());
        } else {
          throw Refusal{wire::MALFORMED,
                        "gripper.action: unknown action " + std::to_string(g.action())};
        }
        reply.mutable_gripper()->set_width(s.width);
        reply.mutable_gripper()->set_in_contact(s.in_contact);
        return;
      }
      case wire::Request::kState:
        remote::put_arm_state(robot.arm().state(), reply.mutable_state());
        return;
      case wire::Request::kHold: {
        const double seconds = request.hold().seconds();
        if (!(std::isfinite(seconds) && seconds >= 0.0 && seconds <= 60.0)) {
          std::ostringstream text;
          text << "hold.seconds must lie in [0, 60], got " << seconds;
          throw Refusal{wire::REFUSED, text.str()};
        }
        robot.arm().hold(seconds);
        return;
      }
      case wire::Request::kPrepare: {
        const wire::Prepare& p = request.prepare();
        for (const auto& [field, text] :
             {std::pair<const char*, const std::string*>{"prepare.object", &p.object()},
              std::pair<const char*, const std::string*>{"prepare.error_case", &p.error_case()}}) {
          if (text->size() > remote::kMaxNameBytes) {
            throw Refusal{wire::MALFORMED, std::string(field) + ": " +
                                               std::to_string(text->size()) + " bytes, at most " +
                                               std::to_string(remote::kMaxNameBytes)};
          }
        }
        remote::put_scene_info(robot.prepare({p.object(), p.error_case(), p.seed()}),
                               reply.mutable_scene());
        return;
      }
      case wire::Request::kTruth: {
        const Truth* truth = robot.truth();
        if (!truth) throw Refusal{wire::UNSUPPORTED, "this robot has no ground truth (hardware)"};
        const int id = request.truth().object_id();
        if (!truth->has_object(id)) {
          throw Refusal{wire::MALFORMED,
                        "truth.object_id: no object " + std::to_string(id) + " in the scene"};
        }
        remote::put_pose(truth->T_world_object(id),
                         reply.mutable_truth()->mutable_t_world_object());
        reply.mutable_truth()->set_fingers_touch(truth->fingers_touch(id));
        return;
      }
      case wire::Request::CALL_NOT_SET:
        break;
    }
    throw Refusal{wire::MALFORMED, "the request names no call"};
  }

  std::string handle(const std::string& bytes) {
    const auto start = std::chrono::steady_clock::now();
    wire::Reply reply;
    reply.set_version(kProtocolVersion);
    wire::Request request;
    std::string name = "malformed";
    try {
      // Size first (ZeroMQ enforces it on the socket; other transports rely on this), then the
      // bytes, then the version: absent (0, as in an empty message) is malformed, another is not
      // ours.
      if (bytes.size() > remote::kMaxRequestBytes) {
        throw Refusal{wire::MALFORMED, "the request has " + std::to_string(bytes.size()) +
                                           " bytes, at most " +
                                           std::to_string(remote::kMaxRequestBytes)};
      }
      if (bytes.empty()) throw Refusal{wire::MALFORMED, "the request is empty"};
      if (!request.ParseFromString(bytes)) {
        throw Refusal{wire::MALFORMED, "the request (" + std::to_string(bytes.size()) +
                                           " bytes) is not a posetriage robot message"};
      }
      if (request.version() == 0) {
        throw Refusal{wire::MALFORMED,
                      "the request carries no version (this server speaks version " +
                          std::to_string(kProtocolVersion) + ")"};
      }
      if (request.version() != kProtocolVersion) {
        name = "wrong_version";
        throw Refusal{wire::WRONG_VERSION,
                      "this server speaks protocol version " + std::to_string(kProtocolVersion) +
                          ", the request version " + std::to_string(request.version())};
      }
      if (request.call_case() != wire::Request::CALL_NOT_SET) name = call_name(request.call_case());
      answer(request, reply);
      reply.set_status(wire::OK);
    } catch (const Refusal& r) {
      reply.clear_result();
      reply.set_status(r.status);
      reply.set_error(remote::clip_text(r.error, remote::kMaxErrorBytes));
    } catch (const remote::ProtocolError& e) {
      reply.clear_result();
      reply.set_status(wire::MALFORMED);
      reply.set_error(remote::clip_text(e.what(), remote::kMaxErrorBytes));
    } catch (const core::InputError& e) {
      reply.clear_result();
      reply.set_status(wire::MALFORMED);
      reply.set_error(remote::clip_text(e.what(), remote::kMaxErrorBytes));
    } catch (const UnsupportedError& e) {
      reply.clear_result();
      reply.set_status(wire::UNSUPPORTED);
      reply.set_error(remote::clip_text(e.what(), remote::kMaxErrorBytes));
    } catch (const std::exception& e) {
      reply.clear_result();
      reply.set_status(wire::FAILED);
      reply.set_error(remote::clip_text(e.what(), remote::kMaxErrorBytes));
    }
    ++served;
    count(name);
    if (config.verbose) {
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      std::cerr << "robot-server: " << name << " -> " << remote::status_name(reply.status()) << " ("
                << ms << " ms)" << (reply.error().empty() ? "" : ": " + reply.error()) << "\n";
    }
    std::string out;
    reply.SerializeToString(&out);
    return out;
  }

  void serve(const std::atomic<bool>& stop) {
    while (!stop.load()) {
      zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
      try {
        if (zmq::poll(&item, 1, std::chrono::milliseconds(100)) == 0) continue;
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;  // a signal: look at `stop` again
        throw;
      }
      zmq::message_t message;
      if (!socket.recv(message, zmq::recv_flags::dontwait)) continue;
      std::string bytes(static_cast<const char*>(message.data()), message.size());
      bool multipart = false;
      while (message.more()) {  // a request is one frame; drain the rest
        multipart = true;
        if (!socket.recv(message, zmq::recv_flags::none)) break;
      }
      std::string out;
      if (multipart) {
        wire::Reply reply;
        reply.set_version(kProtocolVersion);
        reply.set_status(wire::MALFORMED);
        reply.set_error("a request is one message frame, got several");
        reply.SerializeToString(&out);
        count("malformed");
      } else {
        out = handle(bytes);
      }
      socket.send(zmq::buffer(out), zmq::send_flags::none);
    }
  }

  Robot& robot;
  ServerConfig config;
  zmq::context_t context;
  zmq::socket_t socket;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::uint64_t served = 0;
  std::mutex mutex;
  std::map<std::string, std::size_t> counts;
};

RobotServer::RobotServer(Robot& robot, ServerConfig config)
    : impl_(std::make_unique<Impl>(robot, std::move(config))) {}
RobotServer::~RobotServer() = default;

std::string RobotServer::endpoint() const { return impl_->socket.get(zmq::sockopt::last_endpoint); }
void RobotServer::serve(const std::atomic<bool>& stop) { impl_->serve(stop); }
std::string RobotServer::handle(const std::string& request) { return impl_->handle(request); }
std::map<std::string, std::size_t> RobotServer::counts() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

}  // namespace posetriage::robot
