#include "sim/active_stereo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "core/error.hpp"
#include "scenes/scene_spec.hpp"
#include "sim/scene_generator.hpp"
#include "sim/stereo_rectification.hpp"
#include "tests/support/mujoco_test.hpp"

namespace posetriage::sim {
namespace {

class ActiveStereoTest : public testing::MujocoTest {};

struct PlaneErrors {
  double valid = 0.0;   // share of central pixels with depth
  double median = 0.0;  // m
  double rms = 0.0;     // m
  double spread = 0.0;  // m, RMS about the median
  double bias = 0.0;    // px, median of (disparity error - the unit's horizontal residual there)
};

// The camera straight above a large table at height z: a planar target at known depth.
PlaneErrors plane_at(double z, const StereoSensorConfig& config = {}, std::uint64_t seed = 1) {
  scenes::SceneSpec spec;
  spec.table_size = Eigen::Vector3d(3.0, 3.0, 0.04);
  spec.camera.T_world_cam = look_at({0.0, 0.0, z}, {0.0, 0.0, 0.0});
  SimWorld world(spec);
  const LabeledView ideal = world.render(false);
  const core::geometry::PinholeCamera K_ir =
      world
          .render_camera(scenes::kIrRightName, spec.camera.ir_width, spec.camera.ir_height, false,
                         true, false)
          .camera;
  const RectificationResidual residual = rectification_residual(
      K_ir, config.rectification_x, config.rectification_y, config.unit_seed);
  const StereoFrame frame = stereo_depth(world, ideal.camera, config, seed);
  const double fb = spec.camera.ir_focal * spec.camera.ir_baseline;
  const core::geometry::PinholeCamera& K = ideal.camera;
  std::vector<double> errors, biases;
  int total = 0;
  for (int v = 140; v < 340; ++v) {
    for (int u = 220; u < 420; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      ++total;
      const double z_true = ideal.depth.depth[i], z_seen = frame.depth.depth[i];
      if (!(z_seen > 0.0)) continue;
      errors.push_back(z_seen - z_true);
      // The IR pixel this depth pixel was read from (as stereo_depth maps them), and the right
      // image's pixel that sees the same point.
      const int iu = static_cast<int>(std::floor(K_ir.fx * (u - K.cx) / K.fx + K_ir.cx + 0.5));
      const int iv = static_cast<int>(std::floor(K_ir.fy * (v - K.cy) / K.fy + K_ir.cy + 0.5));
      const int ur = iu - static_cast<int>(std::lround(fb / z_true));
      const double dx =
          residual.empty() ? 0.0 : residual.dx[static_cast<std::size_t>(iv) * K_ir.width + ur];
      biases.push_back(fb / z_seen - fb / z_true - dx);
    }
  }
  PlaneErrors e;
  if (errors.empty()) return e;
  e.valid = static_cast<double>(errors.size()) / total;
  std::sort(errors.begin(), errors.end());
  std::sort(biases.begin(), biases.end());
  e.median = errors[errors.size() / 2];
  e.bias = biases[biases.size() / 2];
  for (double x : errors) {
    e.rms += x * x;
    e.spread += (x - e.median) * (x - e.median);
  }
  e.rms = std::sqrt(e.rms / errors.size());
  e.spread = std::sqrt(e.spread / errors.size());
  return e;
}

TEST_F(ActiveStereoTest, PlanarTargetDepthIsDenseAndItsErrorFollowsTheD400Model) {
  // Issue 4's band: model / 2 <= RMS <= 2 model, with the D400 model RMS = z^2 0.08 / (f b)
  // (0.08 px: a real unit's sub-pixel error). Measured (fast preset, f = 460 px, b = 5.45 cm,
  // default unit): median error -0.06 / +0.70 / +4.91 mm and RMS 0.76 / 3.27 / 7.86 mm at
  // 0.5 / 1.0 / 1.5 m, against a model of 0.80 / 3.19 / 7.18 mm: ratios 0.95 / 1.02 / 1.09.
  // Without the unit's rectification residual the rig was too precise for the band (RMS 0.57 /
  // 1.31 / 3.61 mm, ratios 0.71 / 0.41 / 0.50). The median is no longer near zero: the
  // residual's horizontal part adds its value to every disparity, a depth bias growing with z^2
  // (this unit's is -0.03 px in the test patch, 0.3 % of z at 1.5 m). So "small" is asserted
  // where it means something: after taking out the residual, the median disparity error (the
  // matcher's own bias, measured +0.04 / +0.01 / -0.02 px) stays under 0.05 px.
  const double fb = scenes::CameraSpec{}.ir_focal * scenes::CameraSpec{}.ir_baseline;
  double previous_rms = 0.0;
  for (const double z : {0.5, 1.0, 1.5}) {
    const PlaneErrors e = plane_at(z);
    const double model = z * z * 0.08 / fb;
    RecordProperty("median_mm_" + std::to_string(z), std::to_string(1e3 * e.median));
    RecordProperty("rms_mm_" + std::to_string(z), std::to_string(1e3 * e.rms));
    RecordProperty("matcher_bias_px_" + std::to_string(z), std::to_string(e.bias));
    EXPECT_GT(e.valid, 0.99) << z;
    EXPECT_LT(std::abs(e.bias), 0.05) << z;
    EXPECT_LE(e.rms, 2.0 * model) << z;
    EXPECT_GE(e.rms, 0.5 * model) << z;
    EXPECT_GT(e.rms, previous_rms) << z;
    previous_rms = e.rms;
  }
}

TEST_F(ActiveStereoTest, HorizontalResidualBiasesDepthAndVerticalResidualMakesItNoisier) {
  // One plane at 1 m, the residual's parts one at a time. Measured spread about the median:
  // 1.24 mm without a residual; 1.45 mm with a horizontal part of 0.2 px alone (that is the
  // field's own variation over the patch), which moves the median from -0.46 to +5.80 mm; 3.08 mm
  // with the default vertical part alone (the matcher compares rows that do not quite
  // correspond).
  StereoSensorConfig none;
  none.rectification_x = none.rectification_y = 0.0;
  StereoSensorConfig horizontal = none, vertical = none;
  horizontal.rectification_x = 0.2;
  vertical.rectification_y = StereoSensorConfig{}.rectification_y;
  const PlaneErrors e0 = plane_at(1.0, none), ex = plane_at(1.0, horizontal),
                    ey = plane_at(1.0, vertical);
  RecordProperty("spread_mm_none", std::to_string(1e3 * e0.spread));
  RecordProperty("spread_mm_horizontal", std::to_string(1e3 * ex.spread));
  RecordProperty("spread_mm_vertical", std::to_string(1e3 * ey.spread));
  RecordProperty("median_mm_horizontal", std::to_string(1e3 * ex.median));
  // The horizontal part moves the median by its own value and leaves the noise alone...
  EXPECT_LT(std::abs(ex.bias - e0.bias), 0.03);
  EXPECT_GT(std::abs(ex.median - e0.median), 1e-3);
  EXPECT_LT(ex.spread, 1.3 * e0.spread);
  // ... the vertical part raises the noise.
  EXPECT_GT(ey.spread, 1.8 * e0.spread);
}

TEST(ActiveStereo, RectificationResidualIsSmoothFixedPerUnitAndOfTheConfiguredSize) {
  core::geometry::PinholeCamera K;
  K.width = 640;
  K.height = 360;
  K.fx = K.fy = 460.0;
  K.cx = 319.5;
  K.cy = 179.5;
  const RectificationResidual a = rectification_residual(K, 0.05, 0.3, 1);
  ASSERT_EQ(a.dx.size(), 640u * 360u);
  const auto rms = [](const std::vector<float>& f) {
    double sum = 0.0;
    for (float x : f) sum += static_cast<double>(x) * x;
    return std::sqrt(sum / f.size());
  };
  EXPECT_NEAR(rms(a.dx), 0.05, 1e-4);
  EXPECT_NEAR(rms(a.dy), 0.3, 1e-4);
  // Smooth: neighbouring pixels differ by far less than the field's size.
  float step = 0.0f;
  for (int v = 0; v + 1 < K.height; ++v) {
    for (int u = 0; u + 1 < K.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      step =
          std::max({step, std::abs(a.dy[i + 1] - a.dy[i]), std::abs(a.dy[i + K.width] - a.dy[i])});
    }
  }
  EXPECT_LT(step, 0.01f);
  // The same unit has the same field; another unit another.
  const RectificationResidual same = rectification_residual(K, 0.05, 0.3, 1);
  const RectificationResidual other = rectification_residual(K, 0.05, 0.3, 2);
  EXPECT_EQ(a.dx, same.dx);
  EXPECT_EQ(a.dy, same.dy);
  EXPECT_NE(a.dy, other.dy);
  EXPECT_TRUE(rectification_residual(K, 0.0, 0.0, 1).empty());
}

TEST_F(ActiveStereoTest, SameSeedSameBytesForEveryThreadCount) {
  scenes::SceneSpec spec;
  spec.table_size = Eigen::Vector3d(2.0, 2.0, 0.04);
  spec.camera.T_world_cam = look_at({0.0, 0.1, 0.8}, {0.0, 0.0, 0.0});
  SimWorld world(spec);
  const core::geometry::PinholeCamera camera = world.render(false).camera;
  StereoSensorConfig config;
  const StereoFrame a = stereo_depth(world, camera, config, 9);
  for (const int threads : {2, 3}) {
    config.matcher.threads = threads;
    const StereoFrame b = stereo_depth(world, camera, config, 9);
    EXPECT_EQ(a.right.pixels, b.right.pixels) << threads;
    EXPECT_EQ(a.depth.depth, b.depth.depth) << threads;
  }
}

TEST_F(ActiveStereoTest, BoxCastsAnInvalidBandOnTheSideAwayFromTheProjector) {
  // The camera 0.7 m above the table looking down at a 6 x 6 x 15 cm box. The projector sits
  // 2.7 cm along the camera's +x, so the box's shadow falls on the table towards -x (image left).
  scenes::SceneSpec spec;
  spec.table_size = Eigen::Vector3d(2.0, 2.0, 0.04);
  scenes::PlacedObject box;
  box.object.name = "box";
  box.object.shape = scenes::ShapeKind::box;
  box.object.size = Eigen::Vector3d(0.06, 0.06, 0.15);
  box.T_world_object.translation() = Eigen::Vector3d(0.0, 0.0, 0.075);
  spec.objects.push_back(box);
  spec.camera.T_world_cam = look_at({0.0, 0.0, 0.7}, {0.0, 0.0, 0.0});
  SimWorld world(spec);
  const LabeledView ideal = world.render(false);
  const StereoFrame frame = stereo_depth(world, ideal.camera, StereoSensorConfig{}, 3);
  // The box's image columns on the centre row, then bands of 8 px on either side of it.
  const int v = ideal.camera.height / 2;
  int left = ideal.camera.width, right = 0;
  for (int u = 0; u < ideal.camera.width; ++u) {
    if (ideal.object_id[static_cast<std::size_t>(v) * ideal.camera.width + u] == 1) {
      left = std::min(left, u);
      right = std::max(right, u);
    }
  }
  ASSERT_LT(left, right);
  const auto invalid_share = [&](int u0, int u1) {
    int invalid = 0, total = 0;
    for (int row = v - 10; row <= v + 10; ++row) {
      for (int u = u0; u < u1; ++u) {
        ++total;
        invalid +=
            frame.depth.depth[static_cast<std::size_t>(row) * ideal.camera.width + u] == 0.0f;
      }
    }
    return static_cast<double>(invalid) / total;
  };
  const double shadow = invalid_share(left - 10, left - 2),
               lit = invalid_share(right + 3, right + 11);
  // Measured: shadow band 100 % invalid, lit band 0 %.
  RecordProperty("shadow_band_invalid", std::to_string(shadow));
  RecordProperty("lit_band_invalid", std::to_string(lit));
  EXPECT_GT(shadow, 0.8);
  EXPECT_LT(lit, 0.2);
}

TEST_F(ActiveStereoTest, ReflectiveSurfaceLosesMostOfItsDepth) {
  // A box seen from above at 0.7 m, matte and then with its whole surface reflective (half of
  // it losing the pattern, half saturating, as reflective_region assigns per patch). Measured:
  // 1.7 % of the target's pixels missing or off by more than 1 cm when matte, 49.2 % when
  // reflective (semi-global matching still carries some depth into the lost-pattern half).
  scenes::SceneSpec spec;
  spec.table_size = Eigen::Vector3d(2.0, 2.0, 0.04);
  scenes::PlacedObject box;
  box.object.name = "box";
  box.object.shape = scenes::ShapeKind::box;
  box.object.size = Eigen::Vector3d(0.12, 0.12, 0.10);
  box.T_world_object.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
  spec.objects.push_back(box);
  spec.camera.T_world_cam = look_at({0.05, 0.0, 0.7}, {0.0, 0.0, 0.0});
  SimWorld world(spec);
  const LabeledView ideal = world.render(false);
  const auto bad_share = [&](const std::function<int(const Eigen::Vector3d&)>& reflective) {
    const StereoFrame frame =
        stereo_depth(world, ideal.camera, StereoSensorConfig{}, 5, reflective);
    int bad = 0, total = 0;
    for (std::size_t i = 0; i < ideal.object_id.size(); ++i) {
      if (ideal.object_id[i] != 1 || !(ideal.depth.depth[i] > 0.0f)) continue;
      ++total;
      bad += !(frame.depth.depth[i] > 0.0f) ||
             std::abs(frame.depth.depth[i] - ideal.depth.depth[i]) > 0.01;
    }
    return static_cast<double>(bad) / total;
  };
  const double matte = bad_share({});
  const double mirrored = bad_share([](const Eigen::Vector3d& p) { return p.x() < 0.0 ? 1 : 2; });
  RecordProperty("matte_bad", std::to_string(matte));
  RecordProperty("reflective_bad", std::to_string(mirrored));
  EXPECT_LT(matte, 0.1);
  EXPECT_GT(mirrored, 0.3);
  EXPECT_GT(mirrored, 10.0 * matte);
}

TEST(ActiveStereo, PresetsAndValidation) {
  EXPECT_EQ(stereo_preset("d415").width, 1280);
  EXPECT_DOUBLE_EQ(stereo_preset("d435").baseline, 0.050);
  EXPECT_THROW(stereo_preset("kinect"), core::InputError);
  StereoSensorConfig c;
  c.max_depth = 0.1;
  try {
    validate(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), "stereo.max_depth");
  }
  c = StereoSensorConfig{};
  c.rectification_y = -0.1;
  try {
    validate(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), "stereo.rectification_y");
  }
  c = StereoSensorConfig{};
  c.matcher.max_disparity = 8;
  EXPECT_THROW(validate(c), core::InputError);
}

}  // namespace
}  // namespace posetriage::sim
