#pragma once

// Conversions between the robot interfaces' types and the protocol's messages. Included only by
// the remote client, the robot server and their tests (it pulls in protobuf).

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "robot/interfaces.hpp"
#include "robot/remote/robot.pb.h"

namespace posetriage::robot::remote {

/// The protocol version this build speaks (robot/PROTOCOL.md).
constexpr std::uint32_t kProtocolVersion = 2;

/// Message limits (robot/PROTOCOL.md, "Limits"). The largest legitimate request is a Prepare
/// of a few hundred bytes; the largest legitimate reply a Frame with every field, 23 bytes per
/// pixel: 7.1 MB at 640 x 480, 115 MB for a 5 Mpx (2448 x 2048) structured-light camera.
constexpr std::size_t kMaxRequestBytes = 64 * 1024;        ///< the server's ZMQ_MAXMSGSIZE
constexpr std::size_t kMaxReplyBytes = 128 * 1024 * 1024;  ///< the client's ZMQ_MAXMSGSIZE
constexpr std::size_t kMaxNameBytes = 128;                 ///< Prepare.object, Prepare.error_case
constexpr std::size_t kMaxErrorBytes = 1000;   ///< Reply.error and other texts for people
constexpr std::uint32_t kMaxImageSide = 8192;  ///< pixels of a Frame's width and height

/// `text` as valid UTF-8 (protobuf refuses to parse a string field that is not: other bytes
/// become '?') of at most `max_bytes` bytes plus, where cut, "..." and the original size.
std::string clip_text(const std::string& text, std::size_t max_bytes);

/// A message that breaks the protocol: unparsable bytes, a missing field, a value out of range.
/// The text names the field.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void put_pose(const Eigen::Isometry3d& T, wire::Pose* out);
/// Throws ProtocolError naming `field` unless the message holds 12 finite values whose rotation
/// part is orthonormal with determinant +1 (within 1e-6).
Eigen::Isometry3d get_pose(const wire::Pose& pose, const std::string& field);

/// Encodes `frame` with the depth in `encoding`; RGB, segmentation and points only if asked for
/// and present.
void put_frame(const Frame& frame, const wire::Capture& what, wire::Frame* out);
/// Throws ProtocolError if a field's size does not match the image size.
Frame get_frame(const wire::Frame& frame);

void put_scene_info(const SceneInfo& info, wire::SceneInfo* out);
SceneInfo get_scene_info(const wire::SceneInfo& info);

void put_arm_state(const ArmState& state, wire::ArmState* out);
ArmState get_arm_state(const wire::ArmState& state);

/// The readable name of a status code ("REFUSED").
std::string status_name(wire::Status status);

}  // namespace posetriage::robot::remote
