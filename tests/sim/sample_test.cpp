#include "sim/sample.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/geometry/point_cloud.hpp"
#include "sim/world.hpp"
#include "tests/support/mujoco_test.hpp"

namespace posetriage::sim {
namespace {

scenes::ObjectCatalog catalog() {
  scenes::ObjectCatalog c;
  scenes::ObjectSpec box;
  box.name = "cracker_box";
  box.shape = scenes::ShapeKind::box;
  box.size = Eigen::Vector3d(0.060, 0.158, 0.210);
  box.mass = 0.411;
  c.objects.push_back(box);
  scenes::ObjectSpec can = box;
  can.name = "soup_can";
  can.shape = scenes::ShapeKind::cylinder;
  can.size = Eigen::Vector3d(0.066, 0.066, 0.101);
  c.objects.push_back(can);
  return c;
}

class SampleTest : public testing::MujocoTest {};

// Angle of the rotation between a sample's truth and its initial hypothesis.
double rotation_angle(const Sample& s) {
  return Eigen::AngleAxisd(s.T_cam_object.linear().transpose() * s.T_cam_object_init.linear())
      .angle();
}

TEST_F(SampleTest, OccluderAndObjectsCarryTheirIdsInTheSegmentation) {
  scenes::SceneSpec spec = generate_scene(catalog(), SceneGeneratorConfig{}, 1, 0);
  scenes::Occluder occluder;
  occluder.id = 100;
  occluder.size = Eigen::Vector3d(0.05, 0.05, 0.05);
  // Halfway between the camera and the target: it must show up with its own id.
  occluder.T_world_occluder.translation() =
      0.5 *
      (spec.camera.T_world_cam.translation() + spec.objects.front().T_world_object.translation());
  spec.occluders.push_back(occluder);
  SimWorld world(spec);
  const LabeledView shown = world.render(false, true);
  const LabeledView hidden = world.render(false, false);
  EXPECT_GT(shown.pixels_of(100), 500u);
  EXPECT_EQ(hidden.pixels_of(100), 0u);
  EXPECT_GT(hidden.pixels_of(1), shown.pixels_of(1));
  EXPECT_GT(shown.pixels_of(0), 1000u);  // the table
}

TEST_F(SampleTest, SameSeedSameBytesOtherSeedDiffers) {
  const SampleConfig config;
  const Sample a = make_sample(catalog(), config, ErrorCase::noise, 7, 3);
  const Sample b = make_sample(catalog(), config, ErrorCase::noise, 7, 3);
  const Sample c = make_sample(catalog(), config, ErrorCase::noise, 8, 3);
  EXPECT_EQ(a.depth.depth, b.depth.depth);
  EXPECT_EQ(a.clean.rgb, b.clean.rgb);
  EXPECT_TRUE(a.T_cam_object_init.isApprox(b.T_cam_object_init));
  EXPECT_NE(a.depth.depth, c.depth.depth);
}

TEST_F(SampleTest, StereoSameSeedSameBytes) {
  SampleConfig config;
  config.depth_model = DepthModel::stereo;
  const Sample a = make_sample(catalog(), config, ErrorCase::noise, 4, 1);
  const Sample b = make_sample(catalog(), config, ErrorCase::noise, 4, 1);
  EXPECT_EQ(a.depth.depth, b.depth.depth);
  EXPECT_EQ(a.ir_left.pixels, b.ir_left.pixels);
  EXPECT_GT(
      std::count_if(a.depth.depth.begin(), a.depth.depth.end(), [](float z) { return z > 0.0f; }),
      100000);
}

TEST_F(SampleTest, BackProjectedTargetLiesOnTheBox) {
  SampleConfig config;
  config.sensor.lateral_noise = config.sensor.axial_noise = config.sensor.quantization = false;
  config.sensor.flying_pixels = config.sensor.dropout = false;
  const Sample s = make_sample(catalog(), config, ErrorCase::none, 1, 0);
  // Ideal depth: every target-labelled point is on the box surface, in the object frame.
  const Eigen::Isometry3d T_object_cam = s.T_cam_object.inverse();
  const Eigen::Vector3d half(0.030, 0.079, 0.105);
  int checked = 0;
  for (std::size_t i = 0; i < s.scene.size(); ++i) {
    if (s.scene_ids[i] != 1) continue;
    const Eigen::Vector3d p = T_object_cam * s.scene.points[i];
    EXPECT_NEAR((p.cwiseAbs() - half).maxCoeff(), 0.0, 0.002) << p.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 5000);
  // It stands on the table: the box's lowest face is at z = 0 in the world.
  const Eigen::Isometry3d T_world_object = s.T_world_cam * s.T_cam_object;
  EXPECT_NEAR(T_world_object.translation().z(), 0.105, 0.003);
}

TEST_F(SampleTest, OcclusionVisibleFractionInRangeOnEverySeed) {
  const SampleConfig config;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const char* target : {"cracker_box", "soup_can"}) {
      SampleConfig c = config;
      c.scene.target = target;
      const Sample s = make_sample(catalog(), c, ErrorCase::occlusion, seed, 0);
      EXPECT_GE(s.visible_fraction, config.cases.visible_min) << target << " seed " << seed;
      EXPECT_LE(s.visible_fraction, config.cases.visible_max) << target << " seed " << seed;
      EXPECT_GT(s.clean.pixels_of(1), 0u);
    }
  }
}

TEST_F(SampleTest, BadInitStartsFarAndNoneStartsNear) {
  const SampleConfig config;
  for (std::uint64_t i = 0; i < 3; ++i) {
    const Sample bad = make_sample(catalog(), config, ErrorCase::bad_init, 2, i);
    const double off =
        (bad.T_cam_object_init.translation() - bad.T_cam_object.translation()).norm();
    const HypothesisOffset& far = config.cases.hypothesis[static_cast<int>(ErrorCase::bad_init)];
    EXPECT_GE(off, far.translation_min - 1e-9);
    EXPECT_LE(off, far.translation_max + 1e-9);
    const double turn = rotation_angle(bad);
    EXPECT_GE(turn, far.rotation_min - 1e-6);
    EXPECT_LE(turn, far.rotation_max + 1e-6);
    const HypothesisOffset& near = config.cases.hypothesis[static_cast<int>(ErrorCase::none)];
    const Sample none = make_sample(catalog(), config, ErrorCase::none, 2, i);
    EXPECT_GE(rotation_angle(none), near.rotation_min - 1e-6);
    EXPECT_LE(rotation_angle(none), near.rotation_max + 1e-6);
    const double none_off =
        (none.T_cam_object_init.translation() - none.T_cam_object.translation()).norm();
    EXPECT_GE(none_off, near.translation_min - 1e-9);
    EXPECT_LE(none_off, near.translation_max + 1e-9);
  }
}

TEST_F(SampleTest, NoiseCaseDamagesTheTarget) {
  const Sample s = make_sample(catalog(), SampleConfig{}, ErrorCase::noise, 3, 0);
  EXPECT_GT(s.artifact_pixels, 1000u);
  EXPECT_GT(s.shifted_points, 100u);
  EXPECT_EQ(make_sample(catalog(), SampleConfig{}, ErrorCase::none, 3, 0).artifact_pixels, 0u);
}

// The patches a noise sample keeps for other views are the ones its scene camera's depth got:
// applied to the same view they cover exactly the damaged pixels, and mostly move them by
// centimetres; other cases keep none.
TEST_F(SampleTest, KeptReflectiveSurfaceCoversTheScenesDamagedPixels) {
  for (std::uint64_t seed = 3; seed <= 5; ++seed) {
    const Sample s = make_sample(catalog(), SampleConfig{}, ErrorCase::noise, seed, 0);
    ASSERT_FALSE(s.reflective.empty()) << seed;
    core::geometry::DepthImage view = s.clean.depth;
    const std::size_t affected = s.reflective.apply(view, s.clean.depth, s.clean.object_id, 1,
                                                    s.clean.camera, s.T_cam_object, 0);
    EXPECT_EQ(affected, s.artifact_pixels) << seed;
    std::size_t moved = 0;
    for (std::size_t i = 0; i < view.depth.size(); ++i)
      moved += std::abs(view.depth[i] - s.clean.depth.depth[i]) > 0.01f;
    EXPECT_GT(moved, affected / 2) << seed;
    // Another view number: the same patches, other holes and outliers.
    core::geometry::DepthImage other = s.clean.depth;
    EXPECT_EQ(s.reflective.apply(other, s.clean.depth, s.clean.object_id, 1, s.clean.camera,
                                 s.T_cam_object, 1),
              affected);
    EXPECT_NE(other.depth, view.depth) << seed;
  }
  EXPECT_TRUE(make_sample(catalog(), SampleConfig{}, ErrorCase::none, 3, 0).reflective.empty());
}

TEST_F(SampleTest, OpenCanInteriorIsReflectiveAsAWhole) {
  scenes::ObjectCatalog c = catalog();
  scenes::ObjectSpec open;
  open.name = "open_can";
  open.shape = scenes::ShapeKind::open_cylinder;
  open.size = Eigen::Vector3d(0.066, 0.066, 0.101);
  open.wall = 0.004;
  c.objects.push_back(open);
  SampleConfig config;
  config.scene.target = "open_can";
  // No random patches: whatever is damaged is the interior.
  config.cases.noise.patches_min = config.cases.noise.patches_max = 0;
  config.cases.noise.shifted_patches_min = config.cases.noise.shifted_patches_max = 0;
  const Sample s = make_sample(c, config, ErrorCase::noise, 2, 0);
  EXPECT_GT(s.artifact_pixels, 200u);
  // Every damaged pixel is on the inside: count target pixels whose ideal point is interior.
  const Eigen::Isometry3d T_object_cam = s.T_cam_object.inverse();
  const core::geometry::PinholeCamera& K = s.clean.camera;
  std::size_t interior = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      const double z = s.clean.depth.depth[i];
      if (s.clean.object_id[i] != 1 || !(z > 0.0)) continue;
      const Eigen::Vector3d p =
          T_object_cam * Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
      interior += scenes::is_interior(open, p);
    }
  }
  EXPECT_EQ(s.artifact_pixels, interior);
  // A closed can under the same settings is left alone.
  config.scene.target = "soup_can";
  EXPECT_EQ(make_sample(c, config, ErrorCase::noise, 2, 0).artifact_pixels, 0u);
}

TEST_F(SampleTest, UnknownObjectIsAnError) {
  SampleConfig config;
  config.scene.target = "teapot";
  try {
    make_sample(catalog(), config, ErrorCase::none, 1, 0);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cracker_box"), std::string::npos);
  }
}

TEST_F(SampleTest, CameraThatDoesNotSeeTheTargetIsAnError) {
  SampleConfig config;
  // 12 m away the target lies beyond the renderer's far plane (10 m).
  config.scene.camera_distance_min = config.scene.camera_distance_max = 12.0;
  EXPECT_THROW(make_sample(catalog(), config, ErrorCase::none, 1, 0), core::InputError);
}

}  // namespace
}  // namespace posetriage::sim
