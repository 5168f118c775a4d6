// posetriage run: one pick — capture, estimate (plain ICP), grasp — with its trace.

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/alignment.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/dataset/dataset_config.hpp"
#include "experiments/io/json_pose.hpp"
#include "experiments/revision.hpp"
#include "robot/grasp.hpp"
#include "robot/sim/sim_robot.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments {

namespace {

struct RunOptions {
  std::string config;
  std::string backend = "sim";
  std::string error_case = "none";
  std::string object;
  std::uint64_t seed = 1;
  bool json = false;
  bool dry_run = false;
};

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

int run_pick(const RunOptions& o) {
  if (o.backend == "remote") {
    throw core::InputError("--backend", "remote is not available in this build yet (the robot server and its "
                                        "protocol are the next step); use --backend sim");
  }
  if (o.backend != "sim") throw core::InputError("--backend", "must be sim or remote, got '" + o.backend + "'");
  const sim::ErrorCase error_case = parse_case_option(o.error_case);
  DatasetConfig config = o.config.empty() ? DatasetConfig{} : load_dataset_config(o.config);
  if (!o.object.empty()) config.render.sample.scene.target = o.object;
  const scenes::ObjectCatalog catalog = load_catalog(config.render);
  const scenes::ObjectSpec& target = catalog.find(config.render.sample.scene.target);
  nlohmann::json trace = {{"revision", kGitRevision}, {"backend", o.backend}, {"object", target.name},
                          {"case", o.error_case}, {"seed", o.seed}, {"dry_run", o.dry_run}};

  // Capture: the scene camera's depth through the configured sensor model, the target's
  // workspace crop, and the initial hypothesis of the error case.
  auto start = std::chrono::steady_clock::now();
  const sim::Sample s = sim::make_sample(catalog, config.render.sample, error_case, o.seed, 0);
  trace["capture"] = {{"ms", ms_since(start)}, {"scene_points", s.scene.size()}, {"crop_points", s.target.size()},
                      {"visible_fraction", s.visible_fraction}};

  // Estimate: plain point-to-point ICP from the hypothesis.
  start = std::chrono::steady_clock::now();
  const core::TriangleMesh mesh = scenes::surface_mesh(target);
  const std::vector<Eigen::Vector3d> model =
      core::sample_surface(mesh, static_cast<std::size_t>(config.registration.model.points), config.registration.model.seed).points;
  const core::ModelIndex index(model, config.registration.index);
  const core::IcpResult icp = core::icp(index, s.target, s.T_cam_object_init, config.registration.icp);
  const core::AlignmentMetrics a = core::alignment_metrics(model, s.target.points, icp.T_scene_model, config.registration.metrics);
  trace["estimate"] = {{"ms", ms_since(start)},
                       {"status", std::string(core::to_string(icp.status))},
                       {"iterations", icp.iterations},
                       {"T_cam_object", matrix_json(icp.T_scene_model)},
                       {"fitness_1", a.fitness_1}, {"fitness_2", a.fitness_2}, {"rmse_inlier", a.rmse_inlier},
                       {"adds", core::adds_error(model, icp.T_scene_model, s.T_cam_object)}};

  // Grasp: the arm beside the table, the objects at their settled poses.
  start = std::chrono::steady_clock::now();
  robot::SimRobot arm(robot::settled_scene(s), robot::SimRobotConfig{}, 0.2);
  const Eigen::Isometry3d T_world_estimate = s.T_world_cam * icp.T_scene_model;
  nlohmann::json grasp;
  if (o.dry_run) {
    // Plan only: the grasps the estimate offers and whether the arm reaches the first one.
    const std::vector<robot::Grasp> grasps = robot::object_grasps(target);
    grasp = {{"success", false}, {"reason", "dry run: nothing moved"}, {"candidates", grasps.size()}};
    if (!grasps.empty()) {
      const Eigen::Isometry3d T = T_world_estimate * grasps.front().T_object_tcp;
      const robot::IkResult ik = robot::solve_ik(arm.kinematics(), arm.T_world_base().inverse() * T, arm.state().q);
      grasp["first_reachable"] = ik.status == robot::IkStatus::reached;
      grasp["T_world_tcp"] = matrix_json(T);
    }
  } else {
    const robot::GraspResult g = robot::execute_grasp(arm, target, 1, T_world_estimate);
    grasp = {{"success", g.outcome == robot::GraspOutcome::success},
             {"reason", g.outcome == robot::GraspOutcome::success ? "" : robot::to_string(g.outcome) + ": " + g.message},
             {"lift", g.lift}, {"width", g.width}};
  }
  grasp["ms"] = ms_since(start);
  trace["grasp"] = grasp;

  if (o.json) {
    std::cout << trace.dump() << "\n";
  } else {
    std::cout << "posetriage run (revision " << kGitRevision << "): " << target.name << ", case " << o.error_case
              << ", seed " << o.seed << ", backend " << o.backend << (o.dry_run ? ", dry run" : "") << "\n"
              << "  capture : " << s.target.size() << " crop points of " << s.scene.size() << ", visible "
              << s.visible_fraction << "\n"
              << "  estimate: ICP " << core::to_string(icp.status) << " after " << icp.iterations
              << " iterations, F@1cm " << a.fitness_1 << ", RMSE_inlier " << 1e3 * a.rmse_inlier << " mm, ADD-S "
              << 1e3 * trace["estimate"]["adds"].get<double>() << " mm (against the truth)\n"
              << "  grasp   : " << (grasp["success"].get<bool>() ? "success" : "failed: " + grasp["reason"].get<std::string>())
              << "\n";
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<RunOptions>();
  app.add_option("--config", o->config, "config with the render and register sections (configs/run.yaml)");
  app.add_option("--backend", o->backend, "sim (remote comes with the robot server)");
  app.add_option("--case", o->error_case, "error case of the simulated scene: none, noise, bad_init or occlusion");
  app.add_option("--object", o->object, "catalog name of the target (default: the config's scene.target)");
  app.add_option("--seed", o->seed, "scene seed");
  app.add_flag("--json", o->json, "print the trace as one JSON object");
  app.add_flag("--dry-run", o->dry_run, "plan and print without moving");
  app.callback([&run, o] { run = [o] { return run_pick(*o); }; });
}

}  // namespace posetriage::experiments
