#include "sim/sample.hpp"

#include <chrono>
#include <functional>

#include "core/error.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/timing.hpp"

namespace posetriage::sim {

namespace {

constexpr int kTargetId = 1;
constexpr int kOccluderId = 100;

// Streams of the per-sample generators (scene drawing uses stream 0).
enum Stream : std::uint64_t { kSensor = 1, kHypothesis, kOcclusion, kArtifacts, kShifts };

using core::ms_since;

}  // namespace

void back_project_labeled(const core::geometry::DepthImage& depth,
                          const std::vector<std::int32_t>& object_id,
                          const core::geometry::PinholeCamera& K,
                          core::geometry::PointCloud& points, std::vector<std::int32_t>& ids) {
  points.points.clear();
  points.normals.clear();
  ids.clear();
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * depth.width + u;
      const double z = depth.depth[i];
      if (!(z > 0.0)) continue;
      points.points.emplace_back((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
      ids.push_back(object_id[i]);
    }
  }
}

Sample make_sample(const scenes::ObjectCatalog& catalog, const SampleConfig& config,
                   ErrorCase error_case, std::uint64_t seed, std::uint64_t index) {
  Sample s;
  s.error_case = error_case;
  s.spec = generate_scene(catalog, config.scene, seed, index);
  if (config.depth_model == DepthModel::stereo) {
    const StereoPreset preset = stereo_preset(config.stereo_preset);
    s.spec.camera.ir_width = preset.width;
    s.spec.camera.ir_height = preset.height;
    s.spec.camera.ir_focal = preset.focal;
    s.spec.camera.ir_baseline = preset.baseline;
  }
  // Occlusion scenes carry one occluder, parked under the table until it is placed.
  if (error_case == ErrorCase::occlusion) {
    scenes::Occluder occluder;
    occluder.id = kOccluderId;
    occluder.T_world_occluder.translation() = Eigen::Vector3d(0.0, 0.0, -5.0);
    s.spec.occluders.push_back(occluder);
  }

  SimWorld world(s.spec);
  world.settle(config.settle_time);
  s.T_world_cam = s.spec.camera.T_world_cam;
  s.T_cam_object = s.T_world_cam.inverse() * world.T_world_object(kTargetId);
  // Target pixels with every occluder hidden: the denominator of the visible fraction below
  // (nothing moves between here and the final render).
  for (const scenes::PlacedObject& o : s.spec.objects) {
    s.T_cam_objects.push_back(s.T_world_cam.inverse() * world.T_world_object(o.id));
  }
  LabeledView unoccluded_view = world.render(false, false);
  const std::size_t unoccluded = unoccluded_view.pixels_of(kTargetId);
  s.unoccluded_ids = std::move(unoccluded_view.object_id);
  if (unoccluded == 0) {
    throw core::InputError("scene.camera", "the camera does not see the target '" +
                                               s.spec.objects.front().object.name + "' in " +
                                               s.spec.name);
  }
  if (error_case == ErrorCase::occlusion) {
    const Eigen::Vector3d extent =
        core::geometry::bounds(scenes::surface_mesh(s.spec.objects.front().object).vertices)
            .sizes();
    place_occluder(world, kTargetId, kOccluderId,
                   config.occluder_scale * extent.head<2>().maxCoeff(), config.cases,
                   stream_seed(seed, index, kOcclusion));
    s.spec.occluders = world.spec().occluders;  // the board where it was placed
  }

  // Camera view (RGB, ideal depth, ids) and, for the parametric model's stereo shadows, the
  // projector's ideal depth (the stereo model renders its own IR views).
  auto start = std::chrono::steady_clock::now();
  s.clean = world.render(true, true);
  const bool parametric = config.depth_model == DepthModel::parametric;
  const LabeledView projector = parametric ? world.render(false, true, true) : LabeledView{};
  s.render_ms = ms_since(start);
  // Visible fraction as BOP's visib_fract: target pixels with occluders over those without.
  s.visible_fraction = unoccluded ? static_cast<double>(s.clean.pixels_of(kTargetId)) /
                                        static_cast<double>(unoccluded)
                                  : 0.0;

  start = std::chrono::steady_clock::now();
  if (!parametric) {
    // In the noise case the reflective patches act through the IR images as well.
    std::function<int(const Eigen::Vector3d&)> reflective;
    if (error_case == ErrorCase::noise) {
      reflective = reflective_region(s.clean.depth, s.clean.object_id, kTargetId, s.clean.camera,
                                     s.T_cam_object, config.cases.noise,
                                     stream_seed(seed, index, kArtifacts));
    }
    StereoFrame frame = stereo_depth(world, s.clean.camera, config.stereo,
                                     stream_seed(seed, index, kSensor), reflective);
    s.depth = std::move(frame.depth);
    s.ir_left = std::move(frame.left);
    s.ir_right = std::move(frame.right);
  } else {
    const Eigen::Isometry3d T_cam_projector = s.T_world_cam.inverse() * projector.T_world_cam;
    s.depth = apply_depth_sensor(s.clean.depth, s.clean.camera, &projector.depth, T_cam_projector,
                                 config.sensor, stream_seed(seed, index, kSensor));
  }
  if (error_case == ErrorCase::noise) {
    // An opened can's metal interior is reflective as a whole.
    const scenes::ObjectSpec& target = s.spec.objects.front().object;
    std::function<bool(const Eigen::Vector3d&)> interior;
    if (target.shape == scenes::ShapeKind::open_cylinder) {
      interior = [&target](const Eigen::Vector3d& p) { return scenes::is_interior(target, p); };
    }
    s.artifact_pixels = apply_reflective_patches(
        s.depth, s.clean.depth, s.clean.object_id, kTargetId, s.clean.camera, s.T_cam_object,
        config.cases.noise, stream_seed(seed, index, kArtifacts), interior);
    // Kept for other views: its interior test holds its own copy of the object.
    std::function<bool(const Eigen::Vector3d&)> kept_interior;
    if (interior) {
      kept_interior = [target](const Eigen::Vector3d& p) { return scenes::is_interior(target, p); };
    }
    s.reflective = ReflectiveSurface::draw(s.clean.depth, s.clean.object_id, kTargetId,
                                           s.clean.camera, s.T_cam_object, config.cases.noise,
                                           stream_seed(seed, index, kArtifacts), kept_interior);
  }
  back_project_labeled(s.depth, s.clean.object_id, s.clean.camera, s.scene, s.scene_ids);
  if (error_case == ErrorCase::noise) {
    // The paper's augmentation moves patches of the target's own points.
    std::vector<Eigen::Vector3d> target_points;
    for (std::size_t i = 0; i < s.scene.size(); ++i) {
      if (s.scene_ids[i] == kTargetId) target_points.push_back(s.scene.points[i]);
    }
    s.shifted_points =
        shift_point_patches(target_points, config.cases.noise, stream_seed(seed, index, kShifts));
    std::size_t k = 0;
    for (std::size_t i = 0; i < s.scene.size(); ++i) {
      if (s.scene_ids[i] == kTargetId) s.scene.points[i] = target_points[k++];
    }
  }
  // The target cloud is a workspace crop round the target, as a real pipeline would cut it: a
  // vertical cylinder over its footprint (plus a margin) above the table. Whatever stands in it
  // (an occluder) comes along.
  const TargetBounds bounds = target_bounds(world, kTargetId);
  s.crop.centre = world.T_world_object(kTargetId).translation().head<2>();
  s.crop.radius = bounds.radius + config.crop_margin;
  s.crop.z_min = config.crop_floor;
  s.crop.z_max = bounds.top + config.crop_margin;
  s.target = core::geometry::crop_to_region(s.scene, s.T_world_cam, s.crop);
  s.sensor_ms = ms_since(start);
  // The reconstruction target: the same crop of the ideal depth of the same view.
  core::geometry::PointCloud clean_scene;
  std::vector<std::int32_t> clean_ids;
  back_project_labeled(s.clean.depth, s.clean.object_id, s.clean.camera, clean_scene, clean_ids);
  s.clean_target = core::geometry::crop_to_region(clean_scene, s.T_world_cam, s.crop);
  s.T_cam_object_init = initial_hypothesis(error_case, s.T_cam_object, config.cases,
                                           stream_seed(seed, index, kHypothesis));
  return s;
}

}  // namespace posetriage::sim
