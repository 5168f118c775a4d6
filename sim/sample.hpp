#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/geometry/region_crop.hpp"
#include "scenes/object_spec.hpp"
#include "scenes/scene_spec.hpp"
#include "sim/active_stereo.hpp"
#include "sim/artifacts.hpp"
#include "sim/depth_sensor.hpp"
#include "sim/error_case.hpp"
#include "sim/scene_generator.hpp"

namespace posetriage::sim {

/// Which depth sensor model turns the ideal depth into measurements.
enum class DepthModel { parametric, stereo };

/// Everything one simulated sample is made from.
struct SampleConfig {
  SceneGeneratorConfig scene;
  DepthModel depth_model = DepthModel::parametric;
  DepthSensorConfig sensor;            ///< the parametric model
  StereoSensorConfig stereo;           ///< the active-stereo model
  std::string stereo_preset = "fast";  ///< IR camera preset of the stereo model
  ErrorCaseConfig cases;
  double settle_time = 1.0;     ///< s of physics before rendering
  double occluder_scale = 1.2;  ///< occluder width relative to the target's footprint
  double crop_margin = 0.08;    ///< m, target crop: reach beyond the target's footprint and top
  double crop_floor = 0.004;    ///< m, target crop: lowest height above the table
};

/// One labelled sample of an error case: images, clouds, poses and what was injected.
struct Sample {
  ErrorCase error_case = ErrorCase::none;
  scenes::SceneSpec spec;
  LabeledView clean;                 ///< RGB, ideal depth, object ids
  core::geometry::DepthImage depth;  ///< the sensor's depth (with artifacts for noise)
  GrayImage ir_left;                 ///< stereo model: the IR pair it matched
  GrayImage ir_right;
  core::geometry::PointCloud scene;     ///< measured depth back-projected, camera frame
  std::vector<std::int32_t> scene_ids;  ///< object id per scene point
  core::geometry::PointCloud target;    ///< workspace crop round the target, camera frame
  core::geometry::CropRegion crop;      ///< the crop it was cut with
  core::geometry::PointCloud
      clean_target;  ///< the same crop of the ideal depth (no sensor, no artifacts)
  std::vector<std::int32_t> unoccluded_ids;      ///< object id per pixel with every occluder hidden
  std::vector<Eigen::Isometry3d> T_cam_objects;  ///< settled pose of every spec.objects entry
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_cam_object = Eigen::Isometry3d::Identity();       ///< ground truth
  Eigen::Isometry3d T_cam_object_init = Eigen::Isometry3d::Identity();  ///< initial hypothesis
  double visible_fraction = 1.0;    ///< target pixels visible / target pixels unoccluded
  std::size_t artifact_pixels = 0;  ///< noise: pixels with structural errors
  std::size_t shifted_points = 0;   ///< noise: target points in translated patches
  /// noise: the target's reflective patches, to act on other views of it (the wrist camera's)
  ReflectiveSurface reflective;
  double render_ms = 0.0;  ///< render of camera and projector views
  double sensor_ms = 0.0;  ///< sensor model and back-projection
};

/// Renders sample `index` of a run seeded with `seed` for one error case; the same inputs give
/// the same bytes. Throws core::InputError if the camera does not see the target or occlusion
/// cannot be placed, MujocoError if MuJoCo rejects the scene.
Sample make_sample(const scenes::ObjectCatalog& catalog, const SampleConfig& config,
                   ErrorCase error_case, std::uint64_t seed, std::uint64_t index);

/// Points (camera frame) and object ids of every pixel with depth.
void back_project_labeled(const core::geometry::DepthImage& depth,
                          const std::vector<std::int32_t>& object_id,
                          const core::geometry::PinholeCamera& camera,
                          core::geometry::PointCloud& points, std::vector<std::int32_t>& ids);

}  // namespace posetriage::sim
