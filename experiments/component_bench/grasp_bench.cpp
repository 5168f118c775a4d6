// Ground-truth grasp success per catalog object: scenes of each object (the config's scene
// generator, seeds 0..N-1), the arm and hand of the config's robot section, and for mesh objects
// the grasp set validated in physics (robot/mujoco/grasp_validation.hpp). Each scene is grasped
// twice on a fresh arm: planned from the true pose, and planned from the true pose moved by the
// validation's robustness offset (4 mm on the table plane, in direction k / N of a turn for scene
// k, and 2 degrees about the horizontal axis across it). The grasp layer's own failure rate, the
// floor under every pose estimate's label:
//   build/posetriage_grasp_bench configs/run.yaml [scenes per object] [object ...]
//       [--cache DIR] [--why]
// Prints one Markdown row per object: the set's size (validated / sampled), the time to compute
// it, the median time to plan from the set (plan_grasps at the true pose, all candidates ranked),
// and for each pose the successes and the other outcomes with their counts.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "robot/grasp.hpp"
#include "robot/mujoco/grasp_validation.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "scenes/collision_parts.hpp"
#include "sim/scene_generator.hpp"

namespace {

using namespace posetriage;

// Successes and the other outcomes of one pose's trials.
struct Tally {
  int successes = 0;
  std::map<std::string, int> others;

  void add(const robot::GraspResult& r, bool why) {
    if (r.outcome == robot::GraspOutcome::success) {
      ++successes;
    } else {
      ++others[robot::to_string(r.outcome)];
      if (why) {
        std::cerr << "  " << robot::to_string(r.outcome) << ": " << r.message << " (width "
                  << r.width << " m, grasp width " << r.grasp.width << " m, lift " << r.lift
                  << " m, tcp in object " << r.grasp.T_object_tcp.translation().transpose()
                  << ", approach " << r.grasp.T_object_tcp.linear().col(2).transpose() << ")\n";
      }
    }
  }
  std::string outcomes() const {
    std::string text;
    for (const auto& [reason, n] : others)
      text += (text.empty() ? "" : ", ") + reason + " " + std::to_string(n);
    return text.empty() ? "—" : text;
  }
};

int run(const std::vector<std::string>& args) {
  std::vector<std::string> positional;
  robot::mujoco::GraspValidationConfig validation;
  bool why = false;  // every failure's reason on stderr
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--why") {
      why = true;
    } else if (args[i] == "--cache") {
      if (i + 1 >= args.size()) throw core::InputError("--cache", "needs a folder");
      validation.cache_dir = args[++i];
    } else {
      positional.push_back(args[i]);
    }
  }
  const experiments::config::SceneConfig config =
      experiments::config::load_scene_config(positional.at(0));
  int scenes = 20;
  if (positional.size() > 1) {
    const std::string& text = positional[1];
    std::size_t used = 0;
    try {
      scenes = std::stoi(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || scenes < 1)
      throw core::InputError("scenes per object",
                             "must be a whole number of at least 1, got '" + text + "'");
  }
  const scenes::ObjectCatalog catalog = experiments::config::load_catalog(config.render);
  std::vector<std::string> names(positional.begin() + std::min<std::size_t>(2, positional.size()),
                                 positional.end());
  if (names.empty()) {
    for (const scenes::ObjectSpec& o : catalog.objects) {
      // Mesh entries whose files are missing stay listed in the catalog; they are skipped here.
      if (o.shape != scenes::ShapeKind::mesh || std::filesystem::exists(o.visual_mesh))
        names.push_back(o.name);
    }
  }
  for (const std::string& name : names) catalog.find(name);  // every name known before any output
  const robot::GraspConfig grasping = experiments::config::grasp_config(config.robot);
  const robot::mujoco::SimRobotConfig robot_config =
      experiments::config::sim_robot_config(config.robot);
  std::cout
      << "hand opening " << grasping.max_opening << " m, " << scenes
      << " scenes per object, offset " << 1000.0 * validation.offset_translation << " mm + "
      << validation.offset_rotation * 180.0 / M_PI << " deg\n\n"
      << "| object | grasps (validated / sampled) | s to compute | ms to plan | true pose | "
         "outcomes | offset pose | outcomes |\n| --- | --- | --- | --- | --- | --- | --- | --- "
         "|\n";
  int all_true = 0, all_offset = 0, total = 0;
  for (const std::string& name : names) {
    const scenes::ObjectSpec& object = catalog.find(name);
    std::string set_size = "analytic", seconds = "—";
    if (object.shape == scenes::ShapeKind::mesh) {
      const robot::mujoco::GraspSet set =
          robot::mujoco::validated_grasps(object, grasping, robot_config, validation);
      set_size = std::to_string(set.grasps.size()) + " / " + std::to_string(set.candidates);
      seconds = set.loaded ? "cached" : std::to_string(set.seconds).substr(0, 5);
      if (why) {
        std::cerr << name << ": " << set.executed << " trials:";
        for (const auto& [outcome, n] : set.outcomes) std::cerr << " " << outcome << " " << n;
        std::cerr << "\n";
      }
      // The validated grasps first, then those no trial executed.
      robot::use_grasps(object, grasping.max_opening - 0.01, robot::mujoco::planner_grasps(set));
    }
    Tally true_pose, offset_pose;
    std::vector<double> plan_ms;
    robot::mujoco::GraspValidationConfig spread = validation;
    spread.offset_trials = scenes;
    for (int seed = 0; seed < scenes; ++seed) {
      sim::SceneGeneratorConfig scene = config.render.sample.scene;
      scene.target = name;
      const scenes::SceneSpec spec =
          sim::generate_scene(catalog, scene, 23, static_cast<std::uint64_t>(seed));
      {
        robot::mujoco::SimRobot robot(spec, robot_config);
        const auto start = std::chrono::steady_clock::now();
        robot::plan_grasps(object, robot.world().T_world_object(1),
                           robot.state().T_world_base.translation(), grasping);
        plan_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
        true_pose.add(robot::mujoco::execute_grasp(robot, object, 1,
                                                   robot.world().T_world_object(1), grasping),
                      why);
      }
      robot::mujoco::SimRobot robot(spec, robot_config);
      const Eigen::Isometry3d T_true = robot.world().T_world_object(1);
      const Eigen::Vector3d centre =
          object.shape == scenes::ShapeKind::mesh
              ? Eigen::Vector3d(T_true * scenes::collision_geometry(object).mass.centre)
              : T_true.translation();
      const Eigen::Isometry3d T_estimate =
          robot::mujoco::validation_offset(spread, seed, centre) * T_true;
      offset_pose.add(robot::mujoco::execute_grasp(robot, object, 1, T_estimate, grasping), why);
    }
    std::sort(plan_ms.begin(), plan_ms.end());
    char plan[32];
    std::snprintf(plan, sizeof plan, "%.2f", plan_ms[plan_ms.size() / 2]);
    std::cout << "| " << name << " | " << set_size << " | " << seconds << " | " << plan << " | "
              << true_pose.successes << " / " << scenes << " | " << true_pose.outcomes() << " | "
              << offset_pose.successes << " / " << scenes << " | " << offset_pose.outcomes() << " |"
              << std::endl;
    all_true += true_pose.successes;
    all_offset += offset_pose.successes;
    total += scenes;
  }
  std::cout << "\nall: true pose " << all_true << " / " << total << ", offset pose " << all_offset
            << " / " << total << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: posetriage_grasp_bench CONFIG [scenes per object] [object ...] "
                 "[--cache DIR] [--why]\n";
    return 2;
  }
  try {
    return run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::cerr << "posetriage_grasp_bench: " << e.what() << "\n";
    return 2;
  }
}
