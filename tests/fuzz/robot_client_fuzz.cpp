// Client side of the robot protocol: any bytes, as the reply to each call, through the checks
// and decoders RemoteRobot uses (robot/remote/replies). Properties: no crash or sanitizer
// report; a reply is either rejected with RemoteCallError / UnsupportedError or decodes into
// values that keep the protocol's promises (sizes matching the image, finite poses).

#include <cmath>
#include <cstdlib>

#include "robot/remote/remote_robot.hpp"
#include "robot/remote/replies.hpp"
#include "robot/remote/wire.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;
using namespace posetriage::robot;

namespace {

template <typename Decode>
void checked(Decode decode) {
  try {
    decode();
  } catch (const RemoteCallError&) {
  }
}

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string where = "robot server fuzz";
  wire::Reply reply;
  try {
    reply = remote::parse_reply(data, size, where, "call");
  } catch (const RemoteCallError&) {
    return 0;
  } catch (const UnsupportedError&) {
    return 0;
  }
  checked([&] { remote::decode_heartbeat(reply, where); });
  checked([&] {
    const SceneInfo info = remote::decode_prepare(reply, where);
    require(info.object_id > 0 && info.region_radius > 0.0 &&
            info.T_world_object_init.matrix().allFinite());
  });
  checked([&] {
    const Frame f = remote::decode_capture(reply, where);
    const std::size_t n =
        static_cast<std::size_t>(f.depth.width) * static_cast<std::size_t>(f.depth.height);
    require(f.depth.depth.size() == n && (f.rgb.empty() || f.rgb.size() == 3 * n));
    require((f.segmentation.empty() || f.segmentation.size() == n) &&
            (f.xyz.empty() || f.xyz.size() == 3 * n));
    require(f.K.fx > 0.0 && f.T_world_cam.matrix().allFinite());
    frame_points(f);  // what the pipeline does next
  });
  checked([&] {
    const MotionResult m = remote::decode_move_to(reply, where);
    require(m.T_world_ee.matrix().allFinite() && std::isfinite(m.duration));
    require(!m.contact_tcp || m.contact_tcp->allFinite());
  });
  checked([&] { remote::decode_gripper(reply, where, "gripper close"); });
  checked([&] {
    const ArmState s = remote::decode_state(reply, where);
    require(s.q.allFinite() && s.T_world_ee.matrix().allFinite());
  });
  checked([&] { remote::decode_hold(reply, where); });
  checked([&] { require(remote::decode_truth(reply, where).first.matrix().allFinite()); });
  return 0;
}
