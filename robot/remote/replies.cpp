#include "robot/remote/replies.hpp"

#include <cmath>

#include "robot/remote/remote_robot.hpp"
#include "robot/remote/wire.hpp"

namespace posetriage::robot::remote {

namespace {

// REFUSED ends a call that cannot be refused partially (everything but move_to).
void refuse(const wire::Reply& reply, const std::string& where, const std::string& what) {
  if (reply.status() == wire::REFUSED) {
    throw RemoteCallError(where + " refused '" + what +
                          "': " + clip_text(reply.error(), kMaxErrorBytes));
  }
}

// A reply body the protocol promises for an OK status; its absence breaks the protocol.
void expect(bool has, const std::string& where, const std::string& what) {
  if (!has) throw RemoteCallError(where + ": the reply to '" + what + "' carries no result");
}

// A decoder's ProtocolError as the client reports it.
template <typename Decode>
auto decoded(Decode decode, const std::string& where, const std::string& what)
    -> decltype(decode()) {
  try {
    return decode();
  } catch (const ProtocolError& e) {
    throw RemoteCallError(where + ": the reply to '" + what + "' breaks the protocol: " + e.what());
  }
}

}  // namespace

wire::Reply parse_reply(const void* data, std::size_t size, const std::string& where,
                        const std::string& what) {
  wire::Reply reply;
  if (size > kMaxReplyBytes || !reply.ParseFromArray(data, static_cast<int>(size))) {
    throw RemoteCallError(where + ": the reply to '" + what +
                          "' is not a posetriage robot message");
  }
  if (reply.version() != kProtocolVersion) {
    throw RemoteCallError(where + " speaks protocol version " + std::to_string(reply.version()) +
                          ", this client " + std::to_string(kProtocolVersion));
  }
  const std::string error = clip_text(reply.error(), kMaxErrorBytes);
  if (reply.status() == wire::UNSUPPORTED) throw UnsupportedError(where + ": " + error);
  if (reply.status() != wire::OK && reply.status() != wire::REFUSED) {
    throw RemoteCallError(where + " answered '" + what + "' with " + status_name(reply.status()) +
                          ": " + error);
  }
  return reply;
}

HeartbeatInfo decode_heartbeat(const wire::Reply& reply, const std::string& where) {
  refuse(reply, where, "heartbeat");
  expect(reply.has_heartbeat(), where, "heartbeat");
  return {clip_text(reply.heartbeat().backend(), kMaxNameBytes), reply.heartbeat().truth()};
}

SceneInfo decode_prepare(const wire::Reply& reply, const std::string& where) {
  refuse(reply, where, "prepare");
  expect(reply.has_scene(), where, "prepare");
  return decoded([&] { return get_scene_info(reply.scene()); }, where, "prepare");
}

Frame decode_capture(const wire::Reply& reply, const std::string& where) {
  refuse(reply, where, "capture");
  expect(reply.has_frame(), where, "capture");
  return decoded([&] { return get_frame(reply.frame()); }, where, "capture");
}

MotionResult decode_move_to(const wire::Reply& reply, const std::string& where) {
  MotionResult result;
  if (reply.status() == wire::REFUSED) {
    result.status = MotionStatus::refused;
    result.message = "the server refused: " + clip_text(reply.error(), kMaxErrorBytes);
    return result;
  }
  expect(reply.has_motion(), where, "move_to");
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
      throw RemoteCallError(where + ": unknown motion status " + std::to_string(motion.status()));
  }
  result.message = clip_text(motion.message(), kMaxErrorBytes);
  result.T_world_ee =
      decoded([&] { return get_pose(motion.t_world_ee(), "motion.T_world_ee"); }, where, "move_to");
  if (!(std::isfinite(motion.duration()) && motion.duration() >= 0.0)) {
    throw RemoteCallError(where + ": motion.duration must be a finite time >= 0");
  }
  result.duration = motion.duration();
  // contact_tcp: empty, or x, y, z.
  if (motion.contact_tcp_size() != 0) {
    const auto& c = motion.contact_tcp();
    if (c.size() != 3 || !std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
      throw RemoteCallError(where +
                            ": motion.contact_tcp must be empty or three finite numbers, got " +
                            std::to_string(c.size()) + " values");
    }
    result.contact_tcp = Eigen::Vector3d(c[0], c[1], c[2]);
  }
  return result;
}

GraspState decode_gripper(const wire::Reply& reply, const std::string& where,
                          const std::string& what) {
  refuse(reply, where, what);
  expect(reply.has_gripper(), where, what);
  // A width a parallel-jaw gripper can have: finite, 0 to 1 m.
  const double width = reply.gripper().width();
  if (!(std::isfinite(width) && width >= 0.0 && width <= 1.0)) {
    throw RemoteCallError(where + ": gripper.width must be a finite width in [0, 1] m");
  }
  return {width, reply.gripper().in_contact()};
}

ArmState decode_state(const wire::Reply& reply, const std::string& where) {
  refuse(reply, where, "state");
  expect(reply.has_state(), where, "state");
  return decoded([&] { return get_arm_state(reply.state()); }, where, "state");
}

void decode_hold(const wire::Reply& reply, const std::string& where) {
  refuse(reply, where, "hold");
}

std::pair<Eigen::Isometry3d, bool> decode_truth(const wire::Reply& reply,
                                                const std::string& where) {
  refuse(reply, where, "truth");
  expect(reply.has_truth(), where, "truth");
  const Eigen::Isometry3d T =
      decoded([&] { return get_pose(reply.truth().t_world_object(), "truth.T_world_object"); },
              where, "truth");
  return {T, reply.truth().fingers_touch()};
}

}  // namespace posetriage::robot::remote
