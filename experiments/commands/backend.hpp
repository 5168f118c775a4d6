#pragma once

#include <memory>
#include <string>

#include "experiments/dataset/dataset_config.hpp"
#include "robot/interfaces.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments {

/// The robot behind `--backend`: "sim" (MuJoCo in this process, scenes from the config's render
/// sections) or "remote" (a robot server at config.robot.remote.endpoint). Anything else throws
/// core::InputError("--backend", ...).
std::unique_ptr<robot::Robot> make_robot(const std::string& backend, const DatasetConfig& config,
                                         const scenes::ObjectCatalog& catalog);

/// The task of one pick: the scene `request` asks the backend to build (simulation), or, where the
/// backend cannot build scenes (a real robot), the config's robot.task (its object replaced by
/// request.object when that is given). Throws core::InputError("robot.task", ...) when neither is
/// possible.
robot::SceneInfo pick_task(robot::Robot& robot, const robot::SceneRequest& request,
                           const RobotSettings& settings);

/// The workspace crop of the task a backend set: the cylinder over the target's footprint.
sim::CropRegion task_region(const robot::SceneInfo& info);

}  // namespace posetriage::experiments
