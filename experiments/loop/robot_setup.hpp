#pragma once

// The robot of a run and the task of one pick: which backend `--backend` names, what scene it
// builds (or, for a real robot, the config's task) and where the target stands.

#include <memory>
#include <string>

#include "core/geometry/region_crop.hpp"
#include "experiments/config/scene_config.hpp"
#include "robot/interfaces.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::experiments::loop {

/// The robot behind `--backend`: "sim" (MuJoCo in this process, scenes from the config's render
/// sections) or "remote" (a robot server at config.robot.remote.endpoint). Anything else throws
/// core::InputError("--backend", ...).
std::unique_ptr<robot::Robot> make_robot(const std::string& backend,
                                         const config::SceneConfig& config,
                                         const scenes::ObjectCatalog& catalog);

/// The task of one pick: the scene `request` asks the backend to build (simulation), or, where the
/// backend cannot build scenes (a real robot), the config's robot.task (its object replaced by
/// request.object when that is given). Throws core::InputError("robot.task", ...) when neither is
/// possible.
robot::SceneInfo pick_task(robot::Robot& robot, const robot::SceneRequest& request,
                           const config::RobotSettings& settings);

/// Makes the grasp planner use `object`'s physics-validated grasps for this robot's hand
/// (robot.grasps; robot/mujoco/grasp_validation): the validated ones first, then the sampled ones
/// no trial executed, without those that failed. A mesh object only, once per process per object
/// and hand, and not for an object with a grasp file (its file decides) or with
/// robot.grasps.validate off. Thread-safe; throws core::InputError as validated_grasps does.
void use_validated_grasps(const scenes::ObjectSpec& object, const config::RobotSettings& settings);

/// The workspace crop of the task a backend set: the cylinder over the target's footprint.
core::geometry::CropRegion task_region(const robot::SceneInfo& info);

}  // namespace posetriage::experiments::loop
