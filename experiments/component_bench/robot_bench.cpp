// Per-call latency of the remote backend over loopback against the same calls on the sim
// backend in this process (the anchor, run in the same session):
//   build/posetriage_robot_bench configs/run.yaml [repetitions]
// Starts `posetriage robot-server --backend sim` on a free port, prepares the same scene on both
// sides, and prints median and 90th-percentile wall time per call.

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "experiments/loop/robot_setup.hpp"
#include "robot/remote/remote_robot.hpp"

namespace {

using namespace posetriage;

struct Timing {
  double median = 0.0, p90 = 0.0;
};

Timing time_calls(int repetitions, const std::function<void(int)>& call) {
  std::vector<double> ms;
  call(0);  // warm-up
  for (int i = 1; i <= repetitions; ++i) {
    const auto start = std::chrono::steady_clock::now();
    call(i);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms[std::min(ms.size() - 1, ms.size() * 9 / 10)]};
}

// The server as its own process, as it runs in use.
struct Server {
  explicit Server(const std::string& config) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe failed");
    pid = fork();
    if (pid == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      execl(POSETRIAGE_BINARY, POSETRIAGE_BINARY, "robot-server", "--config", config.c_str(),
            "--bind", "tcp://127.0.0.1:*", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    std::string line;
    char c = 0;
    pollfd p{out[0], POLLIN, 0};
    while (poll(&p, 1, 30000) > 0 && read(out[0], &c, 1) == 1 && c != '\n') line += c;
    close(out[0]);
    const std::size_t at = line.rfind(' ');
    if (line.find("serving") == std::string::npos)
      throw std::runtime_error("robot-server did not start: " + line);
    endpoint = line.substr(at + 1);
  }
  ~Server() {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
  pid_t pid = -1;
  std::string endpoint;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: posetriage_robot_bench CONFIG [repetitions]\n";
    return 2;
  }
  const std::string config_file = argv[1];
  const int repetitions = argc > 2 ? std::max(5, std::atoi(argv[2])) : 30;
  try {
    const experiments::config::SceneConfig config =
        experiments::config::load_scene_config(config_file);
    const scenes::ObjectCatalog catalog = experiments::config::load_catalog(config.render);
    Server server(config_file);
    experiments::config::SceneConfig remote_config = config;
    remote_config.robot.remote.endpoint = server.endpoint;
    const auto direct = experiments::loop::make_robot("sim", config, catalog);
    const auto remote = experiments::loop::make_robot("remote", remote_config, catalog);
    const robot::SceneRequest scene{"", "none", 1};

    std::printf("robot protocol latency over loopback (%s), %d calls each; ms, median / p90\n",
                server.endpoint.c_str(), repetitions);
    std::printf(
        "| call | sim backend | remote backend | overhead (median) |\n| --- | --- | --- | --- |\n");
    const auto row = [&](const char* name, const std::function<void(robot::Robot&, int)>& call,
                         int reps) {
      const Timing a = time_calls(reps, [&](int i) { call(*direct, i); });
      const Timing b = time_calls(reps, [&](int i) { call(*remote, i); });
      std::printf("| %s | %.3f / %.3f | %.3f / %.3f | %.3f |\n", name, a.median, a.p90, b.median,
                  b.p90, b.median - a.median);
      std::fflush(stdout);
    };
    row(
        "prepare (render + arm scene)", [&](robot::Robot& r, int) { r.prepare(scene); },
        std::max(5, repetitions / 5));
    const Timing heartbeat = time_calls(
        repetitions, [&](int) { static_cast<robot::RemoteRobot&>(*remote).heartbeat(); });
    std::printf("| heartbeat (transport only) | - | %.3f / %.3f | %.3f |\n", heartbeat.median,
                heartbeat.p90, heartbeat.median);
    row(
        "state", [](robot::Robot& r, int) { r.arm().state(); }, repetitions);
    row(
        "truth", [](robot::Robot& r, int) { r.truth()->T_world_object(1); }, repetitions);
    row(
        "capture scene 640x480 (depth, points, rgb, labels: 7.1 MB)",
        [](robot::Robot& r, int) { r.scene_camera()->capture(); }, repetitions);
    row(
        "capture wrist 640x480 (render)", [](robot::Robot& r, int) { r.wrist_camera().capture(); },
        repetitions);
    row(
        "gripper open (0.6 s simulated)", [](robot::Robot& r, int) { r.gripper().open(); },
        repetitions);
    // Small straight lines back and forth (IK plan + 0.3 s of simulated settling each).
    const Eigen::Isometry3d home = direct->arm().state().T_world_ee;
    row(
        "move_to 2 cm",
        [&](robot::Robot& r, int i) {
          Eigen::Isometry3d T = home;
          T.translation().y() += (i % 2) ? 0.02 : 0.0;
          r.arm().move_to(T, robot::MotionLimits{});
        },
        repetitions);
    row(
        "hold 0.1 s simulated", [](robot::Robot& r, int) { r.arm().hold(0.1); }, repetitions);
  } catch (const std::exception& e) {
    std::cerr << "posetriage_robot_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
