// Server side of the robot protocol: any bytes, as one request, to RobotServer::handle over an
// in-memory robot. Every request type is reached (seeds: tests/fuzz/corpus/fuzz_robot_server).
// Properties: no crash or sanitizer report, and the reply always parses, with version 2, and
// an error text within its limit.

#include <cstdlib>

#include "robot/remote/robot_server.hpp"
#include "robot/remote/wire.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/robot/fake_robot.hpp"

using namespace posetriage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static robot::fakes::FakeRobot* fake = [] {
    auto* r = new robot::fakes::FakeRobot;
    r->time_scale = 0.0;  // hold returns at once
    return r;
  }();
  static robot::RobotServer server = [] {
    robot::ServerConfig config;
    config.bind = "inproc://fuzz_robot_server";
    config.backend = "fuzz";
    return robot::RobotServer(*fake, config);
  }();
  robot::wire::Reply reply;
  if (!reply.ParseFromString(server.handle(fuzz::text(data, size)))) std::abort();
  if (reply.version() != robot::remote::kProtocolVersion) std::abort();
  if (reply.error().size() > robot::remote::kMaxErrorBytes + 32) std::abort();
  if ((reply.status() == robot::wire::OK) != reply.error().empty()) std::abort();
  return 0;
}
