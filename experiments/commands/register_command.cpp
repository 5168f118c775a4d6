// posetriage register: point-to-point ICP of a model (mesh or cloud) to one scene cloud.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/model_io.hpp"
#include "core/metrics/alignment.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/parallel.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"
#include "core/timing.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/pose_file.hpp"
#include "experiments/config/register_config.hpp"
#include "experiments/io/json_pose.hpp"
#include "experiments/revision.hpp"

namespace posetriage::experiments::commands {

namespace {

struct RegisterOptions {
  std::string model;
  std::string scene;
  std::string init;
  std::string config;
  bool json = false;
  bool example = false;
};

// One registration problem: the model cloud, the scene, the start and (for examples) the truth.
struct Problem {
  std::string model_label;
  std::string scene_label;
  core::geometry::PointCloud model;
  core::geometry::PointCloud scene;
  Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> T_truth;
};

// The built-in example: a YCB cracker box (0.060 x 0.158 x 0.210 m) sampled twice with different
// seeds, the second copy moved by a known offset (2 cm, 10 degrees) and given 1 mm noise.
Problem example_problem(const config::RegisterConfig& config) {
  const core::geometry::TriangleMesh box = core::geometry::make_box({0.060, 0.158, 0.210});
  Problem p;
  p.model_label = "built-in cracker box 0.060 x 0.158 x 0.210 m";
  p.scene_label = "the same box resampled, moved 2 cm / 10 deg, 1 mm noise";
  p.model = core::geometry::sample_surface(box, config.model.points, config.model.seed);
  const Eigen::Isometry3d T_truth = core::geometry::pose_from_axis_angle(
      {1.0, 2.0, 3.0}, 10.0 * M_PI / 180.0, Eigen::Vector3d(0.012, -0.010, 0.012));
  const core::geometry::PointCloud resampled =
      core::geometry::sample_surface(box, 2048, config.model.seed + 1);
  std::mt19937_64 rng(config.model.seed + 2);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (const auto& q : resampled.points) {
    p.scene.points.push_back(T_truth * q + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  p.T_truth = T_truth;
  return p;
}

Problem file_problem(const RegisterOptions& options, const config::RegisterConfig& config) {
  Problem p;
  p.model_label = options.model;
  p.scene_label = options.scene;
  p.model = core::io::load_model_points(options.model, config.model.points, config.model.seed);
  p.scene = core::io::read_point_cloud(options.scene);
  // The scene must keep at least 3 finite points; NaN / Inf ones are dropped by ICP and counted.
  std::size_t finite = 0;
  for (const auto& q : p.scene.points) finite += q.allFinite();
  if (p.scene.empty()) throw core::InputError(options.scene, "point cloud is empty");
  if (finite == 0) {
    throw core::InputError(options.scene,
                           "all " + std::to_string(p.scene.size()) + " points are NaN or infinite");
  }
  if (finite < 3) {
    throw core::InputError(options.scene, "point cloud has " + std::to_string(finite) +
                                              " finite points; at least 3 are needed");
  }
  if (!options.init.empty()) p.T_init = config::load_pose_file(options.init);
  return p;
}

using core::ms_since;

int run_register(const RegisterOptions& options) {
  const config::RegisterConfig config = options.config.empty()
                                            ? config::RegisterConfig{}
                                            : config::load_register_config(options.config);
  const Problem problem = options.example ? example_problem(config) : file_problem(options, config);

  if (!options.json) {
    std::cout << "posetriage register (revision " << kGitRevision << ")\n"
              << "model: " << problem.model_label << " (" << problem.model.size() << " points)\n"
              << "scene: " << problem.scene_label << " (" << problem.scene.size() << " points)\n"
              << "effective config"
              << (options.config.empty() ? " (built-in defaults)" : " (" + options.config + ")")
              << ":\n"
              << config::to_yaml(config);
  }

  // Per-model work (cacheable across frames), then the per-frame registration and its metrics.
  // The helper thread of ICP's parallel passes starts while the model index is built.
  core::parallel_wake();
  const auto prepare_start = std::chrono::steady_clock::now();
  const core::registration::ModelIndex index(problem.model.points, config.index);
  const double prepare_ms = ms_since(prepare_start);
  const core::registration::IcpResult result =
      core::registration::icp(index, problem.scene, problem.T_init, config.icp);
  const auto metrics_start = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3d> finite_scene;
  for (const auto& q : problem.scene.points) {
    if (q.allFinite()) finite_scene.push_back(q);
  }
  const core::metrics::AlignmentMetrics metrics = core::metrics::alignment_metrics(
      index.tree(), finite_scene, result.T_scene_model, config.metrics);
  const double metrics_ms = ms_since(metrics_start);

  if (options.json) {
    nlohmann::json out = {
        {"T_scene_model", io::matrix_json(result.T_scene_model)},
        {"converged", result.converged},
        {"status", std::string(core::registration::to_string(result.status))},
        {"iterations", result.iterations},
        {"inliers", result.inliers},
        {"rmse", result.rmse},
        {"scene_points", result.scene_points},
        {"dropped_points", result.dropped_points},
        {"fitness_1cm", metrics.fitness_1},
        {"fitness_2cm", metrics.fitness_2},
        {"rmse_inlier", metrics.rmse_inlier},
        {"d_model_scene", metrics.d_model_scene},
        {"d_scene_model", metrics.d_scene_model},
        {"chamfer", metrics.chamfer},
        {"prepare_ms", prepare_ms},
        {"icp_ms", result.time_ms},
        {"metrics_ms", metrics_ms},
        {"revision", kGitRevision},
        {"config", config::to_yaml(config)},
    };
    if (problem.T_truth) {
      out["T_truth"] = io::matrix_json(*problem.T_truth);
      out["add"] =
          core::metrics::add_error(problem.model.points, result.T_scene_model, *problem.T_truth);
    }
    std::cout << out.dump() << "\n";
    return 0;
  }

  const Eigen::Matrix4d& M = result.T_scene_model.matrix();
  std::printf(
      "\nstatus: %s after %d iterations (%zu of %zu scene points used, %zu NaN/Inf dropped)\n",
      std::string(core::registration::to_string(result.status)).c_str(), result.iterations,
      result.scene_points, problem.scene.size(), result.dropped_points);
  std::printf("T_scene_model:\n");
  for (int r = 0; r < 4; ++r) {
    std::printf("  [% .6f % .6f % .6f % .6f]\n", M(r, 0), M(r, 1), M(r, 2), M(r, 3));
  }
  std::printf(
      "fitness@1cm %.3f  fitness@2cm %.3f  rmse_inlier %.2f mm  D(M->S) %.2f mm  "
      "D(S->M) %.2f mm\n",
      metrics.fitness_1, metrics.fitness_2, metrics.rmse_inlier * 1e3, metrics.d_model_scene * 1e3,
      metrics.d_scene_model * 1e3);
  std::printf("time: prepare %.2f ms (per model), icp %.3f ms, metrics %.2f ms\n", prepare_ms,
              result.time_ms, metrics_ms);
  if (problem.T_truth) {
    const Eigen::Isometry3d& T = *problem.T_truth;
    std::printf("error vs known offset: rotation %.3f deg, translation %.3f mm, ADD %.3f mm\n",
                core::metrics::rotation_error(result.T_scene_model, T) * 180.0 / M_PI,
                core::metrics::translation_error(result.T_scene_model, T) * 1e3,
                core::metrics::add_error(problem.model.points, result.T_scene_model, T) * 1e3);
  }
  return 0;
}

}  // namespace

void add_register_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<RegisterOptions>();
  app.add_option("--model", options->model,
                 "object model: a mesh (OBJ/PLY/STL, surface-sampled) or a point cloud (PLY/PCD)");
  app.add_option("--scene", options->scene, "scene point cloud (PLY/PCD)");
  app.add_option("--init", options->init,
                 "initial T_scene_model (YAML: matrix, or translation + rotation_xyzw); "
                 "default identity");
  app.add_option("--config", options->config, "register config (YAML), e.g. configs/icp.yaml");
  app.add_flag("--json", options->json, "print one JSON object instead of text");
  auto* example = app.add_flag("--example", options->example,
                               "run on the built-in example (a box sampled twice with a known "
                               "offset) instead of files");
  app.get_option("--model")->excludes(example);
  app.get_option("--scene")->excludes(example);
  app.get_option("--init")->excludes(example);
  app.callback([&run, options] {
    if (!options->example && (options->model.empty() || options->scene.empty())) {
      throw CLI::RequiredError("register needs --model and --scene (or --example)");
    }
    run = [options] { return run_register(*options); };
  });
}

}  // namespace posetriage::experiments::commands
