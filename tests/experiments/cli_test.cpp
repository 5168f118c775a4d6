// The posetriage binary end to end: help on every level, JSON output, every bad-input path.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/cloud_io.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;
using testing::write_text;

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs the binary with `args` (shell words) from `cwd` (empty: this process's), with the
// environment assignments `env` (shell words) added, capturing stdout and stderr.
RunResult run(const std::string& args, const std::string& cwd, const std::string& env = "") {
  TempDir dir;
  const std::string err_file = dir.file("stderr");
  const std::string command = (cwd.empty() ? "" : "cd " + cwd + " && ") + env +
                              (env.empty() ? "" : " ") + std::string(POSETRIAGE_BINARY) + " " +
                              args + " 2>" + err_file;
  RunResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

RunResult run(const std::string& args) { return run(args, ""); }

// From the repository root, where the shipped configs name configs/ and models/ relative to it.
RunResult run_in_source(const std::string& args) { return run(args, POSETRIAGE_SOURCE_DIR); }

// A cracker box mesh, a scene cloud of it moved by a known pose, and a start 2 cm / 10 deg off.
class RegisterFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const core::geometry::TriangleMesh box = core::geometry::make_box({0.060, 0.158, 0.210});
    testing::write_obj(dir_.file("box.obj"), box);
    truth_ = core::geometry::pose_from_xyz_rpy({0.02, -0.01, 0.6}, 0.3, 0.2, -0.5);
    core::io::write_point_cloud(
        dir_.file("scene.ply"),
        core::geometry::transformed(core::geometry::sample_surface(box, 5000, 7), truth_));
    const Eigen::Isometry3d init =
        truth_ * core::geometry::pose_from_axis_angle({1, 1, 0}, 0.17, {0.02, 0, 0});
    std::ostringstream pose;
    pose.precision(17);
    pose << "matrix: [";
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) pose << init.matrix()(r, c) << (r == 3 && c == 3 ? "]\n" : ", ");
    }
    write_text(dir_.file("init.yaml"), pose.str());
  }

  std::string file(const std::string& name) const { return dir_.file(name); }

  // A failed run: non-zero exit, nothing on stdout, one error line on stderr naming `what`.
  void expect_error(const std::string& args, const std::string& what) {
    const RunResult r = run(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_TRUE(r.out.empty()) << args << "\nstdout: " << r.out;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }

  TempDir dir_;
  Eigen::Isometry3d truth_;
};

TEST(Cli, HelpOnEveryLevel) {
  const RunResult top = run("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("register"), std::string::npos);
  const RunResult sub = run("register --help");
  EXPECT_EQ(sub.exit_code, 0);
  for (const char* option : {"--model", "--scene", "--init", "--config", "--json", "--example"}) {
    EXPECT_NE(sub.out.find(option), std::string::npos) << option;
  }
}

TEST(Cli, UsageErrorsExitNonZero) {
  EXPECT_NE(run("").exit_code, 0);
  EXPECT_NE(run("frobnicate").exit_code, 0);
  EXPECT_NE(run("register").exit_code, 0);
  EXPECT_NE(run("register --model x.obj").exit_code, 0);
  EXPECT_NE(run("register --example --model x.obj").exit_code, 0);
}

TEST(Cli, TheThreadCountIsOneOrTwoAndDoesNotChangeTheResult) {
  for (const char* bad : {"0", "3", "many", "2x"}) {
    const RunResult r =
        run("register --example --json", "", std::string("POSETRIAGE_THREADS=") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("POSETRIAGE_THREADS: must be 1 or 2"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << bad;
  }
  const RunResult one = run("register --example --json", "", "POSETRIAGE_THREADS=1");
  const RunResult two = run("register --example --json", "", "POSETRIAGE_THREADS=2");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(nlohmann::json::parse(one.out).at("T_scene_model"),
            nlohmann::json::parse(two.out).at("T_scene_model"));
}

TEST(Cli, ExampleRecoversTheKnownOffset) {
  const RunResult r = run("register --example --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("converged").get<bool>());
  EXPECT_LT(j.at("add").get<double>(), 0.002);
  const RunResult text = run("register --example");
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("error vs known offset"), std::string::npos);
  EXPECT_NE(text.out.find("effective config"), std::string::npos);
}

TEST_F(RegisterFiles, JsonHasEveryFieldAndTheRightPose) {
  const RunResult r = run("register --model " + file("box.obj") + " --scene " + file("scene.ply") +
                          " --init " + file("init.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"T_scene_model", "converged", "iterations", "fitness_1cm", "fitness_2cm", "rmse_inlier",
        "d_model_scene", "d_scene_model", "prepare_ms", "icp_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j.at("converged").get<bool>());
  Eigen::Matrix4d M;
  for (int row = 0; row < 4; ++row) {
    for (int c = 0; c < 4; ++c) M(row, c) = j.at("T_scene_model").at(row).at(c).get<double>();
  }
  const Eigen::Isometry3d T(M);
  EXPECT_LT(core::geometry::rotation_angle_between(T.linear(), truth_.linear()), 0.01);
  EXPECT_LT((T.translation() - truth_.translation()).norm(), 0.002);
  EXPECT_GT(j.at("fitness_1cm").get<double>(), 0.95);
  EXPECT_GT(j.at("icp_ms").get<double>(), 0.0);
  EXPECT_GT(j.at("prepare_ms").get<double>(), 0.0);
  // The effective config travels with the result.
  EXPECT_NE(j.at("config").get<std::string>().find("max_correspondence_distance: 0.05"),
            std::string::npos);
}

TEST_F(RegisterFiles, ModelMayBeAPointCloud) {
  core::io::write_point_cloud(
      file("model.pcd"),
      core::geometry::sample_surface(core::geometry::make_box({0.060, 0.158, 0.210}), 2048, 1));
  const RunResult r = run("register --model " + file("model.pcd") + " --scene " +
                          file("scene.ply") + " --init " + file("init.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out).at("converged").get<bool>());
}

TEST_F(RegisterFiles, BadInputsGiveOneClearMessage) {
  const std::string model = " --model " + file("box.obj");
  const std::string scene = " --scene " + file("scene.ply");
  expect_error("register --model " + file("absent.obj") + scene, file("absent.obj"));
  expect_error("register" + model + " --scene " + file("absent.ply"), file("absent.ply"));

  core::io::write_point_cloud(file("empty.ply"), core::geometry::PointCloud{});
  expect_error("register" + model + " --scene " + file("empty.ply"), "empty");

  core::geometry::PointCloud nan_cloud;
  nan_cloud.points.assign(10, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  core::io::write_point_cloud(file("nan.pcd"), nan_cloud);
  expect_error("register" + model + " --scene " + file("nan.pcd"), "all 10 points are NaN");

  core::geometry::PointCloud two;
  two.points = {{0, 0, 0}, {0.1, 0, 0}};
  core::io::write_point_cloud(file("two.ply"), two);
  expect_error("register" + model + " --scene " + file("two.ply"), "at least 3");

  expect_error("register --model " + file("nan.pcd") + scene, "at least 3");
  write_text(file("uvw.ply"),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float u\nproperty float v\n"
             "property float w\nend_header\n1 2 3\n4 5 6\n7 8 9\n");
  expect_error("register --model " + file("uvw.ply") + scene, "no x, y, z");
  expect_error("register" + model + " --scene " + file("uvw.ply"), "no x, y, z");

  write_text(file("faceless.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  expect_error("register --model " + file("faceless.obj") + scene, "no faces");

  write_text(file("garbage.ply"), "ply\nformat ascii 1.0\nelement vertex 5\nend_header\n");
  expect_error("register" + model + " --scene " + file("garbage.ply"), file("garbage.ply"));

  write_text(file("skew.yaml"), "matrix: [1, 0.2, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]\n");
  expect_error("register" + model + scene + " --init " + file("skew.yaml"), "not orthonormal");

  write_text(file("broken.yaml"), "matrix: [1, 0, 0\n");
  expect_error("register" + model + scene + " --init " + file("broken.yaml"), file("broken.yaml"));

  write_text(file("typo.yaml"), "icp:\n  max_iteratons: 10\n");
  expect_error("register" + model + scene + " --config " + file("typo.yaml"),
               "icp.max_iteratons unknown key");

  expect_error("register" + model + scene + " --config " + file("absent.yaml"),
               file("absent.yaml"));
}

// `register --model` on malformed PLY meshes: each used to crash (SIGSEGV, or an abort inside
// PCL's reader, or 1.4 GB for a 1.3 KB file); now one message naming the file, exit 2.
TEST_F(RegisterFiles, MalformedPlyModelsAreErrorsNotCrashes) {
  const std::string scene = " --scene " + file("scene.ply");
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
      "z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n0.1 0 0\n0 0.1 "
      "0\n0 0 0.1\n";
  const std::pair<std::string, std::string> cases[] = {
      {head + "3 0 1 2\n3 0 1 9\n", "outside [0, 4)"},
      {head + "3 0 1 2\n3 0 1 -5\n", "outside [0, 4)"},
      {head + "3 0 1 2\n3 0 1 4\n", "outside [0, 4)"},
      {head + "3 0 1 2\n200 0 1 3\n", "more than the record holds"},
      {"ply\nformat ascii 1.0\nelement vertex 4294967297\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
       "count in [0,"},
  };
  int k = 0;
  for (const auto& [bytes, what] : cases) {
    const std::string model = file("bad" + std::to_string(k++) + ".ply");
    write_text(model, bytes);
    const RunResult r = run("register --model " + model + scene);
    EXPECT_EQ(r.exit_code, 2) << bytes << r.err;
    EXPECT_NE(r.err.find(model), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  }
  // 10^8 binary vertices declared in a 1.3 KB file.
  std::string big =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  big.resize(1300, '\1');
  write_text(file("big.ply"), big);
  const RunResult r = run("register --model " + file("big.ply") + scene);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("more than the file"), std::string::npos) << r.err;
}

// Zero is a value, not "the default"; negative numbers are not wrapped to 2^64 - 1; each is one
// message naming the option, exit 2, before any work or output.
TEST(Cli, ZeroAndNegativeCountsAreRefused) {
  TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"generate --config configs/dataset.yaml --num 0 --out " + dir.file("g"),
       "--num: must be a whole number >= 1, got '0'"},
      {"generate --config configs/dataset.yaml --num -1 --out " + dir.file("g"), "--num"},
      {"generate --config configs/dataset.yaml --workers 0 --out " + dir.file("g"), "--workers"},
      {"generate --config configs/dataset.yaml --seed -1 --out " + dir.file("g"),
       "--seed: must be a whole number >= 0, got '-1'"},
      {"benchmark --config configs/benchmark.yaml --scenes 0 --out " + dir.file("b"), "--scenes"},
      {"demo --scenes 0 --out " + dir.file("b"), "--scenes: must be a whole number >= 1"},
      {"render --seed -1 --out " + dir.file("r"), "--seed"},
      {"render --index -3 --out " + dir.file("r"), "--index"},
      {"run --seed -1 --dry-run", "--seed"},
      {"mitigate --config configs/mitigation.yaml --case noise --scenes 0", "--scenes"},
      {"mitigate --config configs/mitigation.yaml --case noise --data x --limit 0", "--limit"},
      {"icp-baseline --scenes 0", "--scenes"},
      {"icp-baseline --threshold 0", "--threshold: must be a finite number > 0"},
      {"generate --config configs/dataset.yaml --num 99999999999999999999999 --out " +
           dir.file("g"),
       "--num"},
  };
  for (const auto& [args, what] : cases) {
    const RunResult r = run_in_source(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("posetriage: error: ", 0), 0u) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// Report folders: a non-empty folder or a file is never emptied or replaced without --force,
// and the refusal comes before any work (before, eval, benchmark and mitigate emptied DIR).
TEST(Cli, OutFoldersAreNeverDestroyed) {
  TempDir dir;
  std::filesystem::create_directories(dir.file("full/inner"));
  write_text(dir.file("full/precious"), "keep me");
  write_text(dir.file("full/inner/more"), "and me");
  write_text(dir.file("plain"), "a file");
  for (const std::string& command :
       {std::string("benchmark --config configs/benchmark.yaml --scenes 1 --quiet"),
        std::string("demo --scenes 1 --quiet"),
        std::string("mitigate --config configs/mitigation.yaml --case noise --scenes 1"),
        std::string("eval detector --data ") + dir.file("nodata") + " --model models/detector.pt",
        std::string("eval reconstructor --data ") + dir.file("nodata") +
            " --model models/reconstructor.pt",
        std::string("render")}) {
    for (const auto& [target, what] :
         {std::make_pair(dir.file("full"), std::string("already exists and is not empty")),
          std::make_pair(dir.file("plain"), std::string("is not a folder"))}) {
      const RunResult r = run_in_source(command + " --out " + target);
      EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
      EXPECT_NE(r.err.find(what), std::string::npos) << command << "\n" << r.err;
    }
  }
  EXPECT_EQ(testing::read_text(dir.file("full/precious")), "keep me");
  EXPECT_EQ(testing::read_text(dir.file("full/inner/more")), "and me");
  EXPECT_EQ(testing::read_text(dir.file("plain")), "a file");
  std::size_t entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  }
  EXPECT_EQ(entries, 2u);
}

// Messages name the real cause and value: a folder that cannot be created is bad input (exit
// 2, not an internal error), and 1e-12 is not shown as 0.000000.
TEST(Cli, MessagesShowTheRealValueAndCause) {
  TempDir dir;
  RunResult r = run("render --out /proc/posetriage_cannot_be_here");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/proc/posetriage_cannot_be_here"), std::string::npos) << r.err;
  write_text(dir.file("tiny.yaml"), "icp:\n  voxel_size: 1e-12\n");
  r = run("register --example --config " + dir.file("tiny.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("got 1e-12"), std::string::npos) << r.err;
}

TEST_F(RegisterFiles, FarAwayScenePointsAreHarmless) {
  core::geometry::PointCloud scene = core::io::read_point_cloud(file("scene.ply"));
  scene.points.emplace_back(1e8, 0.0, 0.0);
  scene.points.emplace_back(-3e37, 1e30, 0.0);
  core::io::write_point_cloud(file("far_points.pcd"), scene);
  const RunResult r = run("register --model " + file("box.obj") + " --scene " +
                          file("far_points.pcd") + " --init " + file("init.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out).at("converged").get<bool>());
}

// posetriage render: every case writes every file; bad input leaves nothing behind.
const char* kRenderFiles[] = {"rgb.png",   "depth.png",  "depth_preview.png", "seg.png",
                              "scene.ply", "object.ply", "camera.json",       "gt.json"};

TEST(RenderCli, EveryCaseWritesEveryFile) {
  TempDir dir;
  for (const char* c : {"none", "noise", "bad_init", "occlusion"}) {
    const std::string out = dir.file(c);
    const RunResult r = run(std::string("render --case ") + c + " --seed 3 --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : kRenderFiles)
      EXPECT_TRUE(std::filesystem::is_regular_file(out + "/" + f)) << c << " " << f;
    std::ifstream in(out + "/gt.json");
    const nlohmann::json gt = nlohmann::json::parse(in);
    EXPECT_EQ(gt.at("case").get<std::string>(), c);
    EXPECT_EQ(gt.at("T_cam_object").size(), 4u);
    EXPECT_GT(core::io::read_point_cloud(out + "/object.ply").size(), 1000u);
  }
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(RenderCli, SameSeedSameBytesOnDisk) {
  TempDir dir;
  for (const char* name : {"a", "b"}) {
    ASSERT_EQ(run("render --case noise --seed 5 --out " + dir.file(name)).exit_code, 0);
  }
  ASSERT_EQ(run("render --case noise --seed 6 --out " + dir.file("c")).exit_code, 0);
  for (const char* f : {"depth.png", "rgb.png", "seg.png", "object.ply", "gt.json"}) {
    EXPECT_EQ(file_bytes(dir.file("a") + "/" + f), file_bytes(dir.file("b") + "/" + f)) << f;
  }
  EXPECT_NE(file_bytes(dir.file("a") + "/depth.png"), file_bytes(dir.file("c") + "/depth.png"));
}

TEST(RenderCli, StereoSensorWritesTheIrPair) {
  TempDir dir;
  const RunResult r = run("render --sensor stereo --case none --out " + dir.file("stereo"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"ir_left.png", "ir_right.png", "depth.png", "object.ply", "gt.json"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir.file("stereo") + "/" + f)) << f;
  }
  EXPECT_GT(core::io::read_point_cloud(dir.file("stereo") + "/object.ply").size(), 1000u);
  const RunResult bad = run("render --sensor lidar --out " + dir.file("bad"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--sensor"), std::string::npos);
  write_text(dir.file("preset.yaml"), "sensor:\n  model: stereo\nstereo:\n  preset: kinect\n");
  const RunResult preset =
      run("render --config " + dir.file("preset.yaml") + " --out " + dir.file("bad"));
  EXPECT_NE(preset.exit_code, 0);
  EXPECT_NE(preset.err.find("stereo.preset"), std::string::npos) << preset.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad")));
}

TEST(RenderCli, YcbMeshObjectRenders) {
  // Needs ../shared/ycb.
  testing::ycb_mesh_path("003_cracker_box");
  TempDir dir;
  write_text(dir.file("ycb.yaml"), "scene:\n  target: ycb_cracker_box\nobjects:\n  mesh_dir: " +
                                       testing::ycb_dir() + "\n");
  for (const char* c : {"none", "noise", "bad_init", "occlusion"}) {
    const std::string out = dir.file(c);
    const RunResult r =
        run("render --config " + dir.file("ycb.yaml") + " --case " + c + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : kRenderFiles)
      EXPECT_TRUE(std::filesystem::is_regular_file(out + "/" + f)) << c << " " << f;
  }
}

TEST(RenderCli, BadInputLeavesNoOutput) {
  TempDir dir;
  const auto expect_failure = [&](const std::string& args, const std::string& what) {
    const RunResult r = run(args + " --out " + dir.file("out"));
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("out"))) << args;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
    }
  };
  expect_failure("render --case sideways", "--case");
  write_text(dir.file("teapot.yaml"), "scene:\n  target: teapot\n");
  expect_failure("render --config " + dir.file("teapot.yaml"), "unknown object 'teapot'");
  write_text(dir.file("range.yaml"), "sensor:\n  min_range: 2.0\n  max_range: 1.0\n");
  expect_failure("render --config " + dir.file("range.yaml"), "sensor.max_range");
  write_text(dir.file("typo.yaml"), "sensr:\n  min_range: 2.0\n");
  expect_failure("render --config " + dir.file("typo.yaml"), "sensr unknown key");
  write_text(dir.file("nomesh.yaml"),
             "scene:\n  target: ycb_cracker_box\nobjects:\n  mesh_dir: /nonexistent\n");
  expect_failure("render --config " + dir.file("nomesh.yaml"),
                 "/nonexistent/003_cracker_box/visual.obj");
  write_text(dir.file("far.yaml"),
             "scene:\n  camera_distance_min: 12\n  camera_distance_max: 12\n");
  expect_failure("render --config " + dir.file("far.yaml"), "does not see the target");
  // Occluder placement that cannot reach the visible range within the attempts.
  write_text(dir.file("occl.yaml"),
             "cases:\n  visible_min: 0.001\n  visible_max: 0.002\n  occlusion_attempts: 3\n");
  expect_failure("render --case occlusion --config " + dir.file("occl.yaml"), "cases.visible_min");
  write_text(dir.file("badsize.yaml"), "objects:\n  catalog: " + dir.file("cat.yaml") + "\n");
  write_text(dir.file("cat.yaml"),
             "builtin:\n  - {name: odd, shape: box, size: [0.1, wide, 0.1]}\n");
  expect_failure("render --config " + dir.file("badsize.yaml"), "builtin[0].size holds 'wide'");
  // An existing folder is kept unless --force.
  std::filesystem::create_directory(dir.file("kept"));
  write_text(dir.file("kept/precious"), "keep me");
  const RunResult r = run("render --out " + dir.file("kept"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("already exists"), std::string::npos);
  // "DIR/" names the same folder; a failed --force run leaves the old contents in place.
  EXPECT_NE(run("render --out " + dir.file("kept") + "/").exit_code, 0);
  EXPECT_NE(run("render --case sideways --force --out " + dir.file("kept") + "/").exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir.file("kept/precious")));
  // A successful --force replaces it whole, with nothing left beside it.
  ASSERT_EQ(run("render --force --out " + dir.file("kept") + "/").exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("kept/precious")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("kept/gt.json")));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".replaced"), std::string::npos) << entry.path();
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  }
}

TEST_F(RegisterFiles, NotConvergingIsDataNotAnError) {
  // A start 1 m away: nothing is within reach, ICP reports it and the command succeeds.
  write_text(file("far.yaml"), "translation: [1.0, 0, 0.6]\nrotation_xyzw: [0, 0, 0, 1]\n");
  const RunResult r = run("register --model " + file("box.obj") + " --scene " + file("scene.ply") +
                          " --init " + file("far.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.at("converged").get<bool>());
  EXPECT_EQ(j.at("status").get<std::string>(), "too_few_correspondences");
}

}  // namespace
}  // namespace posetriage::experiments
