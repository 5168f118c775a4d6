// posetriage robot-server: serves a backend over the robot protocol (robot/PROTOCOL.md).

#include <csignal>
#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "robot/remote/robot_server.hpp"

namespace posetriage::experiments::commands {

namespace {

struct ServerOptions {
  std::string config;
  std::string backend = "sim";
  std::string bind = "tcp://127.0.0.1:5555";
  bool verbose = false;
};

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

int serve(const ServerOptions& o) {
  if (o.backend != "sim") {
    throw core::InputError(
        "--backend", "the server serves sim (a hardware driver speaks the protocol itself), got '" +
                         o.backend + "'");
  }
  const config::SceneConfig config =
      o.config.empty() ? config::SceneConfig{} : config::load_scene_config(o.config);
  const scenes::ObjectCatalog catalog = config::load_catalog(config.render);
  const std::unique_ptr<robot::Robot> robot = loop::make_robot(o.backend, config, catalog);
  robot::ServerConfig server_config;
  server_config.bind = o.bind;
  server_config.backend = o.backend;
  server_config.safety = config.robot.safety;
  server_config.verbose = o.verbose;
  robot::RobotServer server(*robot, server_config);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // The first line says where it listens (with a wildcard port, the one it got).
  std::cout << "robot-server: serving " << o.backend << " on " << server.endpoint() << std::endl;
  server.serve(g_stop);
  std::size_t total = 0;
  for (const auto& [name, n] : server.counts()) total += n;
  std::cout << "robot-server: stopped after " << total << " requests" << std::endl;
  return 0;
}

}  // namespace

void add_robot_server_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<ServerOptions>();
  app.add_option("--config", o->config,
                 "config with the render, register and robot sections (configs/run.yaml)");
  app.add_option("--backend", o->backend, "what to serve: sim");
  app.add_option("--bind", o->bind,
                 "ZeroMQ endpoint to listen on (tcp://127.0.0.1:* picks a free port)");
  app.add_flag("--verbose", o->verbose, "one line per request on stderr");
  app.callback([&run, o] { run = [o] { return serve(*o); }; });
}

}  // namespace posetriage::experiments::commands
