// The robot protocol: message conversions, the server's answers to good and bad requests, and
// the remote backend's timeouts, reconnects and local safety checks, over loopback sockets with
// a scripted robot (no simulation: the sim backend over the wire is tested with the binary).

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <thread>
#include <zmq.hpp>

#include "core/error.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "robot/remote/remote_robot.hpp"
#include "robot/remote/replies.hpp"
#include "robot/remote/robot_server.hpp"
#include "robot/remote/wire.hpp"
#include "sim/scene_generator.hpp"
#include "tests/robot/fake_robot.hpp"

namespace posetriage::robot {
namespace {

using remote::kProtocolVersion;

using fakes::FakeRobot;
using fakes::some_frame;
using fakes::some_pose;

wire::Reply answer(RobotServer& server, const std::string& bytes) {
  wire::Reply reply;
  EXPECT_TRUE(reply.ParseFromString(server.handle(bytes)));
  EXPECT_EQ(reply.version(), kProtocolVersion);
  return reply;
}

std::string bytes_of(wire::Request request, std::uint32_t version = kProtocolVersion) {
  request.set_version(version);
  return request.SerializeAsString();
}

wire::Request move_request(const Eigen::Isometry3d& T, double speed = 0.2) {
  wire::Request r;
  remote::put_pose(T, r.mutable_move_to()->mutable_t_world_ee());
  r.mutable_move_to()->set_max_linear_speed(speed);
  r.mutable_move_to()->set_max_angular_speed(1.0);
  return r;
}

TEST(RobotWire, PosesAndFramesSurviveTheRoundTrip) {
  wire::Pose p;
  remote::put_pose(some_pose(), &p);
  EXPECT_TRUE(remote::get_pose(p, "pose").isApprox(some_pose(), 0.0));  // bit-exact
  const Frame f = some_frame();
  wire::Capture all;
  all.set_with_rgb(true);
  all.set_with_segmentation(true);
  all.set_with_points(true);
  wire::Frame m;
  remote::put_frame(f, all, &m);
  const Frame g = remote::get_frame(m);
  EXPECT_EQ(g.depth.depth, f.depth.depth);
  EXPECT_EQ(g.rgb, f.rgb);
  EXPECT_EQ(g.segmentation, f.segmentation);
  ASSERT_EQ(g.xyz.size(), f.xyz.size());
  EXPECT_TRUE(std::isnan(g.xyz[0]));
  EXPECT_EQ(g.xyz[5], 0.125f);
  EXPECT_EQ(g.K.fx, f.K.fx);
  EXPECT_EQ(g.K.cy, f.K.cy);
  EXPECT_TRUE(g.T_world_cam.isApprox(f.T_world_cam, 0.0));
  EXPECT_EQ(g.stamp, 12.5);
  // Millimetres: rounded to the nearest mm, 0 stays "no measurement", beyond 65.535 m clips.
  all.set_encoding(wire::UINT16_MM);
  all.set_with_points(false);
  remote::put_frame(f, all, &m);
  const Frame h = remote::get_frame(m);
  EXPECT_TRUE(h.xyz.empty());
  for (std::size_t i = 0; i < f.depth.depth.size(); ++i) {
    const float expected = std::min(65.535f, 0.001f * std::round(1000.0f * f.depth.depth[i]));
    EXPECT_NEAR(h.depth.depth[i], expected, 1e-6) << i;
  }
  EXPECT_EQ(h.depth.depth[0], 0.0f);
}

TEST(RobotWire, MalformedFieldsAreNamed) {
  wire::Pose short_pose;
  for (int i = 0; i < 11; ++i) short_pose.add_m(0.0);
  EXPECT_THROW(remote::get_pose(short_pose, "x"), remote::ProtocolError);
  wire::Pose sheared;
  remote::put_pose(Eigen::Isometry3d::Identity(), &sheared);
  sheared.set_m(1, 0.3);
  try {
    remote::get_pose(sheared, "move_to.T_world_ee");
    FAIL();
  } catch (const remote::ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("move_to.T_world_ee"), std::string::npos) << e.what();
  }
  wire::Pose mirrored;
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear().col(2) *= -1.0;
  remote::put_pose(M, &mirrored);
  EXPECT_THROW(remote::get_pose(mirrored, "x"), remote::ProtocolError);
  wire::Frame m;
  remote::put_frame(some_frame(), wire::Capture{}, &m);
  m.mutable_depth()->pop_back();
  EXPECT_THROW(remote::get_frame(m), remote::ProtocolError);
  remote::put_frame(some_frame(), wire::Capture{}, &m);
  m.set_width(0);
  EXPECT_THROW(remote::get_frame(m), remote::ProtocolError);
  remote::put_frame(some_frame(), wire::Capture{}, &m);
  m.set_fx(-1.0);
  EXPECT_THROW(remote::get_frame(m), remote::ProtocolError);
}

class RobotServerTest : public ::testing::Test {
 protected:
  RobotServerTest() : server(robot, config()) {}
  static ServerConfig config() {
    ServerConfig c;
    c.bind = "tcp://127.0.0.1:*";
    c.backend = "fake";
    return c;
  }
  FakeRobot robot;
  RobotServer server;
};

TEST_F(RobotServerTest, BadBytesVersionsAndEmptyRequestsGetErrorRepliesAndServingGoesOn) {
  EXPECT_EQ(answer(server, "\xff\xff\xff garbage").status(), wire::MALFORMED);
  // A valid request cut short in the middle of its pose.
  const std::string move = bytes_of(move_request(some_pose()));
  for (const std::size_t cut : {move.size() / 2, move.size() - 3}) {
    const wire::Reply r = answer(server, move.substr(0, cut));
    EXPECT_EQ(r.status(), wire::MALFORMED) << cut;
    EXPECT_FALSE(r.error().empty());
  }
  wire::Request heartbeat;
  heartbeat.mutable_heartbeat();
  const wire::Reply old = answer(server, bytes_of(heartbeat, 3));
  EXPECT_EQ(old.status(), wire::WRONG_VERSION);
  EXPECT_NE(old.error().find("version 2"), std::string::npos) << old.error();
  EXPECT_EQ(answer(server, bytes_of(heartbeat, 1)).status(), wire::WRONG_VERSION);  // no plan_only
  EXPECT_EQ(answer(server, bytes_of(wire::Request{})).status(), wire::MALFORMED);   // no call
  EXPECT_EQ(robot.moves, 0);
  const wire::Reply ok = answer(server, bytes_of(heartbeat));
  EXPECT_EQ(ok.status(), wire::OK);
  EXPECT_EQ(ok.heartbeat().backend(), "fake");
  EXPECT_TRUE(ok.heartbeat().truth());
  EXPECT_EQ(server.counts().at("malformed"), 4u);
  EXPECT_EQ(server.counts().at("wrong_version"), 2u);
}

// Issue 19, defect 10: an empty message (and a request without its version field, which
// protobuf cannot tell from version 0) is malformed, not of another version.
TEST_F(RobotServerTest, EmptyMessagesAndMissingVersionsAreMalformed) {
  const wire::Reply empty = answer(server, "");
  EXPECT_EQ(empty.status(), wire::MALFORMED);
  EXPECT_NE(empty.error().find("empty"), std::string::npos) << empty.error();
  wire::Request heartbeat;
  heartbeat.mutable_heartbeat();
  const wire::Reply unversioned = answer(server, bytes_of(heartbeat, 0));
  EXPECT_EQ(unversioned.status(), wire::MALFORMED);
  EXPECT_NE(unversioned.error().find("no version"), std::string::npos) << unversioned.error();
  EXPECT_EQ(server.counts().count("wrong_version"), 0u);
}

// Issue 19, defect 2: ids outside the scene are refused at the server, never looked up.
TEST_F(RobotServerTest, TruthQueriesForUnknownObjectsAreMalformed) {
  for (const int id : {-1, 0, 3, INT_MAX, INT_MIN}) {
    wire::Request truth;
    truth.mutable_truth()->set_object_id(id);
    const wire::Reply r = answer(server, bytes_of(truth));
    EXPECT_EQ(r.status(), wire::MALFORMED) << id << ": " << r.error();
    EXPECT_NE(r.error().find("truth.object_id"), std::string::npos) << r.error();
    EXPECT_FALSE(r.has_truth());
  }
  wire::Request known;
  known.mutable_truth()->set_object_id(2);
  EXPECT_EQ(answer(server, bytes_of(known)).status(), wire::OK);
}

// The same with the MuJoCo arm: before the check, id -1 read MuJoCo's arrays at -1 and id 2^31-1
// far past them, and both came back OK with a made-up pose.
TEST(RobotServerSim, TruthQueriesForUnknownObjectsAreMalformed) {
  scenes::ObjectSpec box;
  box.name = "cracker_box";
  box.shape = scenes::ShapeKind::box;
  box.size = Eigen::Vector3d(0.060, 0.158, 0.210);
  box.mass = 0.411;
  mujoco::SimRobot sim_robot(
      sim::generate_scene(scenes::ObjectCatalog{{box}}, sim::SceneGeneratorConfig{}, 11, 1), {},
      0.05);
  mujoco::SimRobotView view(sim_robot);
  ServerConfig config;
  config.bind = "inproc://truth";
  RobotServer server(view, config);
  for (const int id : {-1, 0, 2, INT_MAX, INT_MIN}) {
    EXPECT_FALSE(sim_robot.has_object(id)) << id;
    wire::Request truth;
    truth.mutable_truth()->set_object_id(id);
    EXPECT_EQ(answer(server, bytes_of(truth)).status(), wire::MALFORMED) << id;
  }
  EXPECT_THROW(sim_robot.T_world_object(-1), core::InputError);
  wire::Request target;
  target.mutable_truth()->set_object_id(1);
  const wire::Reply r = answer(server, bytes_of(target));
  ASSERT_EQ(r.status(), wire::OK) << r.error();
  EXPECT_TRUE(
      remote::get_pose(r.truth().t_world_object(), "t").isApprox(sim_robot.T_world_object(1), 0.0));
}

// Issue 19, defect 8: sizes from the network are bounded and echoed text is clipped.
TEST_F(RobotServerTest, OversizedRequestsAndLongNamesAreMalformedWithShortErrors) {
  const wire::Reply huge = answer(server, std::string(remote::kMaxRequestBytes + 1, '\x0a'));
  EXPECT_EQ(huge.status(), wire::MALFORMED);
  EXPECT_NE(huge.error().find("at most"), std::string::npos) << huge.error();
  wire::Request prepare;
  prepare.mutable_prepare()->set_object(std::string(50000, 'n'));
  const wire::Reply named = answer(server, bytes_of(prepare));
  EXPECT_EQ(named.status(), wire::MALFORMED);
  EXPECT_NE(named.error().find("prepare.object"), std::string::npos) << named.error();
  EXPECT_LE(named.error().size(), 200u);
  prepare.mutable_prepare()->set_object("cracker_box");
  prepare.mutable_prepare()->set_error_case(std::string(200, 'c'));
  EXPECT_EQ(answer(server, bytes_of(prepare)).status(), wire::MALFORMED);
  // A backend's long error text, not valid UTF-8 either: clipped, and the reply still parses.
  robot.failure_text = "\xff\xfe" + std::string(1 << 20, 'e');
  Eigen::Isometry3d breaking = some_pose();
  breaking.translation().x() = 0.42;
  const wire::Reply broke = answer(server, bytes_of(move_request(breaking)));
  EXPECT_EQ(broke.status(), wire::FAILED);
  EXPECT_LE(broke.error().size(), remote::kMaxErrorBytes + 32);
  EXPECT_EQ(broke.error().substr(0, 2), "??");
  EXPECT_NE(broke.error().find("bytes)"), std::string::npos);
}

TEST(RobotWire, ClippedTextIsValidUtf8CutAtACharacter) {
  EXPECT_EQ(remote::clip_text("short", 10), "short");
  EXPECT_EQ(remote::clip_text("abcdefghij", 4), "abcd... (10 bytes)");
  // "\xc3\xa9" is one character (e acute): it is kept whole or not at all.
  EXPECT_EQ(remote::clip_text("a\xc3\xa9", 2), "a... (3 bytes)");
  EXPECT_EQ(remote::clip_text("a\xc3\xa9", 3), "a\xc3\xa9");
  // Broken sequences, overlong forms and surrogates become '?'.
  EXPECT_EQ(remote::clip_text("\xc3(\xc0\xaf\xed\xa0\x80", 100), "?(?????");
  wire::Reply reply;
  reply.set_error(remote::clip_text(std::string("\xe2\x82") + "\xff", 100));
  wire::Reply back;
  EXPECT_TRUE(back.ParseFromString(reply.SerializeAsString()));
}

// Issue 19, defect 9: limits above the Panda's are refused where they enter; tighter ones pass.
TEST(SafetyLimits, HardPhysicalBoundsCannotBeRaised) {
  EXPECT_FALSE(check_safety_limits(SafetyLimits{}).has_value());
  SafetyLimits tight;
  tight.max_grip_force = 20.0;
  tight.max_linear_speed = 0.1;
  EXPECT_FALSE(check_safety_limits(tight).has_value());
  const auto problem = [](auto change) {
    SafetyLimits s;
    change(s);
    const auto p = check_safety_limits(s);
    return p ? p->key : std::string("none");
  };
  EXPECT_EQ(problem([](SafetyLimits& s) { s.max_grip_force = 1e9; }), "max_grip_force");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.max_grip_force = 71.0; }), "max_grip_force");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.max_linear_speed = 1e9; }), "max_linear_speed");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.max_angular_speed = 2.6; }), "max_angular_speed");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.max_angular_speed = std::nan(""); }),
            "max_angular_speed");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.workspace.min() = Eigen::Vector3d::Constant(-1e9); }),
            "workspace_min");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.workspace.max() = Eigen::Vector3d(0.45, 0.45, 1e9); }),
            "workspace_max");
  EXPECT_EQ(problem([](SafetyLimits& s) { s.workspace.max().x() = -0.5; }), "workspace_max");
  // The server and the client refuse them at construction, naming the key.
  FakeRobot robot;
  ServerConfig server_config;
  server_config.bind = "inproc://limits";
  server_config.safety.max_grip_force = 1e9;
  try {
    RobotServer server(robot, server_config);
    FAIL() << "a 1e9 N grip force was taken";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.safety.max_grip_force"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("1e+09"), std::string::npos) << e.what();
  }
  RemoteConfig client;
  client.safety.max_linear_speed = 1e9;
  EXPECT_THROW(RemoteRobot{client}, core::InputError);
  for (const double t : {1e12, 601.0, 0.0, -1.0, std::nan("")}) {
    RemoteConfig slow;
    slow.timeout = t;
    EXPECT_THROW(RemoteRobot{slow}, core::InputError) << t;
    slow.timeout = 1.0;
    slow.motion_timeout = t;
    EXPECT_THROW(RemoteRobot{slow}, core::InputError) << t;
  }
  RemoteConfig patient;
  patient.timeout = patient.motion_timeout = kMaxTimeout;
  EXPECT_NO_THROW(RemoteRobot{patient});
}

// Issue 19, defect 10: endpoints are tcp://HOST:PORT with a port in 1-65535.
TEST(Endpoints, PortsAndSchemesAreChecked) {
  for (const std::string ok : {"tcp://127.0.0.1:5555", "tcp://robot.local:1", "tcp://[::1]:65535",
                               "ipc:///tmp/robot", "inproc://robot"}) {
    EXPECT_EQ(endpoint_problem(ok, false), "") << ok;
  }
  EXPECT_EQ(endpoint_problem("tcp://127.0.0.1:*", true), "");
  EXPECT_EQ(endpoint_problem("tcp://*:5555", true), "");
  for (const std::string bad :
       {"tcp://127.0.0.1:99999", "tcp://127.0.0.1:0", "tcp://127.0.0.1:", "tcp://127.0.0.1",
        "tcp://:5555", "tcp://h:55a5", "tcp://h:-1", "tcp://127.0.0.1:*", "udp://h:1", "ipc://",
        "carrier-pigeon://roof"}) {
    EXPECT_NE(endpoint_problem(bad, false), "") << bad;
  }
  RemoteConfig far;
  far.endpoint = "tcp://127.0.0.1:99999";
  try {
    RemoteRobot remote(far);
    FAIL() << "port 99999 was taken";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("99999"), std::string::npos) << e.what();
  }
  FakeRobot robot;
  ServerConfig server_config;
  server_config.bind = "tcp://127.0.0.1:70000";
  EXPECT_THROW(RobotServer(robot, server_config), core::InputError);
}

// The client's decoding of replies, without a socket: every repeated field has its one size.
TEST(RobotReplies, MalformedRepliesAreRemoteCallErrors) {
  const std::string where = "robot server test";
  const auto parsed = [&](const wire::Reply& r) {
    const std::string bytes = r.SerializeAsString();
    return remote::parse_reply(bytes.data(), bytes.size(), where, "call");
  };
  wire::Reply motion;
  motion.set_version(kProtocolVersion);
  remote::put_pose(some_pose(), motion.mutable_motion()->mutable_t_world_ee());
  motion.mutable_motion()->set_status(wire::COLLISION);
  EXPECT_NO_THROW(remote::decode_move_to(parsed(motion), where));
  for (const int n : {1, 2, 4, 1000}) {
    motion.mutable_motion()->clear_contact_tcp();
    for (int k = 0; k < n; ++k) motion.mutable_motion()->add_contact_tcp(0.01);
    EXPECT_THROW(remote::decode_move_to(parsed(motion), where), RemoteCallError) << n;
  }
  motion.mutable_motion()->clear_contact_tcp();
  motion.mutable_motion()->mutable_t_world_ee()->add_m(0.0);  // 13 values
  EXPECT_THROW(remote::decode_move_to(parsed(motion), where), RemoteCallError);
  wire::Reply gripper;
  gripper.set_version(kProtocolVersion);
  gripper.mutable_gripper()->set_width(std::nan(""));
  EXPECT_THROW(remote::decode_gripper(parsed(gripper), where, "gripper open"), RemoteCallError);
  wire::Reply scene;
  scene.set_version(kProtocolVersion);
  SceneInfo info;
  info.object = "cracker_box";
  info.region_radius = 0.1;
  info.region_z_max = 0.3;
  remote::put_scene_info(info, scene.mutable_scene());
  EXPECT_EQ(remote::decode_prepare(parsed(scene), where).object, "cracker_box");
  scene.mutable_scene()->set_object_id(-1);
  EXPECT_THROW(remote::decode_prepare(parsed(scene), where), RemoteCallError);
  // A server's long error text is clipped in the client's message.
  wire::Reply failed;
  failed.set_version(kProtocolVersion);
  failed.set_status(wire::FAILED);
  failed.set_error(std::string(1 << 20, 'x'));
  try {
    parsed(failed);
    FAIL();
  } catch (const RemoteCallError& e) {
    EXPECT_LT(std::string(e.what()).size(), 2 * remote::kMaxErrorBytes);
  }
  const std::string none;
  EXPECT_THROW(remote::parse_reply(none.data(), remote::kMaxReplyBytes + 1, where, "call"),
               RemoteCallError);
  wire::Reply unversioned;
  EXPECT_THROW(parsed(unversioned), RemoteCallError);
}

TEST_F(RobotServerTest, UnsafeTargetsAreRefusedWithoutMotion) {
  Eigen::Isometry3d nan_pose = some_pose();
  nan_pose.translation().y() = std::nan("");
  Eigen::Isometry3d far = some_pose();
  far.translation().z() = 2.0;
  for (const auto& [request, why] : std::vector<std::pair<wire::Request, std::string>>{
           {move_request(nan_pose), "not finite"},
           {move_request(far), "workspace"},
           {move_request(some_pose(), 3.0), "exceeds the limit"},
           {move_request(some_pose(), 0.0), "positive"}}) {
    const wire::Reply r = answer(server, bytes_of(request));
    EXPECT_EQ(r.status(), wire::REFUSED) << why;
    EXPECT_NE(r.error().find(why), std::string::npos) << r.error();
    EXPECT_FALSE(r.has_motion());
  }
  wire::Request squeeze;
  squeeze.mutable_gripper()->set_action(wire::GripperCommand::CLOSE);
  squeeze.mutable_gripper()->set_force(100.0);
  EXPECT_EQ(answer(server, bytes_of(squeeze)).status(), wire::REFUSED);
  squeeze.mutable_gripper()->set_force(std::nan(""));
  EXPECT_EQ(answer(server, bytes_of(squeeze)).status(), wire::REFUSED);
  wire::Request wait;
  wait.mutable_hold()->set_seconds(-1.0);
  EXPECT_EQ(answer(server, bytes_of(wait)).status(), wire::REFUSED);
  EXPECT_EQ(robot.moves, 0);
  // A safe one goes through, and a backend failure is reported, not fatal.
  const wire::Reply moved = answer(server, bytes_of(move_request(some_pose())));
  ASSERT_EQ(moved.status(), wire::OK) << moved.error();
  EXPECT_EQ(moved.motion().status(), wire::REACHED);
  EXPECT_EQ(moved.motion().duration(), 1.5);
  Eigen::Isometry3d breaking = some_pose();
  breaking.translation().x() = 0.42;
  const wire::Reply broke = answer(server, bytes_of(move_request(breaking)));
  EXPECT_EQ(broke.status(), wire::FAILED);
  EXPECT_NE(broke.error().find("the fake arm broke"), std::string::npos);
  EXPECT_EQ(robot.moves, 2);
}

TEST_F(RobotServerTest, CallsTheBackendCannotServeAreUnsupportedOrMalformed) {
  wire::Request scene;
  scene.mutable_capture()->set_camera(wire::SCENE);
  EXPECT_EQ(answer(server, bytes_of(scene)).status(), wire::UNSUPPORTED);
  wire::Request camera;
  camera.mutable_capture()->set_camera(static_cast<wire::Camera>(7));
  EXPECT_EQ(answer(server, bytes_of(camera)).status(), wire::MALFORMED);
  wire::Request teapot;
  teapot.mutable_prepare()->set_object("teapot");
  const wire::Reply r = answer(server, bytes_of(teapot));
  EXPECT_EQ(r.status(), wire::MALFORMED);
  EXPECT_NE(r.error().find("teapot"), std::string::npos);
  robot.has_truth = false;
  wire::Request truth;
  truth.mutable_truth()->set_object_id(1);
  EXPECT_EQ(answer(server, bytes_of(truth)).status(), wire::UNSUPPORTED);
}

// The server on its own thread, as `posetriage robot-server` runs it.
class LoopbackTest : public RobotServerTest {
 protected:
  LoopbackTest() : thread([this] { server.serve(stop); }) {}
  ~LoopbackTest() override {
    stop = true;
    thread.join();
  }
  RemoteConfig client(double timeout = 2.0) const {
    RemoteConfig c;
    c.endpoint = server.endpoint();
    c.timeout = c.motion_timeout = timeout;
    return c;
  }
  std::atomic<bool> stop{false};
  std::thread thread;
};

TEST_F(LoopbackTest, TheRemoteBackendDeliversWhatTheRobotSays) {
  RemoteRobot remote(client());
  EXPECT_EQ(remote.heartbeat(), "fake");
  const ArmState s = remote.arm().state();
  EXPECT_TRUE(s.q.isApprox(robot.state().q, 0.0));
  EXPECT_TRUE(s.T_world_base.isApprox(robot.state().T_world_base, 0.0));
  const Frame f = remote.wrist_camera().capture();
  EXPECT_EQ(f.depth.depth, some_frame().depth.depth);
  EXPECT_EQ(f.segmentation, some_frame().segmentation);
  MotionLimits check;
  check.plan_only = true;  // reaches the robot as a plan: nothing moves
  const MotionResult planned = remote.arm().move_to(some_pose(), check);
  EXPECT_EQ(planned.status, MotionStatus::unreachable);
  EXPECT_EQ(planned.message, "planned only");
  EXPECT_EQ(robot.plans, 1);
  EXPECT_EQ(robot.moves, 0);
  const MotionResult m = remote.arm().move_to(some_pose(), MotionLimits{});
  EXPECT_EQ(m.status, MotionStatus::reached);
  EXPECT_FALSE(m.contact_tcp.has_value());
  EXPECT_EQ(robot.moves, 1);
  Eigen::Isometry3d aside = some_pose();
  aside.translation().y() = 0.35;  // the fake arm's jaw touches something there
  const MotionResult touched = remote.arm().move_to(aside, MotionLimits{});
  EXPECT_EQ(touched.status, MotionStatus::collision);
  ASSERT_TRUE(touched.contact_tcp.has_value());  // where, as the robot said it, bit for bit
  EXPECT_EQ(*touched.contact_tcp, Eigen::Vector3d(0.002, 0.041, 0.009));
  EXPECT_EQ(robot.moves, 2);
  EXPECT_TRUE(m.T_world_ee.isApprox(some_pose(), 0.0));
  EXPECT_EQ(remote.gripper().close(40.0).width, 0.04);
  EXPECT_TRUE(remote.gripper().close(40.0).in_contact);
  ASSERT_NE(remote.truth(), nullptr);
  EXPECT_TRUE(remote.truth()->fingers_touch(1));
  EXPECT_FALSE(remote.truth()->fingers_touch(2));
  const SceneInfo info = remote.prepare({"cracker_box", "none", 3});
  EXPECT_EQ(info.object, "cracker_box");
  EXPECT_FALSE(info.has_truth);
  // No scene camera on this robot: the call says so.
  EXPECT_THROW(remote.scene_camera()->capture(), UnsupportedError);
  EXPECT_THROW(remote.prepare({"teapot", "none", 1}), RemoteCallError);
}

TEST_F(LoopbackTest, UnsafeTargetsAreRefusedBeforeTheyAreSent) {
  RemoteRobot remote(client());
  Eigen::Isometry3d nan_pose = some_pose();
  nan_pose.linear()(0, 0) = std::nan("");
  Eigen::Isometry3d far = some_pose();
  far.translation().x() = -3.0;
  MotionLimits fast;
  fast.max_linear_speed = 5.0;
  for (const auto& [T, limits] : std::vector<std::pair<Eigen::Isometry3d, MotionLimits>>{
           {nan_pose, MotionLimits{}}, {far, MotionLimits{}}, {some_pose(), fast}}) {
    const MotionResult r = remote.arm().move_to(T, limits);
    EXPECT_EQ(r.status, MotionStatus::refused);
    EXPECT_FALSE(r.message.empty());
  }
  EXPECT_EQ(remote.refused_locally(), 3u);
  EXPECT_EQ(robot.moves, 0);
  EXPECT_EQ(server.counts().count("move_to"), 0u);
  EXPECT_THROW(remote.gripper().close(500.0), core::InputError);
  EXPECT_THROW(remote.arm().hold(std::nan("")), core::InputError);
}

TEST_F(LoopbackTest, MultipartRequestsGetAnErrorReply) {
  zmq::context_t context;
  zmq::socket_t raw(context, zmq::socket_type::req);
  raw.set(zmq::sockopt::linger, 0);
  raw.set(zmq::sockopt::rcvtimeo, 2000);
  raw.connect(server.endpoint());
  wire::Request heartbeat;
  heartbeat.mutable_heartbeat();
  const std::string bytes = bytes_of(heartbeat);
  raw.send(zmq::buffer(bytes), zmq::send_flags::sndmore);
  raw.send(zmq::buffer(bytes), zmq::send_flags::none);
  zmq::message_t message;
  ASSERT_TRUE(raw.recv(message));
  wire::Reply reply;
  ASSERT_TRUE(reply.ParseFromArray(message.data(), static_cast<int>(message.size())));
  EXPECT_EQ(reply.status(), wire::MALFORMED);
  // And the server still answers the next client.
  RemoteRobot remote(client());
  EXPECT_EQ(remote.heartbeat(), "fake");
}

// Issue 19, defect 8: a request above the limit is never read (ZeroMQ drops that connection:
// no reply comes, nothing is allocated) and the server goes on serving.
TEST_F(LoopbackTest, OversizedRequestsAreDroppedAndServingGoesOn) {
  zmq::context_t context;
  zmq::socket_t raw(context, zmq::socket_type::req);
  raw.set(zmq::sockopt::linger, 0);
  raw.set(zmq::sockopt::rcvtimeo, 1000);
  raw.connect(server.endpoint());
  wire::Request prepare;
  prepare.mutable_prepare()->set_object(std::string(4 << 20, 'n'));
  const std::string bytes = bytes_of(prepare);
  ASSERT_TRUE(raw.send(zmq::buffer(bytes), zmq::send_flags::none));
  zmq::message_t message;
  EXPECT_FALSE(raw.recv(message)) << "the server read a " << bytes.size() << "-byte request";
  EXPECT_EQ(server.counts().count("prepare"), 0u);
  RemoteRobot remote(client());
  EXPECT_EQ(remote.heartbeat(), "fake");
}

// Issue 19, defect 10: an absent server is reported within `timeout` whatever the call, also one
// with the longer motion timeout (prepare waited its 60 s before).
TEST(RemoteRobot, AnAbsentServerIsReportedWithinTheShortTimeoutForEveryCall) {
  std::string endpoint;
  {
    zmq::context_t context;
    zmq::socket_t probe(context, zmq::socket_type::rep);
    probe.bind("tcp://127.0.0.1:*");
    endpoint = probe.get(zmq::sockopt::last_endpoint);
  }
  RemoteConfig config;
  config.endpoint = endpoint;
  config.timeout = 0.3;
  config.motion_timeout = 30.0;
  RemoteRobot remote(config);
  const auto start = std::chrono::steady_clock::now();
  try {
    remote.prepare({"cracker_box", "none", 1});
    FAIL() << "no error";
  } catch (const ConnectionError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "no reply for 'prepare' (no connection within the timeout of 0.3 s)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(remote.gripper().open(), ConnectionError);
  EXPECT_THROW(remote.arm().hold(0.1), ConnectionError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 3.0);
}

TEST_F(LoopbackTest, ASilentServerTimesOutAndTheNextCallReconnects) {
  RemoteRobot remote(client(0.5));
  // The robot takes 1.5 s to answer: the client gives up after 0.5 s with a clear error.
  robot.state_delay = 1.5;
  const auto start = std::chrono::steady_clock::now();
  try {
    remote.arm().state();
    FAIL() << "no timeout";
  } catch (const ConnectionError& e) {
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_GT(waited, 0.45);
    EXPECT_LT(waited, 1.4);
    EXPECT_NE(std::string(e.what()).find("'state'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(server.endpoint()), std::string::npos) << e.what();
  }
  // Once the server is free again, the same client works on a fresh connection.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  robot.state_delay = 0.0;
  EXPECT_EQ(remote.heartbeat(), "fake");
  EXPECT_DOUBLE_EQ(remote.arm().state().q[3], 0.1 * 3);
}

TEST(RemoteRobot, NoServerMeansAClearErrorWithinTheTimeoutThenAConnectionOnceOneListens) {
  // A free port: bind a wildcard, note it, release it.
  std::string endpoint;
  {
    zmq::context_t context;
    zmq::socket_t probe(context, zmq::socket_type::rep);
    probe.bind("tcp://127.0.0.1:*");
    endpoint = probe.get(zmq::sockopt::last_endpoint);
  }
  RemoteConfig config;
  config.endpoint = endpoint;
  config.timeout = 0.3;
  RemoteRobot remote(config);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(remote.heartbeat(), ConnectionError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  EXPECT_THROW(remote.arm().state(), ConnectionError);
  FakeRobot robot;
  ServerConfig server_config;
  server_config.bind = endpoint;
  server_config.backend = "late";
  RobotServer server(robot, server_config);
  std::atomic<bool> stop{false};
  std::thread thread([&] { server.serve(stop); });
  EXPECT_EQ(remote.heartbeat(), "late");
  stop = true;
  thread.join();
  EXPECT_THROW(RemoteRobot(RemoteConfig{"", 1.0, 1.0, {}, true}), core::InputError);
  RemoteConfig bad;
  bad.endpoint = "carrier-pigeon://roof";
  EXPECT_THROW(RemoteRobot{bad}, core::InputError);
}

}  // namespace
}  // namespace posetriage::robot
