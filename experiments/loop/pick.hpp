#pragma once

// One pick of the loop, the sequence `run` and `benchmark` share: the task the backend sets, the
// scene camera's capture cut to the task's region, the observation the methods start from, each
// method's estimate, and the grasp at an estimate. Between methods the scene is built again when
// one moved the arm, so every method sees the same scene.

#include <Eigen/Geometry>
#include <cstddef>
#include <memory>

#include "core/mitigation/mitigation.hpp"
#include "core/pipeline/triage_pipeline.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/loop/methods.hpp"
#include "experiments/loop/object_models.hpp"
#include "robot/grasp.hpp"
#include "robot/interfaces.hpp"

namespace posetriage::experiments::loop {

/// One frame of the scene camera for a task (scene frame = the camera's).
struct Capture {
  core::geometry::PointCloud full_scene;  ///< every valid pixel, back-projected
  core::geometry::PointCloud crop;        ///< the points inside the task's region (task_region)
  /// Each crop point's pixel when the frame is a depth image (no organised cloud): the crop was
  /// cut in the image and its points lie on their pixels' rays. Empty otherwise.
  std::vector<std::uint32_t> crop_pixels;
  core::geometry::PinholeCamera camera;                     ///< the frame's intrinsics
  std::shared_ptr<const core::geometry::DepthImage> depth;  ///< the frame's depth image
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  double crop_ms = 0.0;  ///< computation of `crop` from the frame (not the capture itself)
};

/// Captures the scene camera's frame and cuts it to the task's region. Throws core::InputError
/// for a robot without a scene camera.
Capture capture_task(robot::Robot& robot, const robot::SceneInfo& info);

/// The table top (world z = 0, the simulator's and the task region's convention) in the frame
/// of a camera at T_world_cam.
core::mitigation::SupportPlane table_plane(const Eigen::Isometry3d& T_world_cam);

/// The observation the methods start from: the crop turned into the target cloud as the training
/// data was (target_cloud_config of the scene config), the task's hypothesis in the camera frame.
/// `target_cloud_ms` (optional) gets the computation time of the target cloud.
core::pipeline::Observation observe(const Capture& capture, const robot::SceneInfo& info,
                                    const core::registration::ModelIndex& model,
                                    const config::SceneConfig& scene_config,
                                    double* target_cloud_ms = nullptr);

/// A mitigation's input on the raw crop of `capture` (no resampling), the estimate still the
/// hypothesis and no attribution: the caller sets those.
core::mitigation::Input mitigation_input(const Capture& capture, const robot::SceneInfo& info,
                                         const core::registration::ModelIndex& model);

/// One pick on a robot: built (prepared) by the caller, captured here.
class Pick {
 public:
  /// `info` is what robot.prepare(request) (or pick_task) returned; `robot`, `model` and
  /// `scene_config` must outlive the pick.
  Pick(robot::Robot& robot, robot::SceneRequest request, robot::SceneInfo info,
       const ObjectModel& model, const config::SceneConfig& scene_config);

  const robot::SceneInfo& info() const { return info_; }
  const ObjectModel& model() const { return model_; }
  const core::pipeline::Observation& observation() const { return observation_; }
  std::size_t crop_points() const { return crop_points_; }
  /// ms of computation from the frame to the target cloud: the crop to the task's region and
  /// target_cloud (isolated returns dropped, farthest point sampling). Every method that looks at
  /// the scene pays it once.
  double crop_ms() const { return crop_ms_; }

  /// `method`'s estimate from the observation; `truth` is the scene's case (the oracle's
  /// attribution). Methods that may move the camera run on the scene as prepared.
  core::pipeline::TriageResult estimate(LoopMethods& methods, config::Method method,
                                        core::ErrorCase truth);

  /// Grasps at `T_world_object` (world frame) from the scene as prepared.
  robot::GraspResult grasp(const Eigen::Isometry3d& T_world_object);

  /// Back to the scene as prepared (the arm at its start) if a camera move or a grasp changed
  /// it. A backend that cannot build scenes (a real arm) simply goes on from where it is; one
  /// that builds a different scene for the same seed is an error.
  void restore();

 private:
  robot::Robot& robot_;
  robot::SceneRequest request_;
  robot::SceneInfo info_;
  const ObjectModel& model_;
  const config::SceneConfig& scene_config_;
  core::pipeline::Observation observation_;
  std::size_t crop_points_ = 0;
  double crop_ms_ = 0.0;
  bool dirty_ = false;
};

}  // namespace posetriage::experiments::loop
