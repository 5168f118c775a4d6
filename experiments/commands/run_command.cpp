// posetriage run: one pick — capture, estimate (the triage loop or another method), grasp — with
// its trace.

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/timing.hpp"
#include "experiments/benchmark/benchmark.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/io/json_pose.hpp"
#include "experiments/loop/methods.hpp"
#include "experiments/loop/object_models.hpp"
#include "experiments/loop/pick.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "experiments/revision.hpp"
#include "robot/grasp.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "sim/error_case.hpp"

namespace posetriage::experiments::commands {

namespace {

struct RunOptions {
  std::string config;
  std::string backend = "sim";
  std::string error_case = "none";
  std::string object;
  std::uint64_t seed = 1;
  std::string endpoint;
  bool json = false;
  bool dry_run = false;
  std::string method = "posetriage";
  std::string loop_config = "configs/benchmark.yaml";
};

using core::ms_since;

int run_pick(const RunOptions& o) {
  const sim::ErrorCase error_case = config::parse_case_option(o.error_case);
  std::optional<config::Method> parsed = config::method_from_string(o.method);
  if (!parsed)
    throw core::InputError("--method",
                           "'" + o.method + "' is not a method (" + config::method_names() + ")");
  const config::Method method = *parsed;
  config::SceneConfig config =
      o.config.empty() ? config::SceneConfig{} : config::load_scene_config(o.config);
  const config::BenchmarkConfig loop_config = config::load_benchmark_config(o.loop_config);
  loop::LoopMethods methods(loop_config, {method}, config);
  if (!o.endpoint.empty()) config.robot.remote.endpoint = o.endpoint;
  const scenes::ObjectCatalog catalog = config::load_catalog(config.render);
  if (!o.object.empty())
    catalog.find(o.object);  // an unknown name fails here, before anything starts
  const std::unique_ptr<robot::Robot> robot = loop::make_robot(o.backend, config, catalog);
  nlohmann::json trace = {{"revision", kGitRevision},
                          {"backend", o.backend},
                          {"case", sim::to_string(error_case)},
                          {"seed", o.seed},
                          {"dry_run", o.dry_run}};

  auto start = std::chrono::steady_clock::now();
  // The scene (simulation: rendered for the case and seed; a real robot: the config's robot.task).
  const robot::SceneRequest request{o.object, sim::to_string(error_case), o.seed};
  const robot::SceneInfo info = loop::pick_task(*robot, request, config.robot);
  const scenes::ObjectSpec& target = catalog.find(info.object);
  trace["object"] = target.name;
  trace["prepare"] = {{"ms", ms_since(start)}};

  // Capture: the scene camera's depth, cut to the target's region and made the target cloud.
  start = std::chrono::steady_clock::now();
  loop::ObjectModels models(catalog, config.registration);
  loop::Pick pick(*robot, request, info, models.get(target.name), config);
  const core::pipeline::Observation& obs = pick.observation();
  const std::vector<Eigen::Vector3d>& model = pick.model().points;
  const std::size_t crop_points = pick.crop_points();
  trace["capture"] = {{"ms", ms_since(start)},
                      {"scene_points", obs.full_scene.size()},
                      {"crop_points", crop_points},
                      {"target_points", obs.scene.size()}};

  // Estimate: the method (the triage loop by default) from the scene's initial hypothesis.
  if (method == config::Method::oracle && !info.has_truth) {
    throw core::InputError("--method",
                           "oracle needs the scene's error case, which only a simulation knows");
  }
  start = std::chrono::steady_clock::now();
  const core::pipeline::TriageResult r = pick.estimate(methods, method, error_case);
  trace["estimate"] = benchmark::trace_json(r);
  trace["estimate"]["method"] = o.method;
  trace["estimate"]["wall_ms"] = ms_since(start);
  const Eigen::Isometry3d T_cam_world = obs.T_world_scene.inverse();
  if (info.has_truth) {
    trace["estimate"]["adds"] =
        core::metrics::adds_error(model, r.T_scene_model, T_cam_world * info.T_world_object_truth);
    trace["estimate"]["adds_icp"] =
        core::metrics::adds_error(model, r.T_icp, T_cam_world * info.T_world_object_truth);
  }
  // Next-best-view may have moved the wrist camera: a simulation grasps from the scene as
  // prepared (a real arm simply starts from where the camera ended).
  pick.restore();

  // Grasp with the estimate.
  start = std::chrono::steady_clock::now();
  const Eigen::Isometry3d T_world_estimate = obs.T_world_scene * r.T_scene_model;
  nlohmann::json grasp;
  if (r.decision == core::pipeline::Decision::give_up) {
    grasp = {{"success", false}, {"reason", "gave up: " + r.reason}};
  } else if (o.dry_run) {
    // Plan only: the grasps the estimate offers, in the order execute_grasp tries them, and the
    // first whose pre-grasp the arm itself (its own kinematics, here or behind the server) would
    // reach on a straight line from where it is.
    loop::use_validated_grasps(target, config.robot);
    const robot::PickPlan pick_plan =
        robot::plan_pick(*robot, target, T_world_estimate, config::grasp_config(config.robot));
    const robot::GraspPlan& plan = pick_plan.plan;
    grasp = {{"success", false},
             {"reason", "dry run: nothing moved"},
             {"candidates", plan.candidates.size()}};
    if (plan.candidates.empty()) {
      grasp["reason"] = "dry run: " + robot::to_string(plan.outcome) + ": " + plan.message;
    } else if (!pick_plan.chosen) {
      grasp["reason"] = "dry run: no pre-grasp is reachable (first: " + pick_plan.refusal + ")";
    } else {
      const robot::GraspCandidate& c = plan.candidates[*pick_plan.chosen];
      grasp["chosen"] = *pick_plan.chosen;
      grasp["T_world_tcp"] = io::matrix_json(c.T_world_tcp);
      grasp["T_world_pre_grasp"] = io::matrix_json(c.T_world_pre);
    }
  } else {
    const robot::GraspResult g = pick.grasp(T_world_estimate);
    grasp = {{"success", g.outcome == robot::GraspOutcome::success},
             {"reason", g.outcome == robot::GraspOutcome::success
                            ? ""
                            : robot::to_string(g.outcome) + ": " + g.message},
             {"outcome", static_cast<int>(g.outcome)},
             {"lift", g.lift},
             {"width", g.width},
             {"recentred", g.recentred}};
  }
  grasp["ms"] = ms_since(start);
  trace["grasp"] = grasp;

  if (o.json) {
    std::cout << trace.dump() << "\n";
  } else {
    std::cout << "posetriage run (revision " << kGitRevision << "): " << target.name << ", case "
              << o.error_case << ", seed " << o.seed << ", backend " << o.backend << ", method "
              << o.method << (o.dry_run ? ", dry run" : "") << "\n  capture : " << obs.scene.size()
              << " target points of " << crop_points << " in the crop, " << obs.full_scene.size()
              << " in the image\n";
    for (const core::pipeline::StageRecord& stage : r.trace) {
      char line[160];
      std::snprintf(line, sizeof(line), "  [%d] %-9s %-15s %8.2f ms  ", stage.round,
                    std::string(core::pipeline::to_string(stage.stage)).c_str(),
                    stage.decision.c_str(), stage.ms);
      std::cout << line << stage.detail << "\n";
    }
    std::cout << "  estimate: " << r.reason;
    if (info.has_truth)
      std::cout << "; ADD-S " << 1e3 * trace["estimate"]["adds"].get<double>()
                << " mm (against the truth)";
    std::cout << ", " << r.ms.total << " ms\n  grasp   : "
              << (grasp["success"].get<bool>() ? "success"
                                               : "failed: " + grasp["reason"].get<std::string>())
              << "\n";
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<RunOptions>();
  app.add_option("--config", o->config,
                 "config with the render and register sections (configs/run.yaml)");
  app.add_option("--backend", o->backend,
                 "sim (MuJoCo in this process) or remote (a robot server)");
  app.add_option("--endpoint", o->endpoint,
                 "remote: the robot server, e.g. tcp://HOST:5555 (default: robot.remote.endpoint)");
  app.add_option("--case", o->error_case,
                 "error case of the simulated scene: none, noise, bad_init or occlusion");
  app.add_option("--object", o->object,
                 "catalog name of the target (default: the config's scene.target)");
  app.add_option("--seed", o->seed, "scene seed")->check(whole_number(0));
  app.add_option(
      "--method", o->method,
      "posetriage (the triage loop), hypothesis (no estimation), icp, global_registration, oracle "
      "or always_mitigate");
  app.add_option("--loop-config", o->loop_config,
                 "models, mitigations and loop settings (a benchmark config)");
  app.add_flag("--json", o->json, "print the trace as one JSON object");
  app.add_flag("--dry-run", o->dry_run, "plan and print without moving");
  app.callback([&run, o] { run = [o] { return run_pick(*o); }; });
}

}  // namespace posetriage::experiments::commands
