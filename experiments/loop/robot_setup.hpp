#pragma once

// The robot of a run and the task of one pick: which backend `--backend` names, what scene it
// builds (or, for a real robot, the config's task) and where the target stands.

#include <memory>
#include <string>

#include "core/geometry/region_crop.hpp"
#include "experiments/config/scene_config.hpp"
#include "robot/interfaces.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::experiments {

/// The robot behind `--backend`: "sim" (MuJoCo in this process, scenes from the config's render
/// sections) or "remote" (a robot server at config.robot.remote.endpoint). Anything else throws
/// core::InputError("--backend", ...).
std::unique_ptr<robot::Robot> make_robot(const std::string& backend, const SceneConfig& config,
                                         const scenes::ObjectCatalog& catalog);

/// The task of one pick: the scene `request` asks the backend to build (simulation), or, where the
/// backend cannot build scenes (a real robot), the config's robot.task (its object replaced by
/// request.object when that is given). Throws core::InputError("robot.task", ...) when neither is
/// possible.
robot::SceneInfo pick_task(robot::Robot& robot, const robot::SceneRequest& request,
                           const RobotSettings& settings);

/// The workspace crop of the task a backend set: the cylinder over the target's footprint.
core::CropRegion task_region(const robot::SceneInfo& info);

}  // namespace posetriage::experiments
