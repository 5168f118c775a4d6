// ICP speed and accuracy: posetriage's ICP against pcl::IterativeClosestPoint on identical
// clouds (2,048 model and 2,048 scene points, 1 mm noise, start 2 cm / 10 deg off, 30 fixed
// iterations, one thread). Each case cycles through 10 scenes (fresh surface samples, random
// orientations and start directions); the error counters are the means over those 10.
//
//   build/posetriage_icp_bench [--ycb-dir DIR] [Google Benchmark flags]
//
// DIR defaults to ../shared/ycb (relative to the working directory); without it only the
// built-in shape runs. Counters: add_mm / rot_deg / trans_mm are the final errors against the
// ground truth (ADD-S against 20,000 surface points), prepare_ms the per-model work of
// posetriage (not part of the timed loop). The single_view_bias cases measure how far ICP
// started at the truth drifts on one view of each YCB mesh, per correspondence direction.

#include <benchmark/benchmark.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/depth_raster.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/mesh_io.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"

namespace {

using posetriage::core::geometry::PointCloud;

constexpr int kPoints = 2048;
constexpr int kIterations = 30;
constexpr double kMaxCorrespondence = 0.05;

constexpr int kTrials = 10;

// One registration problem: model and scene clouds of one shape, the truth and the start.
struct Trial {
  PointCloud scene;
  Eigen::Isometry3d T_truth;
  Eigen::Isometry3d T_init;
};

// One benchmark case: a shape's model cloud and kTrials scenes with their starts.
struct Case {
  std::string name;
  posetriage::core::geometry::TriangleMesh mesh;
  PointCloud model;
  PointCloud dense;  // 20,000 surface points for ADD-S
  std::vector<Trial> trials;
};

Case make_case(const std::string& name, const posetriage::core::geometry::TriangleMesh& mesh) {
  Case c;
  c.name = name;
  c.mesh = mesh;
  c.model = posetriage::core::geometry::sample_surface(mesh, kPoints, 1);
  c.dense = posetriage::core::geometry::sample_surface(mesh, 20000, 9);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < kTrials; ++k) {
    // A fresh surface sample at a random orientation 0.6 m in front of the camera, 1 mm noise;
    // the start is 2 cm and 10 deg off along random directions.
    Trial t;
    const PointCloud resampled = posetriage::core::geometry::sample_surface(mesh, kPoints, 100 + k);
    t.T_truth = posetriage::core::geometry::pose_from_xyz_rpy({0.05, -0.02, 0.6}, 3.0 * gauss(rng),
                                                              3.0 * gauss(rng), 3.0 * gauss(rng));
    for (const auto& p : resampled.points) {
      t.scene.points.push_back(t.T_truth * p +
                               0.001 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
    }
    const Eigen::Vector3d offset =
        Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * 0.02;
    const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
    t.T_init = t.T_truth *
               posetriage::core::geometry::pose_from_axis_angle(axis, 10.0 * M_PI / 180.0, offset);
    c.trials.push_back(std::move(t));
  }
  return c;
}

// Mean final errors over the case's trials, as benchmark counters.
void report_errors(benchmark::State& state, const Case& c,
                   const std::vector<Eigen::Isometry3d>& estimates) {
  double add = 0.0, add_sq = 0.0, adds = 0.0, rot = 0.0, trans = 0.0;
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::Isometry3d& truth = c.trials[k].T_truth;
    const double e = posetriage::core::metrics::add_error(c.model.points, estimates[k], truth);
    add += e;
    add_sq += e * e;
    adds += posetriage::core::metrics::adds_error(c.dense.points, estimates[k], truth);
    rot += posetriage::core::metrics::rotation_error(estimates[k], truth);
    trans += posetriage::core::metrics::translation_error(estimates[k], truth);
  }
  state.counters["add_mm"] = add / kTrials * 1e3;
  // Spread of ADD over the trials (sample standard deviation).
  state.counters["add_sd_mm"] =
      std::sqrt(std::max(0.0, (add_sq - add * add / kTrials) / (kTrials - 1))) * 1e3;
  state.counters["adds_mm"] = adds / kTrials * 1e3;
  state.counters["rot_deg"] = rot / kTrials * 180.0 / M_PI;
  state.counters["trans_mm"] = trans / kTrials * 1e3;
}

void bm_posetriage(benchmark::State& state, const Case& c,
                   posetriage::core::registration::CorrespondenceDirection direction) {
  const posetriage::core::registration::ModelIndex index(c.model.points);
  posetriage::core::registration::IcpConfig config;
  config.max_iterations = kIterations;
  config.translation_tolerance = 0.0;
  config.rotation_tolerance = 0.0;
  config.relative_rmse_tolerance = 0.0;
  config.voxel_size = 0.0;  // identical clouds for both libraries
  config.max_correspondence_distance = kMaxCorrespondence;
  config.direction = direction;
  std::vector<Eigen::Isometry3d> estimates(kTrials);
  int k = 0;
  for (auto _ : state) {
    const Trial& t = c.trials[k];
    const posetriage::core::registration::IcpResult result =
        posetriage::core::registration::icp(index, t.scene, t.T_init, config);
    if (result.iterations != kIterations) state.SkipWithError("ICP did not run 30 iterations");
    estimates[k] = result.T_scene_model;
    k = (k + 1) % kTrials;
  }
  for (int j = 0; j < kTrials; ++j) {
    estimates[j] =
        posetriage::core::registration::icp(index, c.trials[j].scene, c.trials[j].T_init, config)
            .T_scene_model;
  }
  report_errors(state, c, estimates);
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

// PCL aligns the source (the model, pre-placed at the start) to the target (the scene).
Eigen::Isometry3d pcl_icp(const pcl::PointCloud<pcl::PointXYZ>::Ptr& model_at_init,
                          const pcl::PointCloud<pcl::PointXYZ>::Ptr& scene,
                          const Eigen::Isometry3d& T_init) {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setInputSource(model_at_init);
  icp.setInputTarget(scene);
  icp.setMaximumIterations(kIterations);
  icp.setMaxCorrespondenceDistance(kMaxCorrespondence);
  // Zero epsilons: PCL runs all 30 iterations, as ours does.
  icp.setTransformationEpsilon(0.0);
  icp.setTransformationRotationEpsilon(0.0);
  icp.setEuclideanFitnessEpsilon(0.0);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned);
  return Eigen::Isometry3d(icp.getFinalTransformation().cast<double>()) * T_init;
}

void bm_pcl(benchmark::State& state, const Case& c) {
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> models, scenes;
  for (const Trial& t : c.trials) {
    models.push_back(to_pcl(posetriage::core::geometry::transformed(c.model.points, t.T_init)));
    scenes.push_back(to_pcl(t.scene.points));
  }
  std::vector<Eigen::Isometry3d> estimates(kTrials);
  int k = 0;
  for (auto _ : state) {
    estimates[k] = pcl_icp(models[k], scenes[k], c.trials[k].T_init);
    k = (k + 1) % kTrials;
  }
  for (int j = 0; j < kTrials; ++j)
    estimates[j] = pcl_icp(models[j], scenes[j], c.trials[j].T_init);
  report_errors(state, c, estimates);
}

// Bias on a single view: the object seen once from a camera 0.6 m away (exact depth, every
// pixel), ICP started at the truth with the default settings; how far the estimate wanders off
// is the bias of the correspondence direction. Mean over six viewpoints.
void bm_single_view_bias(benchmark::State& state, const Case& c,
                         posetriage::core::registration::CorrespondenceDirection direction) {
  const posetriage::core::registration::ModelIndex index(c.model.points);
  posetriage::core::registration::IcpConfig config;
  config.direction = direction;
  const posetriage::core::geometry::PinholeCamera camera;
  std::vector<PointCloud> views;
  std::vector<Eigen::Isometry3d> truths;
  for (int v = 0; v < 6; ++v) {
    truths.push_back(posetriage::core::geometry::pose_from_xyz_rpy({0.0, 0.0, 0.6}, 0.5 * v,
                                                                   0.3 + 0.2 * v, 1.0 * v));
    views.push_back(posetriage::core::geometry::back_project(
        posetriage::core::geometry::render_depth(c.mesh, truths.back(), camera), camera));
  }
  double trans = 0.0, adds = 0.0;
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        posetriage::core::registration::icp(index, views[k], truths[k], config));
    k = (k + 1) % 6;
  }
  for (int v = 0; v < 6; ++v) {
    const auto r = posetriage::core::registration::icp(index, views[v], truths[v], config);
    trans += posetriage::core::metrics::translation_error(r.T_scene_model, truths[v]) / 6.0;
    adds += posetriage::core::metrics::adds_error(c.dense.points, r.T_scene_model, truths[v]) / 6.0;
  }
  state.counters["trans_mm"] = trans * 1e3;
  state.counters["adds_mm"] = adds * 1e3;
}

std::vector<Case> make_cases(const std::string& ycb_dir) {
  std::vector<Case> cases;
  cases.push_back(
      make_case("box_cracker", posetriage::core::geometry::make_box({0.060, 0.158, 0.210})));
  if (!std::filesystem::is_directory(ycb_dir)) {
    std::fprintf(stderr, "icp_bench: %s not found; YCB mesh cases skipped\n", ycb_dir.c_str());
    return cases;
  }
  for (const char* object : {"003_cracker_box", "005_tomato_soup_can"}) {
    const std::string path = ycb_dir + "/" + object + "/visual.obj";
    cases.push_back(make_case(std::string("ycb_") + object, posetriage::core::io::load_mesh(path)));
  }
  return cases;
}

// Every YCB mesh of the folder, for the single-view bias measurement.
std::vector<Case> make_bias_cases(const std::string& ycb_dir) {
  std::vector<Case> cases;
  if (!std::filesystem::is_directory(ycb_dir)) return cases;
  for (const char* object : {"002_master_chef_can", "003_cracker_box", "005_tomato_soup_can",
                             "009_gelatin_box", "010_potted_meat_can", "061_foam_brick"}) {
    Case c;
    c.name = object;
    c.mesh = posetriage::core::io::load_mesh(ycb_dir + "/" + object + "/visual.obj");
    c.model = posetriage::core::geometry::sample_surface(c.mesh, kPoints, 1);
    c.dense = posetriage::core::geometry::sample_surface(c.mesh, 20000, 9);
    cases.push_back(std::move(c));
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
    benchmark::RegisterBenchmark(
        ("posetriage_scene_to_model/" + c.name).c_str(), bm_posetriage, c,
        posetriage::core::registration::CorrespondenceDirection::scene_to_model)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        ("posetriage_model_to_scene/" + c.name).c_str(), bm_posetriage, c,
        posetriage::core::registration::CorrespondenceDirection::model_to_scene)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("pcl/" + c.name).c_str(), bm_pcl, c)
        ->Unit(benchmark::kMillisecond);
  }
  static const std::vector<Case> bias_cases = make_bias_cases(ycb_dir);
  for (const Case& c : bias_cases) {
    for (auto direction :
         {posetriage::core::registration::CorrespondenceDirection::scene_to_model,
          posetriage::core::registration::CorrespondenceDirection::model_to_scene}) {
      benchmark::RegisterBenchmark(
          ("single_view_bias_" + std::string(posetriage::core::registration::to_string(direction)) +
           "/" + c.name)
              .c_str(),
          bm_single_view_bias, c, direction)
          ->Unit(benchmark::kMillisecond);
    }
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
