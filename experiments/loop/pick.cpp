#include "experiments/loop/pick.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/geometry/region_crop.hpp"
#include "core/parallel.hpp"
#include "core/pipeline/features.hpp"
#include "core/timing.hpp"
#include "experiments/loop/robot_setup.hpp"

namespace posetriage::experiments::loop {

namespace pl = core::pipeline;

core::mitigation::SupportPlane table_plane(const Eigen::Isometry3d& T_world_cam) {
  // World z = 0 is the table top: a camera-frame point p is T_world_cam * p in the world.
  core::mitigation::SupportPlane plane;
  plane.normal = T_world_cam.linear().row(2).transpose();
  plane.offset = T_world_cam.translation().z();
  return plane;
}

Capture capture_task(robot::Robot& robot, const robot::SceneInfo& info) {
  robot::Sensor* camera = robot.scene_camera();
  if (camera == nullptr)
    throw core::InputError("robot", "it has no scene camera to look at the table with");
  const robot::Frame frame = camera->capture();
  // The estimate's parallel sections follow: the helper thread starts spinning meanwhile.
  core::parallel_wake();
  Capture c;
  c.full_scene = robot::frame_points(frame);
  c.T_world_cam = frame.T_world_cam;
  c.camera = frame.K;
  c.depth = std::make_shared<const core::geometry::DepthImage>(frame.depth);
  const auto start = std::chrono::steady_clock::now();
  if (frame.xyz.empty()) {
    // A depth image: only the pixels the region projects into are back-projected and tested.
    core::geometry::DepthCrop crop = core::geometry::crop_depth_to_region(
        frame.depth, frame.K, frame.T_world_cam, task_region(info));
    c.crop = std::move(crop.cloud);
    c.crop_pixels = std::move(crop.pixel);
  } else {
    c.crop = core::geometry::crop_to_region(c.full_scene, frame.T_world_cam, task_region(info));
  }
  c.crop_ms = core::ms_since(start);
  return c;
}

pl::Observation observe(const Capture& capture, const robot::SceneInfo& info,
                        const core::registration::ModelIndex& model,
                        const config::SceneConfig& scene_config, double* target_cloud_ms) {
  const Eigen::Isometry3d T_cam_world = capture.T_world_cam.inverse();
  pl::Observation obs;
  obs.model = &model;
  obs.full_scene = capture.full_scene;
  obs.depth = capture.depth;
  obs.camera = capture.camera;
  const auto start = std::chrono::steady_clock::now();
  const pl::TargetCloudConfig target = config::target_cloud_config(scene_config.dataset);
  obs.scene = capture.crop_pixels.empty()
                  ? pl::target_cloud(capture.crop, target)
                  : pl::target_cloud(capture.crop, capture.crop_pixels, capture.camera, target);
  if (target_cloud_ms != nullptr) *target_cloud_ms = core::ms_since(start);
  obs.T_world_scene = capture.T_world_cam;
  obs.T_scene_model_init = T_cam_world * info.T_world_object_init;
  obs.up_scene = T_cam_world.linear() * Eigen::Vector3d::UnitZ();
  obs.support = table_plane(capture.T_world_cam);
  return obs;
}

core::mitigation::Input mitigation_input(const Capture& capture, const robot::SceneInfo& info,
                                         const core::registration::ModelIndex& model) {
  const Eigen::Isometry3d T_cam_world = capture.T_world_cam.inverse();
  core::mitigation::Input input;
  input.model = &model;
  input.scene = capture.crop;
  input.full_scene = capture.full_scene;
  input.T_world_scene = capture.T_world_cam;
  input.T_scene_model_init = T_cam_world * info.T_world_object_init;
  input.T_scene_model = input.T_scene_model_init;
  input.up_scene = T_cam_world.linear() * Eigen::Vector3d::UnitZ();
  input.camera = capture.camera;
  input.support = table_plane(capture.T_world_cam);
  return input;
}

Pick::Pick(robot::Robot& robot, robot::SceneRequest request, robot::SceneInfo info,
           const ObjectModel& model, const config::SceneConfig& scene_config)
    : robot_(robot),
      request_(std::move(request)),
      info_(std::move(info)),
      model_(model),
      scene_config_(scene_config) {
  // Before anything is timed: the first pick of a mesh object validates its grasps (or reads
  // them from the cache folder).
  use_validated_grasps(*model_.spec, scene_config_.robot);
  const Capture capture = capture_task(robot_, info_);
  crop_points_ = capture.crop.size();
  double target_cloud_ms = 0.0;
  observation_ = observe(capture, info_, *model_.index, scene_config_, &target_cloud_ms);
  crop_ms_ = capture.crop_ms + target_cloud_ms;
}

pl::TriageResult Pick::estimate(LoopMethods& methods, config::Method method,
                                core::ErrorCase truth) {
  if (method != config::Method::hypothesis && method != config::Method::icp &&
      method != config::Method::global_registration) {
    restore();
  }
  MethodScene scene{truth, &robot_, request_.seed, model_.spec};
  pl::TriageResult r = methods.run(method, observation_, scene);
  dirty_ = dirty_ || scene.moved_robot;
  return r;
}

robot::GraspResult Pick::grasp(const Eigen::Isometry3d& T_world_object) {
  restore();
  dirty_ = true;
  return robot::execute_grasp(robot_, *model_.spec, info_.object_id, T_world_object,
                              config::grasp_config(scene_config_.robot));
}

void Pick::restore() {
  if (!dirty_) return;
  robot::SceneInfo again;
  try {
    again = robot_.prepare(request_);
  } catch (const robot::UnsupportedError&) {
    dirty_ = false;  // a real arm: it goes on from where it is
    return;
  }
  if (info_.has_truth && !again.T_world_object_truth.isApprox(info_.T_world_object_truth, 1e-9)) {
    throw std::runtime_error(
        "seed " + std::to_string(request_.seed) +
        " built a different scene the second time; the methods would not see the same scene");
  }
  dirty_ = false;
}

}  // namespace posetriage::experiments::loop
