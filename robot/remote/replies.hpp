#pragma once

// The client's side of the protocol without a socket: a reply's bytes checked and decoded into
// the robot interfaces' types, one function per call. RemoteRobot sends, receives and calls
// these; the client fuzz target (tests/fuzz) feeds them arbitrary bytes.

#include <string>
#include <utility>

#include "robot/interfaces.hpp"
#include "robot/remote/robot.pb.h"

namespace posetriage::robot::remote {

/// What a heartbeat tells.
struct HeartbeatInfo {
  std::string backend;  ///< e.g. "sim"
  bool truth = false;   ///< the server answers TruthQuery
};

/// Parses one reply and checks what every reply must hold: the protocol's version, and a
/// status that is OK or REFUSED. `where` names the server, `what` the call, in errors. Throws
/// RemoteCallError (not a reply, another version, MALFORMED / WRONG_VERSION / FAILED or an
/// unknown status) and UnsupportedError (UNSUPPORTED); error texts from the server are clipped.
wire::Reply parse_reply(const void* data, std::size_t size, const std::string& where,
                        const std::string& what);

// Each throws RemoteCallError naming `where` if the reply lacks the body its call promises or
// breaks the protocol (robot/PROTOCOL.md); REFUSED is an error except for move_to, where it is
// a refused MotionResult.
HeartbeatInfo decode_heartbeat(const wire::Reply& reply, const std::string& where);
SceneInfo decode_prepare(const wire::Reply& reply, const std::string& where);
Frame decode_capture(const wire::Reply& reply, const std::string& where);
MotionResult decode_move_to(const wire::Reply& reply, const std::string& where);
/// `what` is "gripper open" or "gripper close".
GraspState decode_gripper(const wire::Reply& reply, const std::string& where,
                          const std::string& what);
ArmState decode_state(const wire::Reply& reply, const std::string& where);
void decode_hold(const wire::Reply& reply, const std::string& where);
std::pair<Eigen::Isometry3d, bool> decode_truth(const wire::Reply& reply, const std::string& where);

}  // namespace posetriage::robot::remote
