// The robot protocol: message conversions, the server's answers to good and bad requests, and
// the remote backend's timeouts, reconnects and local safety checks, over loopback sockets with
// a scripted robot (no simulation: the sim backend over the wire is tested with the binary).

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <zmq.hpp>

#include "core/error.hpp"
#include "robot/remote/remote_robot.hpp"
#include "robot/remote/robot_server.hpp"
#include "robot/remote/wire.hpp"

namespace posetriage::robot {
namespace {

using remote::kProtocolVersion;

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.3, -0.1, 0.25);
  return T;
}

Frame some_frame() {
  Frame f;
  f.K.width = f.depth.width = 4;
  f.K.height = f.depth.height = 3;
  f.K.fx = 500.5;
  f.K.fy = 501.25;
  f.K.cx = 1.5;
  f.K.cy = 1.25;
  f.depth.depth = {0.0f, 0.5f, 0.5004f, 1.2346f, 2.0f, 0.0f, 0.75f, 0.3333f, 1.0f, 1.5f, 0.25f, 65.6f};
  f.rgb.assign(36, 7);
  f.segmentation = {0, 1, 1, 2, 0, 0, 1, 1, 2, 2, 0, -1};
  f.xyz.assign(36, 0.125f);
  f.xyz[0] = f.xyz[1] = f.xyz[2] = std::nanf("");
  f.T_world_cam = some_pose();
  f.stamp = 12.5;
  return f;
}

// A robot whose answers are scripted, counting what reaches it.
class FakeRobot : public Robot, public Sensor, public Arm, public Gripper, public Truth {
 public:
  SceneInfo prepare(const SceneRequest& request) override {
    if (request.object == "teapot") throw core::InputError("scene request", "unknown object 'teapot'");
    SceneInfo info;
    info.object = request.object;
    info.region_radius = 0.1;
    info.region_z_max = 0.3;
    info.T_world_object_init = some_pose();
    return info;
  }
  Sensor& wrist_camera() override { return *this; }
  Sensor* scene_camera() override { return nullptr; }
  Arm& arm() override { return *this; }
  Gripper& gripper() override { return *this; }
  const Truth* truth() const override { return has_truth ? this : nullptr; }

  Frame capture() override { return some_frame(); }
  MotionResult move_to(const Eigen::Isometry3d& T, const MotionLimits& limits) override {
    if (limits.plan_only) {
      ++plans;
      return {MotionStatus::unreachable, "planned only", some_pose(), 0.0, std::nullopt};
    }
    ++moves;
    if (T.translation().x() > 0.4) throw std::runtime_error("the fake arm broke");
    if (T.translation().y() > 0.3) {
      return {MotionStatus::collision, "the left jaw touched", T, 0.5, Eigen::Vector3d(0.002, 0.041, 0.009)};
    }
    return {MotionStatus::reached, "", T, 1.5, std::nullopt};
  }
  ArmState state() const override {
    std::this_thread::sleep_for(std::chrono::duration<double>(state_delay.load()));
    ArmState s;
    for (int i = 0; i < 7; ++i) s.q[i] = 0.1 * i;
    s.T_world_ee = some_pose();
    s.T_world_base.translation() = Eigen::Vector3d(-0.5, 0, 0);
    return s;
  }
  void hold(double seconds) override { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }
  GraspState open() override { return {0.08, false}; }
  GraspState close(double force) override { return {force / 1000.0, true}; }
  Eigen::Isometry3d T_world_object(int) const override { return some_pose(); }
  bool fingers_touch(int id) const override { return id == 1; }

  std::atomic<int> moves{0};
  std::atomic<int> plans{0};
  std::atomic<double> state_delay{0.0};
  bool has_truth = true;
};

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
  const wire::Reply old = answer(server, bytes_of(heartbeat, 0));
  EXPECT_EQ(old.status(), wire::WRONG_VERSION);
  EXPECT_NE(old.error().find("version 2"), std::string::npos) << old.error();
  EXPECT_EQ(answer(server, bytes_of(heartbeat, 1)).status(), wire::WRONG_VERSION);  // no plan_only
  EXPECT_EQ(answer(server, bytes_of(wire::Request{})).status(), wire::MALFORMED);  // no call
  EXPECT_EQ(robot.moves, 0);
  const wire::Reply ok = answer(server, bytes_of(heartbeat));
  EXPECT_EQ(ok.status(), wire::OK);
  EXPECT_EQ(ok.heartbeat().backend(), "fake");
  EXPECT_TRUE(ok.heartbeat().truth());
  EXPECT_EQ(server.counts().at("malformed"), 4u);
  EXPECT_EQ(server.counts().at("wrong_version"), 2u);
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

TEST_F(LoopbackTest, ASilentServerTimesOutAndTheNextCallReconnects) {
  RemoteRobot remote(client(0.5));
  // The robot takes 1.5 s to answer: the client gives up after 0.5 s with a clear error.
  robot.state_delay = 1.5;
  const auto start = std::chrono::steady_clock::now();
  try {
    remote.arm().state();
    FAIL() << "no timeout";
  } catch (const ConnectionError& e) {
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
  RemoteRobot nowhere(bad);
  EXPECT_THROW(nowhere.heartbeat(), core::InputError);
}

}  // namespace
}  // namespace posetriage::robot
