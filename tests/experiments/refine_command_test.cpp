// posetriage refine on BOP folders: one written by `posetriage generate` (known truth), one made
// by hand (depth_scale 0.1, a mesh and a point-cloud model), the results CSV, --perturb, and
// every bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/depth_raster.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "experiments/bop/bop_dataset.hpp"
#include "experiments/bop/bop_metrics.hpp"
#include "experiments/io/png_writer.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::TempDir;
using testing::write_text;

int run(const std::string& args, const TempDir& dir, std::string* err = nullptr) {
  // From the repository root: the default --loop-config names configs/ and models/ relative to it.
  const std::string command = "cd " + std::string(POSETRIAGE_SOURCE_DIR) + " && " +
                              std::string(POSETRIAGE_BINARY) + " " + args + " > " +
                              dir.file("stdout") + " 2> " + dir.file("stderr");
  const int status = std::system(command.c_str());
  if (err) *err = read_text(dir.file("stderr"));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<nlohmann::json> traces(const std::string& file) {
  std::vector<nlohmann::json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

// A BOP split written by generate: clean scenes only, so ICP from the truth must stay on it.
class RefineGenerated : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    write_text(dir_->file("d.yaml"),
               "scene:\n  width: 320\n  height: 240\ndataset:\n  num_samples: 6\n  points: 256\n  "
               "chunk_size: 6\n"
               "  objects: [cracker_box, sugar_box]\n  case_weights: {none: 1, noise: 0, bad_init: "
               "0, occlusion: 0}\n");
    std::string err;
    ASSERT_EQ(
        run("generate --quiet --config " + dir_->file("d.yaml") + " --out " + dir_->file("data"),
            *dir_, &err),
        0)
        << err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string bop() { return dir_->file("data/bop"); }
  static TempDir* dir_;
};
TempDir* RefineGenerated::dir_ = nullptr;

TEST_F(RefineGenerated, IcpFromTheTruthStaysOnTheTruth) {
  TempDir dir;
  std::string err;
  for (const char* crop : {"mask", "hypothesis"}) {
    const std::string out = dir.file(std::string("r_") + crop);
    ASSERT_EQ(run("refine --quiet --bop " + bop() +
                      " --split train --perturb 0 0 --method icp --crop " + crop + " --out " + out,
                  dir, &err),
              0)
        << err;
    const nlohmann::json m = nlohmann::json::parse(read_text(out + "/metrics.json"));
    const nlohmann::json& icp = m["methods"]["icp"]["overall"];
    EXPECT_EQ(icp["n"].get<int>(), 6) << crop;
    EXPECT_LT(icp["adds_mean_mm"].get<double>(), 2.0) << crop;
    EXPECT_DOUBLE_EQ(m["methods"]["hypothesis"]["overall"]["adds_1cm"].get<double>(), 1.0);
    // The CSV is a BOP results file of the six estimates, and it reads back.
    const std::vector<bop::BopEstimate> back =
        bop::read_bop_results(out + "/posetriage_bop-train.csv");
    EXPECT_EQ(back.size(), 6u) << crop;
    for (const bop::BopEstimate& e : back) EXPECT_GT(e.time, 0.0);
    EXPECT_EQ(traces(out + "/traces.jsonl").size(), 6u);
  }
}

// The triage loop runs on recorded frames; its hypotheses, seeded, are the same every run, and a
// results CSV of them gives the same hypotheses back.
TEST_F(RefineGenerated, PerturbIsDeterministicAndTheLoopRuns) {
  TempDir dir;
  std::string err;
  const std::string args =
      "refine --quiet --bop " + bop() + " --split train --perturb 0.02 10 --seed 5 --out ";
  ASSERT_EQ(run(args + dir.file("a"), dir, &err), 0) << err;
  ASSERT_EQ(run(args + dir.file("b") + " --method icp", dir, &err), 0) << err;
  const auto a = traces(dir.file("a/traces.jsonl")), b = traces(dir.file("b/traces.jsonl"));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k]["T_init"], b[k]["T_init"]);
    EXPECT_EQ(a[k]["trace"]["stages"].front()["stage"], "estimate");
  }
  const nlohmann::json m = nlohmann::json::parse(read_text(dir.file("a/metrics.json")));
  EXPECT_TRUE(m["methods"].contains("posetriage"));
  const nlohmann::json& d = m["detector"];
  EXPECT_EQ(d["accepted_good"].get<int>() + d["accepted_bad"].get<int>() +
                d["rejected_good"].get<int>() + d["rejected_bad"].get<int>(),
            6);
  // Another seed, other hypotheses.
  ASSERT_EQ(run("refine --quiet --bop " + bop() +
                    " --split train --perturb 0.02 10 --seed 6 --method icp --out " + dir.file("c"),
                dir, &err),
            0)
      << err;
  EXPECT_NE(traces(dir.file("c/traces.jsonl"))[0]["T_init"], a[0]["T_init"]);
}

TEST_F(RefineGenerated, ResultsCsvRoundTripsAsHypotheses) {
  TempDir dir;
  std::string err;
  ASSERT_EQ(run("refine --quiet --bop " + bop() +
                    " --split train --perturb 0.01 5 --method icp --out " + dir.file("a"),
                dir, &err),
            0)
      << err;
  const std::string csv = dir.file("a/posetriage_bop-train.csv");
  const std::vector<bop::BopEstimate> first = bop::read_bop_results(csv);
  // Written and read again: the same ids, scores, times and poses (to the file's precision).
  write_text(dir.file("again.csv"), bop::bop_results_csv(first));
  const std::vector<bop::BopEstimate> again = bop::read_bop_results(dir.file("again.csv"));
  ASSERT_EQ(again.size(), first.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(again[k].scene_id, first[k].scene_id);
    EXPECT_EQ(again[k].im_id, first[k].im_id);
    EXPECT_EQ(again[k].obj_id, first[k].obj_id);
    EXPECT_NEAR(again[k].score, first[k].score, 1e-6);
    EXPECT_NEAR(again[k].time, first[k].time, 1e-6);
    EXPECT_TRUE(again[k].T_cam_object.isApprox(first[k].T_cam_object, 1e-6));
  }
  // The estimates as another method's hypotheses: refining again starts from them.
  ASSERT_EQ(run("refine --quiet --bop " + bop() + " --split train --hypotheses " + csv +
                    " --method icp --out " + dir.file("b"),
                dir, &err),
            0)
      << err;
  const auto t = traces(dir.file("b/traces.jsonl"));
  ASSERT_EQ(t.size(), first.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(t[k]["T_init"][r][3].get<double>(), first[k].T_cam_object.translation()[r], 1e-6);
    }
  }
}

// A folder made by hand: depth in 0.1 mm units, object 1 a mesh (a box), object 2 a plain point
// cloud of a box's surface; both found again from 1 cm / 5 degree offsets with the hypothesis crop.
TEST(RefineHandMade, DepthScaleAPointCloudModelAndAMeshModel) {
  TempDir dir;
  const fs::path root = dir.path() / "hand";
  fs::create_directories(root / "models");
  fs::create_directories(root / "test" / "000001" / "depth");
  const core::geometry::TriangleMesh box1 = core::geometry::make_box({0.06, 0.10, 0.14}),
                                     box2 = core::geometry::make_box({0.05, 0.05, 0.09});
  // Models in mm: a mesh, and the vertices of a dense sample only.
  {
    std::ostringstream ply;
    ply << "ply\nformat ascii 1.0\nelement vertex " << box1.vertices.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
        << box1.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& v : box1.vertices)
      ply << 1000 * v.x() << " " << 1000 * v.y() << " " << 1000 * v.z() << "\n";
    for (const auto& t : box1.triangles) ply << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    write_text((root / "models" / "obj_000001.ply").string(), ply.str());
    const core::geometry::PointCloud cloud = core::geometry::sample_surface(box2, 3000, 2);
    std::ostringstream pc;
    pc << "ply\nformat ascii 1.0\nelement vertex " << cloud.size()
       << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (const auto& p : cloud.points)
      pc << 1000 * p.x() << " " << 1000 * p.y() << " " << 1000 * p.z() << "\n";
    write_text((root / "models" / "obj_000002.ply").string(), pc.str());
  }
  write_text((root / "models" / "models_info.json").string(),
             "{\"1\": {\"diameter\": 182.8}, \"2\": {\"diameter\": 114.9}}");
  // One image: both boxes standing apart on a table plane, seen from 0.7 m, depth_scale 0.1.
  core::geometry::PinholeCamera camera;
  const Eigen::Isometry3d T_cam_table =
      core::geometry::pose_from_xyz_rpy({0, 0.05, 0.75}, 2.2, 0, 0);
  const Eigen::Isometry3d T1 =
      T_cam_table * core::geometry::pose_from_xyz_rpy({-0.08, 0, 0.07}, 0, 0, 0.3);
  const Eigen::Isometry3d T2 =
      T_cam_table * core::geometry::pose_from_xyz_rpy({0.09, 0.02, 0.045}, 0, 0, -0.5);
  core::geometry::TriangleMesh scene = core::geometry::make_box({0.6, 0.6, 0.002});
  for (auto& v : scene.vertices) v = T_cam_table * v;
  for (const auto& [mesh, T] : {std::pair{&box1, T1}, std::pair{&box2, T2}}) {
    const int offset = static_cast<int>(scene.vertices.size());
    for (const auto& v : mesh->vertices) scene.vertices.push_back(T * v);
    for (const auto& t : mesh->triangles)
      scene.triangles.emplace_back(t + Eigen::Vector3i::Constant(offset));
  }
  const core::geometry::DepthImage depth =
      core::geometry::render_depth(scene, Eigen::Isometry3d::Identity(), camera);
  std::vector<std::uint16_t> units(depth.depth.size());
  for (std::size_t i = 0; i < units.size(); ++i)
    units[i] = static_cast<std::uint16_t>(std::lround(depth.depth[i] * 1000.0 / 0.1));
  io::write_png_gray16((root / "test" / "000001" / "depth" / "000003.png").string(), depth.width,
                       depth.height, units);
  write_text((root / "test" / "000001" / "scene_camera.json").string(),
             "{\"3\": {\"cam_K\": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1], \"depth_scale\": 0.1}}");
  const auto gt = [](const Eigen::Isometry3d& T, int id) {
    nlohmann::json R = nlohmann::json::array(), t = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R.push_back(T.linear()(r, c));
      t.push_back(1000.0 * T.translation()[r]);
    }
    return nlohmann::json{{"cam_R_m2c", R}, {"cam_t_m2c", t}, {"obj_id", id}};
  };
  write_text((root / "test" / "000001" / "scene_gt.json").string(),
             nlohmann::json{{"3", {gt(T1, 1), gt(T2, 2)}}}.dump());
  std::string err;
  ASSERT_EQ(run("refine --quiet --bop " + root.string() + " --perturb 0.01 5 --method icp --out " +
                    dir.file("r"),
                dir, &err),
            0)
      << err;
  const nlohmann::json m = nlohmann::json::parse(read_text(dir.file("r/metrics.json")));
  for (const char* obj : {"1", "2"}) {
    const nlohmann::json& s = m["methods"]["icp"]["per_object"][obj];
    EXPECT_EQ(s["n"].get<int>(), 1) << obj;
    EXPECT_LT(s["adds_mean_mm"].get<double>(), 3.0) << obj;
  }
  const auto t = traces(dir.file("r/traces.jsonl"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_TRUE(t[0]["crop"]["plane_removed"].get<bool>());
}

// MSSD over the symmetries: a box turned by its symmetry is no error; turned otherwise it is.
TEST(BopMetrics, SymmetriesAndRecalls) {
  bop::BopObject box;
  box.vertices = core::geometry::make_box({0.1, 0.2, 0.3}).vertices;
  box.points = box.vertices;
  box.diameter = std::sqrt(0.01 + 0.04 + 0.09);
  Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.symmetries = {Eigen::Isometry3d::Identity(), flip};
  core::geometry::PinholeCamera camera;
  const Eigen::Isometry3d truth = core::geometry::pose_from_xyz_rpy({0, 0, 0.8}, 0.1, 0.2, 0.3);
  EXPECT_NEAR(bop::pose_errors(box, camera, truth * flip, truth).mssd, 0.0, 1e-9);
  EXPECT_NEAR(bop::pose_errors(box, camera, truth * flip, truth).mspd, 0.0, 1e-6);
  const Eigen::Isometry3d shifted = Eigen::Translation3d(0.01, 0, 0) * truth;
  EXPECT_NEAR(bop::pose_errors(box, camera, shifted, truth).mssd, 0.01, 1e-9);
  EXPECT_NEAR(bop::pose_errors(box, camera, shifted, truth).add, 0.01, 1e-9);
  // Recall: 0.01 m against 0.05 d ... 0.5 d of d = 0.374 m: below every threshold.
  EXPECT_DOUBLE_EQ(bop::mssd_recall({0.01}, {box.diameter}), 1.0);
  EXPECT_DOUBLE_EQ(bop::mssd_recall({0.1}, {0.5}),
                   0.6);  // below 0.25 d .. 0.5 d: 6 of the 10 thresholds
  EXPECT_DOUBLE_EQ(bop::mspd_recall({12.0}, {640.0}), 0.8);  // below 15 .. 50 px
}

TEST(RefineCli, BadInputIsOneMessageAndNothingWritten) {
  TempDir dir;
  const fs::path root = dir.path() / "bop";
  fs::create_directories(root / "models");
  fs::create_directories(root / "test" / "000001" / "depth");
  write_text((root / "models" / "obj_000001.ply").string(),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
             "y\nproperty float z\nend_header\n0 0 0\n10 0 0\n0 10 0\n");
  write_text((root / "test" / "000001" / "scene_camera.json").string(),
             "{\"1\": {\"cam_K\": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]}}");
  io::write_png_gray16((root / "test" / "000001" / "depth" / "000001.png").string(), 4, 4,
                       std::vector<std::uint16_t>(16, 700));
  const std::string base =
      "refine --quiet --bop " + root.string() + " --method icp --out " + dir.file("out");
  const auto csv = [&](const std::string& name, const std::string& rows) {
    write_text(dir.file(name), "scene_id,im_id,obj_id,score,R,t,time\n" + rows);
    return " --hypotheses " + dir.file(name);
  };
  const std::string R = "1 0 0 0 1 0 0 0 1";
  const std::pair<std::string, std::string> cases[] = {
      {"refine --quiet --bop " + dir.file("none") + " --perturb 0 0 --out " + dir.file("out"),
       dir.file("none") + ": no such folder"},
      {base + " --split val --perturb 0 0", "val: no such folder"},
      {base + " --perturb 0 0", "--perturb: needs scene_gt.json"},
      {base, "give either --hypotheses"},
      {base + " --perturb 0.02 400", "--perturb"},
      {base + " --crop box --perturb 0 0", "--crop: must be mask or hypothesis"},
      {base + csv("cols.csv", "1,1,1,1," + R + ",0 0 700\n"), "line 2: expected 7 columns"},
      {base + csv("nan.csv", "1,1,1,1," + R + ",0 nan 700,0.1\n"),
       "line 2: t: 'nan' is not a finite number"},
      {base + csv("rot.csv", "1,1,1,1,1 0 0 0 2 0 0 0 1,0 0 700,0.1\n"), "R is not a rotation"},
      {base + csv("obj.csv", "1,1,7,1," + R + ",0 0 700,0.1\n"), "obj_000007.ply: is missing"},
      {base + csv("img.csv", "1,9,1,1," + R + ",0 0 700,0.1\n"), "scene 1 image 9 is not in"},
      {base + " --hypotheses " + dir.file("absent.csv"), "absent.csv: cannot be read"},
  };
  for (const auto& [args, what] : cases) {
    std::string err;
    EXPECT_EQ(run(args, dir, &err), 2) << args << "\n" << err;
    EXPECT_NE(err.find(what), std::string::npos) << args << "\n" << err;
    EXPECT_FALSE(fs::exists(dir.file("out"))) << args;
  }
  write_text(dir.file("header.csv"), "scene,im,obj\n");
  std::string err;
  EXPECT_EQ(run(base + " --hypotheses " + dir.file("header.csv"), dir, &err), 2);
  EXPECT_NE(err.find("line 1: expected the header"), std::string::npos) << err;
  // An image missing from scene_camera.json, a missing depth PNG, and an 8-bit depth PNG.
  write_text(
      (root / "test" / "000001" / "scene_gt.json").string(),
      "{\"2\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], \"cam_t_m2c\": [0,0,700], \"obj_id\": 1}]}");
  EXPECT_EQ(run(base + " --perturb 0 0", dir, &err), 2);
  EXPECT_NE(err.find("has no entry for image 2 of scene_gt.json"), std::string::npos) << err;
  write_text(
      (root / "test" / "000001" / "scene_gt.json").string(),
      "{\"1\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], \"cam_t_m2c\": [0,0,700], \"obj_id\": 1}]}");
  write_text((root / "test" / "000001" / "scene_camera.json").string(),
             "{\"1\": {\"cam_K\": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]}, \"4\": {\"cam_K\": "
             "[525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]}}");
  EXPECT_EQ(run(base + " --perturb 0 0", dir, &err), 2);
  EXPECT_NE(err.find("000004.png: is missing"), std::string::npos) << err;
  write_text((root / "test" / "000001" / "scene_camera.json").string(),
             "{\"1\": {\"cam_K\": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]}}");
  io::write_png_gray8((root / "test" / "000001" / "depth" / "000001.png").string(), 4, 4,
                      std::vector<std::uint8_t>(16, 7));
  EXPECT_EQ(run(base + " --perturb 0 0", dir, &err), 2);
  EXPECT_NE(err.find("is not a 16-bit single-channel depth PNG"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir.file("out")));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace posetriage::experiments
