// posetriage run: the trace of one pick, its JSON form, the dry run, and bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;

std::pair<int, std::string> run_binary(const std::string& args, const TempDir& dir, std::string* err = nullptr) {
  const std::string command = std::string(POSETRIAGE_BINARY) + " " + args + " > " + dir.file("out") + " 2> " + dir.file("err");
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

TEST(RunCommand, ABadInitialisationFailsWithAReasonAndADryRunDoesNotMove) {
  TempDir dir;
  const auto [code, out] = run_binary("run --case bad_init --seed 2 --json", dir);
  ASSERT_EQ(code, 0) << out;
  const nlohmann::json trace = nlohmann::json::parse(out);
  EXPECT_FALSE(trace["grasp"]["success"].get<bool>());
  EXPECT_FALSE(trace["grasp"]["reason"].get<std::string>().empty());
  const auto [dry_code, dry] = run_binary("run --case none --seed 2 --json --dry-run", dir);
  ASSERT_EQ(dry_code, 0);
  const nlohmann::json plan = nlohmann::json::parse(dry);
  EXPECT_FALSE(plan["grasp"]["success"].get<bool>());
  EXPECT_EQ(plan["grasp"]["reason"], "dry run: nothing moved");
  EXPECT_TRUE(plan["grasp"]["first_reachable"].is_boolean());
}

TEST(RunCommand, BadInputExitsTwoWithOneMessage) {
  TempDir dir;
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"run --backend remote", "--backend: remote is not available"},
           {"run --backend tcp", "--backend: must be sim or remote, got 'tcp'"},
           {"run --case blur", "--case: must be none, noise, bad_init or occlusion, got 'blur'"},
           {"run --object teapot", "object"}}) {
    std::string err;
    const auto [code, out] = run_binary(args, dir, &err);
    EXPECT_EQ(code, 2) << args;
    EXPECT_EQ(err.rfind("posetriage: error: ", 0), 0u) << args << ": " << err;
    EXPECT_NE(err.find(message), std::string::npos) << args << ": " << err;
    EXPECT_TRUE(out.empty()) << args;
  }
}

}  // namespace
}  // namespace posetriage::experiments
