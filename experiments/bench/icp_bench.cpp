// ICP speed and accuracy: posetriage's ICP against pcl::IterativeClosestPoint on identical
// clouds (2,048 model and 2,048 scene points, 1 mm noise, start 2 cm / 10 deg off, 30 fixed
// iterations, one thread).
//
//   build/posetriage_icp_bench [--ycb-dir DIR] [Google Benchmark flags]
//
// DIR defaults to ../shared/ycb (relative to the working directory); without it only the
// built-in shape runs. Counters: add_mm / rot_deg / trans_mm are the final errors against the
// ground truth, prepare_ms the per-model work of posetriage (not part of the timed loop).

#include <benchmark/benchmark.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"

namespace {

using posetriage::core::PointCloud;

constexpr int kPoints = 2048;
constexpr int kIterations = 30;
constexpr double kMaxCorrespondence = 0.05;

// One benchmark case: model and scene clouds of one shape, the truth and the start.
struct Case {
  std::string name;
  PointCloud model;
  PointCloud scene;
  Eigen::Isometry3d T_truth;
  Eigen::Isometry3d T_init;
};

Case make_case(const std::string& name, const posetriage::core::TriangleMesh& mesh) {
  Case c;
  c.name = name;
  c.model = posetriage::core::sample_surface(mesh, kPoints, 1);
  const PointCloud resampled = posetriage::core::sample_surface(mesh, kPoints, 2);
  // The object 0.6 m in front of the camera, rotated; the start is 2 cm and 10 deg off.
  c.T_truth = posetriage::core::pose_from_xyz_rpy({0.05, -0.02, 0.6}, 0.3, -0.2, 0.8);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (const auto& p : resampled.points) {
    c.scene.points.push_back(c.T_truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const Eigen::Vector3d offset = Eigen::Vector3d(1.0, -1.0, 0.5).normalized() * 0.02;
  c.T_init = c.T_truth * posetriage::core::pose_from_axis_angle({0.2, 1.0, -0.4},
                                                                10.0 * M_PI / 180.0, offset);
  return c;
}

void report_errors(benchmark::State& state, const Case& c, const Eigen::Isometry3d& T) {
  state.counters["add_mm"] = posetriage::core::add_error(c.model.points, T, c.T_truth) * 1e3;
  state.counters["rot_deg"] = posetriage::core::rotation_error(T, c.T_truth) * 180.0 / M_PI;
  state.counters["trans_mm"] = posetriage::core::translation_error(T, c.T_truth) * 1e3;
}

void bm_posetriage(benchmark::State& state, const Case& c,
                   posetriage::core::CorrespondenceDirection direction) {
  const posetriage::core::ModelIndex index(c.model.points);
  posetriage::core::IcpConfig config;
  config.max_iterations = kIterations;
  config.translation_tolerance = 0.0;
  config.rotation_tolerance = 0.0;
  config.voxel_size = 0.0;  // identical clouds for both libraries
  config.max_correspondence_distance = kMaxCorrespondence;
  config.direction = direction;
  posetriage::core::IcpResult result;
  for (auto _ : state) {
    result = posetriage::core::icp(index, c.scene, c.T_init, config);
    benchmark::DoNotOptimize(result);
  }
  if (result.iterations != kIterations) state.SkipWithError("ICP did not run 30 iterations");
  report_errors(state, c, result.T_scene_model);
  state.counters["prepare_ms"] = index.build_ms();
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<Eigen::Vector3d>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  }
  return cloud;
}

void bm_pcl(benchmark::State& state, const Case& c) {
  // PCL aligns the source (model, pre-placed at the start) to the target (scene).
  const auto model_at_init = to_pcl([&] {
    std::vector<Eigen::Vector3d> placed;
    for (const auto& p : c.model.points) placed.push_back(c.T_init * p);
    return placed;
  }());
  const auto scene = to_pcl(c.scene.points);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  Eigen::Matrix4f correction = Eigen::Matrix4f::Identity();
  for (auto _ : state) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(model_at_init);
    icp.setInputTarget(scene);
    icp.setMaximumIterations(kIterations);
    icp.setMaxCorrespondenceDistance(kMaxCorrespondence);
    // Zero epsilons: PCL runs all 30 iterations, as ours does.
    icp.setTransformationEpsilon(0.0);
    icp.setTransformationRotationEpsilon(0.0);
    icp.setEuclideanFitnessEpsilon(0.0);
    icp.align(aligned);
    correction = icp.getFinalTransformation();
    benchmark::DoNotOptimize(correction);
  }
  Eigen::Isometry3d T_correction(correction.cast<double>());
  report_errors(state, c, T_correction * c.T_init);
}

std::vector<Case> make_cases(const std::string& ycb_dir) {
  std::vector<Case> cases;
  cases.push_back(make_case("box_cracker", posetriage::core::make_box({0.060, 0.158, 0.210})));
  if (!std::filesystem::is_directory(ycb_dir)) {
    std::fprintf(stderr, "icp_bench: %s not found; YCB mesh cases skipped\n", ycb_dir.c_str());
    return cases;
  }
  for (const char* object : {"003_cracker_box", "005_tomato_soup_can"}) {
    const std::string path = ycb_dir + "/" + object + "/visual.obj";
    cases.push_back(make_case(std::string("ycb_") + object, posetriage::core::load_mesh(path)));
  }
  return cases;
}

}  // namespace

int main(int argc, char** argv) {
  // Our own flag first; the rest goes to Google Benchmark.
  std::string ycb_dir = "../shared/ycb";
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--ycb-dir") == 0 && i + 1 < argc) {
      ycb_dir = argv[++i];
    } else {
      args.push_back(argv[i]);
    }
  }
  static const std::vector<Case> cases = make_cases(ycb_dir);
  for (const Case& c : cases) {
    benchmark::RegisterBenchmark(("posetriage_scene_to_model/" + c.name).c_str(), bm_posetriage, c,
                                 posetriage::core::CorrespondenceDirection::scene_to_model)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("posetriage_model_to_scene/" + c.name).c_str(), bm_posetriage, c,
                                 posetriage::core::CorrespondenceDirection::model_to_scene)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("pcl/" + c.name).c_str(), bm_pcl, c)->Unit(benchmark::kMillisecond);
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
