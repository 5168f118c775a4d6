// Next-best-view on simulated occlusion scenes (built-in cracker box, the board between it and
// the scene camera): the arm moves the wrist camera to the planned view, the target is seen
// better there than by the scene camera, and ICP on the new view lands within 1 cm ADD-S.

#include "robot/view_source.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/registration/icp.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/objects.hpp"

namespace posetriage::robot {
namespace {

namespace mit = core::mitigation;

scenes::ObjectCatalog catalog() { return testing::cracker_box_catalog(); }

// What one mitigated pick measured.
struct Outcome {
  double adds_before = 0.0, adds_after = 0.0;  // m
  std::size_t target_pixels_scene = 0, target_pixels_wrist = 0;
  mit::Result result;
  Eigen::Isometry3d T_world_cam_start = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_cam_end = Eigen::Isometry3d::Identity();
};

Outcome run_scene(mujoco::SimBackend& backend, std::uint64_t seed, mit::ViewPlanner planner) {
  Outcome out;
  const SceneInfo info = backend.prepare({"", "occlusion", seed});
  const std::vector<Eigen::Vector3d> model =
      core::geometry::sample_surface(scenes::surface_mesh(catalog().find(info.object)), 2048, 1)
          .points;
  const core::registration::ModelIndex index(model);
  // Plain ICP on the scene camera's crop, as `posetriage run` does.
  const Frame frame = backend.scene_camera()->capture();
  const core::geometry::PointCloud full = frame_points(frame);
  core::geometry::CropRegion region;
  region.centre = info.region_centre;
  region.radius = info.region_radius;
  region.z_min = info.region_z_min;
  region.z_max = info.region_z_max;
  const core::geometry::PointCloud crop =
      core::geometry::crop_to_region(full, frame.T_world_cam, region);
  const Eigen::Isometry3d T_cam_world = frame.T_world_cam.inverse();
  const core::registration::IcpResult icp =
      core::registration::icp(index, crop, T_cam_world * info.T_world_object_init);
  const Eigen::Isometry3d T_cam_truth = T_cam_world * info.T_world_object_truth;
  out.adds_before = core::metrics::adds_error(model, icp.T_scene_model, T_cam_truth);
  out.target_pixels_scene = static_cast<std::size_t>(
      std::count(frame.segmentation.begin(), frame.segmentation.end(), info.object_id));

  // The mitigation with the wrist camera through the parametric depth model.
  RobotViewSourceConfig camera;
  camera.simulate_sensor = true;
  camera.seed = seed;
  RobotViewSource source(backend, camera);
  out.T_world_cam_start = source.current_view();
  mit::NextBestViewConfig config;
  config.planner = planner;
  mit::NextBestView nbv(source, config);
  mit::Input input;
  input.model = &index;
  input.scene = crop;
  input.full_scene = full;
  input.T_world_scene = frame.T_world_cam;
  input.T_scene_model_init = T_cam_world * info.T_world_object_init;
  input.T_scene_model = icp.T_scene_model;
  input.up_scene = T_cam_world.linear() * Eigen::Vector3d::UnitZ();
  out.result = nbv.run(input, mit::Budget{});
  out.adds_after = core::metrics::adds_error(model, out.result.T_scene_model, T_cam_truth);
  out.T_world_cam_end = source.current_view();
  if (source.last_frame()) {
    const auto& seg = source.last_frame()->segmentation;
    out.target_pixels_wrist =
        static_cast<std::size_t>(std::count(seg.begin(), seg.end(), info.object_id));
  }
  return out;
}

class RobotViewSourceTest : public testing::MujocoTest {};

TEST_F(RobotViewSourceTest, ReachesTheAskedCameraPoseAndSkipsPosesItCannotReach) {
  mujoco::SimBackend backend(catalog(), sim::SampleConfig{});
  const SceneInfo info = backend.prepare({"", "none", 1});
  RobotViewSource source(backend);
  const Eigen::Vector3d target = info.T_world_object_truth.translation();
  // A view from above and behind the target, towards the arm.
  const Eigen::Isometry3d asked = mit::look_at(target + Eigen::Vector3d(-0.2, 0.1, 0.3), target);
  const mit::ViewAttempt a = source.capture_from(asked);
  ASSERT_TRUE(a.view.has_value()) << a.reason;
  EXPECT_LT((a.view->T_world_cam.translation() - asked.translation()).norm(), 0.003);
  EXPECT_GT(a.view->T_world_cam.linear().col(2).dot(asked.linear().col(2)), std::cos(0.02));
  EXPECT_GT(a.view->points_world.size(), 10000u);
  EXPECT_EQ(source.captures(), 1);
  // The view's points are in the world: many lie on the target, above the table near its pose.
  EXPECT_GT(std::count_if(a.view->points_world.points.begin(), a.view->points_world.points.end(),
                          [&](const Eigen::Vector3d& p) {
                            return p.z() > 0.01 && (p - target).norm() < 0.15;
                          }),
            2000);
  // Far outside the workspace: no motion, no capture, a reason.
  const mit::ViewAttempt b =
      source.capture_from(mit::look_at(Eigen::Vector3d(1.5, 0.0, 0.5), target));
  EXPECT_FALSE(b.view.has_value());
  EXPECT_NE(b.reason.find("refused"), std::string::npos) << b.reason;
  EXPECT_EQ(source.captures(), 1);
}

class NextBestViewSim : public testing::MujocoTest,
                        public ::testing::WithParamInterface<mit::ViewPlanner> {};

TEST_P(NextBestViewSim, TheWristCameraSeesMoreOfTheTargetAndIcpLandsWithinOneCentimetre) {
  // Hypotheses of the near protocol: the mitigation from priors 3-5 cm off is issue 20's.
  sim::SampleConfig config;
  config.cases.hypothesis = sim::near_hypothesis_offsets();
  mujoco::SimBackend backend(catalog(), config);
  int within = 0, plain_within = 0;
  const std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5, 6};
  for (std::uint64_t seed : seeds) {
    const Outcome o = run_scene(backend, seed, GetParam());
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + o.result.message);
    // The camera moved and captured; the target fills more pixels than in the occluded view.
    ASSERT_GE(o.result.views, 1);
    EXPECT_GT((o.T_world_cam_end.translation() - o.T_world_cam_start.translation()).norm(), 0.05);
    EXPECT_GT(o.target_pixels_wrist, o.target_pixels_scene);
    EXPECT_FALSE(o.result.scene.empty());
    within += o.adds_after < 0.01;
    plain_within += o.adds_before < 0.01;
  }
  EXPECT_GE(within, 5) << "plain ICP: " << plain_within << " of " << seeds.size();
  EXPECT_GT(within, plain_within);
}

INSTANTIATE_TEST_SUITE_P(Planners, NextBestViewSim,
                         ::testing::Values(mit::ViewPlanner::field, mit::ViewPlanner::discrete),
                         [](const ::testing::TestParamInfo<mit::ViewPlanner>& info) {
                           return std::string(mit::to_string(info.param));
                         });

}  // namespace
}  // namespace posetriage::robot
