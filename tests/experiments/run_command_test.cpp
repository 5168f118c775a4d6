// posetriage run: the trace of one pick, its JSON form, the dry run, and bad input.

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;

std::pair<int, std::string> run_binary(const std::string& args, const TempDir& dir,
                                       std::string* err = nullptr) {
  // From the source folder, where the configs' relative paths (models/, configs/) point.
  const std::string command = "cd " + std::string(POSETRIAGE_SOURCE_DIR) + " && " +
                              std::string(POSETRIAGE_BINARY) + " " + args + " > " +
                              dir.file("out") + " 2> " + dir.file("err");
  const int status = std::system(command.c_str());
  const auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  if (err != nullptr) *err = read(dir.file("err"));
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(dir.file("out"))};
}

TEST(RunCommand, PicksACleanSceneAndReportsTheTraceAsJson) {
  TempDir dir;
  const auto [code, out] = run_binary("run --config " + std::string(POSETRIAGE_SOURCE_DIR) +
                                          "/configs/run.yaml --case none --seed 2 --json",
                                      dir);
  ASSERT_EQ(code, 0) << out;
  const nlohmann::json trace = nlohmann::json::parse(out);
  EXPECT_TRUE(trace["grasp"]["success"].get<bool>()) << out;
  EXPECT_EQ(trace["grasp"]["reason"], "");
  EXPECT_LT(trace["estimate"]["adds"].get<double>(), 0.005);
  EXPECT_GT(trace["capture"]["crop_points"].get<int>(), 1000);
}

// The stages of a triage trace, as "stage:decision".
std::vector<std::string> stages(const nlohmann::json& trace) {
  std::vector<std::string> out;
  for (const auto& s : trace["estimate"]["stages"])
    out.push_back(s["stage"].get<std::string>() + ":" + s["decision"].get<std::string>());
  return out;
}

TEST(RunCommand, ABadInitialisationFailsPlainIcpAndTheLoopMitigatesIt) {
  TempDir dir;
  const auto [code, out] = run_binary("run --case bad_init --seed 2 --json --method icp", dir);
  ASSERT_EQ(code, 0) << out;
  const nlohmann::json trace = nlohmann::json::parse(out);
  EXPECT_FALSE(trace["grasp"]["success"].get<bool>());
  EXPECT_FALSE(trace["grasp"]["reason"].get<std::string>().empty());
  // The triage loop (the default method) on the same scene: plain ICP finds too few pairs from the
  // bad start, the detector rejects, the attributor says bad_init, BO-ICP, accepted, grasped.
  const auto [loop_code, loop_out] = run_binary("run --case bad_init --seed 2 --json", dir);
  ASSERT_EQ(loop_code, 0) << loop_out;
  const nlohmann::json loop = nlohmann::json::parse(loop_out);
  EXPECT_EQ(stages(loop),
            (std::vector<std::string>{"estimate:too_few_correspondences", "detect:reject",
                                      "attribute:bad_init", "mitigate:bo_icp", "estimate:converged",
                                      "detect:accept", "decide:grasp"}))
      << loop_out;
  EXPECT_TRUE(loop["grasp"]["success"].get<bool>()) << loop_out;
  EXPECT_LT(loop["estimate"]["adds"].get<double>(), 0.01);
  EXPECT_GT(loop["estimate"]["adds_icp"].get<double>(), 0.01);
  const auto [dry_code, dry] = run_binary("run --case none --seed 2 --json --dry-run", dir);
  ASSERT_EQ(dry_code, 0);
  const nlohmann::json plan = nlohmann::json::parse(dry);
  EXPECT_FALSE(plan["grasp"]["success"].get<bool>());
  EXPECT_EQ(plan["grasp"]["reason"], "dry run: nothing moved");
  EXPECT_GT(plan["grasp"]["candidates"].get<int>(), 0);
  EXPECT_GE(plan["grasp"]["chosen"].get<int>(), 0);  // a pre-grasp the arm reaches
  EXPECT_TRUE(plan["grasp"]["T_world_pre_grasp"].is_array());
}

TEST(RunCommand, BadInputExitsTwoWithOneMessage) {
  TempDir dir;
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"run --backend tcp", "--backend: must be sim or remote, got 'tcp'"},
           {"run --case blur", "--case: must be none, noise, bad_init or occlusion, got 'blur'"},
           {"run --object teapot", "object"},
           {"run --method guess", "--method: 'guess' is not a method"},
           {"run --loop-config nowhere.yaml", "nowhere.yaml"}}) {
    std::string err;
    const auto [code, out] = run_binary(args, dir, &err);
    EXPECT_EQ(code, 2) << args;
    EXPECT_EQ(err.rfind("posetriage: error: ", 0), 0u) << args << ": " << err;
    EXPECT_NE(err.find(message), std::string::npos) << args << ": " << err;
    EXPECT_TRUE(out.empty()) << args;
  }
}

// `posetriage robot-server` on a free loopback port, stopped with SIGTERM at the end.
class ServerProcess {
 public:
  explicit ServerProcess(const std::string& config) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      execl(POSETRIAGE_BINARY, POSETRIAGE_BINARY, "robot-server", "--config", config.c_str(),
            "--bind", "tcp://127.0.0.1:*", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    out_ = out[0];
    // The first line names the endpoint: "robot-server: serving sim on tcp://127.0.0.1:PORT".
    const std::string line = read_line(30000);
    const std::size_t at = line.rfind(' ');
    if (line.find("serving sim on tcp://") == std::string::npos || at == std::string::npos) {
      throw std::runtime_error("robot-server did not start: '" + line + "'");
    }
    endpoint_ = line.substr(at + 1);
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    close(out_);
  }
  const std::string& endpoint() const { return endpoint_; }
  /// SIGTERM, then the exit code and the last line printed.
  std::pair<int, std::string> stop() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_line(5000)};
  }

 private:
  std::string read_line(int timeout_ms) {
    std::string line;
    char c = 0;
    pollfd p{out_, POLLIN, 0};
    while (poll(&p, 1, timeout_ms) > 0 && read(out_, &c, 1) == 1 && c != '\n') line += c;
    return line;
  }
  pid_t pid_ = -1;
  int out_ = -1;
  std::string endpoint_;
};

// Drops every wall-time figure ("ms", "wall_ms", and the "ms" breakdowns) from a trace.
void without_times(nlohmann::json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (it.key() == "ms" || it.key() == "wall_ms") {
        it = j.erase(it);
      } else {
        without_times(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) without_times(e);
  }
}

// The check: the same seeds give the same outcomes through both backends — the remote
// one carries every input of the estimate and every motion losslessly.
TEST(RunCommand, TheRemoteBackendOverLoopbackGivesTheSimBackendsOutcomes) {
  TempDir dir;
  const std::string config = std::string(POSETRIAGE_SOURCE_DIR) + "/configs/run.yaml";
  ServerProcess server(config);
  int successes = 0, mitigated = 0;
  for (const auto& [error_case, seed, object, method] :
       std::vector<std::tuple<std::string, int, std::string, std::string>>{
           {"none", 1, "cracker_box", "icp"},
           {"noise", 1, "cracker_box", "icp"},
           {"bad_init", 2, "cracker_box", "posetriage"},
           {"occlusion", 1, "cracker_box", "posetriage"},
           {"none", 3, "tomato_soup_can", "posetriage"},
           {"noise", 4, "gelatin_box", "icp"}}) {
    const std::string args = "run --config " + config + " --case " + error_case + " --seed " +
                             std::to_string(seed) + " --object " + object + " --method " + method +
                             " --json";
    const auto [sim_code, sim_out] = run_binary(args + " --backend sim", dir);
    const auto [remote_code, remote_out] =
        run_binary(args + " --backend remote --endpoint " + server.endpoint(), dir);
    ASSERT_EQ(sim_code, 0) << sim_out;
    ASSERT_EQ(remote_code, 0) << remote_out;
    nlohmann::json sim = nlohmann::json::parse(sim_out), remote = nlohmann::json::parse(remote_out);
    for (auto* trace : {&sim, &remote}) {
      without_times(*trace);
      trace->erase("backend");
    }
    EXPECT_EQ(sim, remote) << error_case << " " << seed;
    successes += sim["grasp"]["success"].get<bool>();
    for (const std::string& s : stages(sim)) mitigated += s.rfind("mitigate:", 0) == 0;
  }
  EXPECT_GE(successes, 2);  // both outcomes occur among the six
  EXPECT_LE(successes, 5);
  EXPECT_GE(mitigated,
            2);  // BO-ICP and next-best-view ran through the wire (the wrist camera moved)
  const auto [code, last] = server.stop();
  EXPECT_EQ(code, 0);
  EXPECT_NE(last.find("stopped after"), std::string::npos) << last;
}

// The benchmark's figures through the robot server equal the in-process simulator's on the
// same seeds (the demo's benchmark, one scene per case: every method, every mitigation).
TEST(Benchmark, TheRemoteBackendOverLoopbackReproducesTheSimBackendsNumbers) {
  TempDir dir;
  ServerProcess server(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/demo_scenes.yaml");
  std::string err;
  ASSERT_EQ(run_binary("demo --scenes 1 --quiet --out " + dir.file("sim"), dir, &err).first, 0)
      << err;
  ASSERT_EQ(run_binary("demo --scenes 1 --quiet --backend remote --endpoint " + server.endpoint() +
                           " --out " + dir.file("remote"),
                       dir, &err)
                .first,
            0)
      << err;
  const auto results = [&](const std::string& name) {
    std::ifstream in(dir.file(name + "/results.json"));
    return nlohmann::json::parse(in);
  };
  const nlohmann::json sim = results("sim"), remote = results("remote");
  int compared = 0;
  for (const auto& [method, figures] : sim["by_method"].items()) {
    for (const auto& [c, v] : figures["cases"].items()) {
      for (const char* key : {"scenes", "grasp_success", "adds_success", "adds_auc", "gave_up"}) {
        EXPECT_EQ(v[key], remote["by_method"][method]["cases"][c][key])
            << method << " " << c << " " << key;
        ++compared;
      }
    }
    EXPECT_EQ(figures["rounds"], remote["by_method"][method]["rounds"]) << method;
  }
  EXPECT_EQ(compared, 6 * 5 * 5);  // methods x (four cases and overall) x figures
  EXPECT_EQ(sim["detector_confusion"], remote["detector_confusion"]);
  EXPECT_EQ(sim["attributor_confusion"], remote["attributor_confusion"]);
  EXPECT_EQ(sim["seeds"], remote["seeds"]);
  EXPECT_EQ(remote["backend"], "remote");
  EXPECT_EQ(server.stop().first, 0);
}

TEST(RunCommand, AnAbsentServerIsReportedWithinTheTimeout) {
  TempDir dir;
  const std::string config = dir.file("run.yaml");
  std::ofstream(config) << "robot:\n  remote:\n    timeout: 0.5\n    motion_timeout: 0.5\n";
  std::string err;
  const auto start = std::chrono::steady_clock::now();
  // Port 9 (discard) on loopback: nothing of ours listens there.
  const auto [code, out] = run_binary(
      "run --config " + config + " --backend remote --endpoint tcp://127.0.0.1:9", dir, &err);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  EXPECT_EQ(code, 4) << err;
  EXPECT_NE(err.find("robot server tcp://127.0.0.1:9: no reply for 'prepare'"), std::string::npos)
      << err;
  EXPECT_TRUE(out.empty());
  std::ofstream(config) << "robot:\n  remote:\n    timeout: -1\n";
  const auto [bad_code, bad_out] =
      run_binary("run --config " + config + " --backend remote", dir, &err);
  EXPECT_EQ(bad_code, 2);
  EXPECT_NE(err.find("robot.remote.timeout"), std::string::npos) << err;
  std::ofstream(config) << "robot:\n  safety:\n    workspace_min: [0, 0]\n";
  EXPECT_EQ(run_binary("run --config " + config, dir, &err).first, 2);
  EXPECT_NE(err.find("robot.safety.workspace_min"), std::string::npos) << err;
  EXPECT_EQ(run_binary("robot-server --bind tcp://nowhere:x", dir, &err).first, 2);
  EXPECT_NE(err.find("--bind"), std::string::npos) << err;
  EXPECT_EQ(run_binary("robot-server --backend remote", dir, &err).first, 2);
}

TEST(MitigateCommand, LiveOcclusionScenesMoveTheWristCameraAndReportBeforeAndAfter) {
  // Live scenes through the sim backend: the next-best-view mitigation with its shipped defaults.
  TempDir dir;
  const std::string source(POSETRIAGE_SOURCE_DIR);
  std::string err;
  const auto [code, out] = run_binary(
      "mitigate --config " + source + "/configs/mitigation.yaml --scene-config " + source +
          "/configs/run.yaml --case occlusion --scenes 3 --out " + dir.file("r"),
      dir, &err);
  ASSERT_EQ(code, 0) << err;
  std::ifstream in(dir.file("r/metrics.json"));
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["mitigation"], "next_best_view");
  EXPECT_EQ(m["n"], 3);
  EXPECT_GE(m["views_mean"].get<double>(), 1.0);  // the camera did move and capture
  EXPECT_LE(m["views_mean"].get<double>(), 2.0);  // within the default view budget
  EXPECT_GE(m["success_after"].get<double>(), m["success_before"].get<double>());
  EXPECT_GE(m["success_after"].get<double>(), 2.0 / 3.0) << out;
  // Bad command lines: both sources, neither, live scenes without their config.
  EXPECT_EQ(run_binary("mitigate --config " + source +
                           "/configs/mitigation.yaml --case occlusion --scenes 1",
                       dir, &err)
                .first,
            2);
  EXPECT_NE(err.find("--scene-config"), std::string::npos) << err;
  EXPECT_EQ(run_binary("mitigate --config " + source + "/configs/mitigation.yaml --case bad_init",
                       dir, &err)
                .first,
            2);
  EXPECT_NE(err.find("either --data"), std::string::npos) << err;
}

}  // namespace
}  // namespace posetriage::experiments
