#pragma once

#include <memory>
#include <optional>

#include "robot/grasp.hpp"
#include "robot/interfaces.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "scenes/object_spec.hpp"
#include "sim/sample.hpp"

namespace posetriage::robot::mujoco {

/// The camera image of a simulated sample as its scene camera delivers it: the sensor's depth,
/// the organised cloud (which carries the noise case's sideways displacements), RGB, labels.
Frame sample_frame(const sim::Sample& sample);

/// The task a sample sets: target 1, its crop region, the case's hypothesis and the truth.
SceneInfo sample_scene_info(const sim::Sample& sample);

/// A Robot over a SimRobot built elsewhere (a scene assembled by hand): no scene camera, and
/// `prepare` is unsupported.
class SimRobotView : public Robot {
 public:
  explicit SimRobotView(SimRobot& robot) : robot_(robot) {}
  SceneInfo prepare(const SceneRequest&) override;
  Sensor& wrist_camera() override { return robot_; }
  Sensor* scene_camera() override { return nullptr; }
  Arm& arm() override { return robot_; }
  Gripper& gripper() override { return robot_; }
  const Truth* truth() const override { return &robot_; }

 private:
  SimRobot& robot_;
};

/// The simulation backend: `prepare` renders a sample of the requested case (the scene camera's
/// view through the configured sensor model) and builds the arm beside the table with the
/// objects where they settled and the occluder boards where they stand (the wrist camera sees
/// them; they have no contacts). Calls other than `prepare` need a prepared scene (they throw
/// std::runtime_error before one).
class SimBackend : public Robot {
 public:
  SimBackend(scenes::ObjectCatalog catalog, sim::SampleConfig sample_config,
             SimRobotConfig robot_config = {}, double settle = 0.2);
  ~SimBackend() override;

  SceneInfo prepare(const SceneRequest& request) override;
  /// Takes a sample rendered elsewhere (dataset generation) as the scene.
  SceneInfo adopt(sim::Sample sample);

  Sensor& wrist_camera() override;
  Sensor* scene_camera() override;
  Arm& arm() override;
  Gripper& gripper() override;
  const Truth* truth() const override;

  /// The prepared sample and the simulated arm (throw if nothing is prepared).
  const sim::Sample& sample() const;
  SimRobot& sim_robot();
  const SimRobotConfig& robot_config() const { return robot_config_; }

 private:
  class SceneCamera;
  class TruthLink : public Truth {
   public:
    explicit TruthLink(const SimBackend& backend) : backend_(backend) {}
    Eigen::Isometry3d T_world_object(int id) const override {
      return backend_.robot().T_world_object(id);
    }
    bool fingers_touch(int id) const override { return backend_.robot().fingers_touch(id); }
    bool has_object(int id) const override { return backend_.robot().has_object(id); }

   private:
    const SimBackend& backend_;
  };
  const SimRobot& robot() const;
  scenes::ObjectCatalog catalog_;
  sim::SampleConfig sample_config_;
  SimRobotConfig robot_config_;
  double settle_;
  std::optional<sim::Sample> sample_;
  std::unique_ptr<SimRobot> robot_;
  std::unique_ptr<SceneCamera> scene_camera_;
  TruthLink truth_{*this};
};

/// execute_grasp (robot/grasp.hpp) on a simulated arm built for a given scene.
GraspResult execute_grasp(SimRobot& robot, const scenes::ObjectSpec& object, int object_id,
                          const Eigen::Isometry3d& T_world_object, const GraspConfig& config = {});

}  // namespace posetriage::robot::mujoco
