#include "experiments/loop/robot_setup.hpp"

#include <mutex>
#include <set>

#include "core/error.hpp"
#include "robot/mujoco/grasp_validation.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/remote/remote_robot.hpp"

namespace posetriage::experiments::loop {

void use_validated_grasps(const scenes::ObjectSpec& object, const config::RobotSettings& settings) {
  if (!settings.validate_grasps || object.shape != scenes::ShapeKind::mesh ||
      !object.grasps.empty())
    return;
  static std::mutex mutex;
  static std::set<std::string> done;
  const robot::GraspConfig grasping = config::grasp_config(settings);
  const std::string key = object.name + "|" + std::to_string(grasping.max_opening) + "|" +
                          settings.grasp_cache_dir + "|" + settings.arm.mjcf;
  const std::lock_guard<std::mutex> lock(mutex);
  if (done.count(key) != 0) return;
  const robot::mujoco::GraspSet set =
      robot::mujoco::validated_grasps(object, grasping, config::sim_robot_config(settings),
                                      config::grasp_validation_config(settings));
  robot::use_grasps(object, grasping.max_opening - 0.01, robot::mujoco::planner_grasps(set));
  done.insert(key);
}

std::unique_ptr<robot::Robot> make_robot(const std::string& backend,
                                         const config::SceneConfig& config,
                                         const scenes::ObjectCatalog& catalog) {
  if (backend == "sim") {
    return std::make_unique<robot::mujoco::SimBackend>(catalog, config.render.sample,
                                                       config::sim_robot_config(config.robot));
  }
  if (backend == "remote") return std::make_unique<robot::RemoteRobot>(config.robot.remote);
  throw core::InputError("--backend", "must be sim or remote, got '" + backend + "'");
}

core::geometry::CropRegion task_region(const robot::SceneInfo& info) {
  core::geometry::CropRegion region;
  region.centre = info.region_centre;
  region.radius = info.region_radius;
  region.z_min = info.region_z_min;
  region.z_max = info.region_z_max;
  return region;
}

robot::SceneInfo pick_task(robot::Robot& robot, const robot::SceneRequest& request,
                           const config::RobotSettings& settings) {
  try {
    return robot.prepare(request);
  } catch (const robot::UnsupportedError& e) {
    if (!settings.task) {
      throw core::InputError(
          "robot.task",
          std::string("the backend cannot build scenes (") + e.what() +
              "): give the pick's object, region and hypothesis in the config's robot.task");
    }
    robot::SceneInfo task = *settings.task;
    if (!request.object.empty()) task.object = request.object;
    return task;
  }
}

}  // namespace posetriage::experiments::loop
