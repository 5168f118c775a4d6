#include "sim/depth_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace posetriage::sim {
namespace {

// A flat wall facing the camera at distance z: incidence angle 0 everywhere.
core::geometry::DepthImage wall(const core::geometry::PinholeCamera& K, float z) {
  core::geometry::DepthImage d;
  d.width = K.width;
  d.height = K.height;
  d.depth.assign(static_cast<std::size_t>(K.width) * K.height, z);
  return d;
}

DepthSensorConfig only(bool DepthSensorConfig::*stage) {
  DepthSensorConfig c;
  c.lateral_noise = c.axial_noise = c.quantization = c.flying_pixels = c.dropout = false;
  c.*stage = true;
  return c;
}

TEST(DepthSensor, AxialNoiseOnAFlatTargetAt1mMatchesTheFormula) {
  const core::geometry::PinholeCamera K;
  const core::geometry::DepthImage ideal = wall(K, 1.0f);
  const core::geometry::DepthImage noisy = apply_depth_sensor(
      ideal, K, nullptr, Eigen::Isometry3d::Identity(), only(&DepthSensorConfig::axial_noise), 3);
  // Central pixels (the estimated normal is exact there, theta ~ 0 for a fronto-parallel wall
  // only at the centre; use the formula at each pixel's true angle).
  double sum = 0.0, sum_sq = 0.0, expected_sq = 0.0;
  int n = 0;
  for (int v = 100; v < 380; ++v) {
    for (int u = 100; u < 540; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      const double e = noisy.depth[i] - 1.0;
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double theta = std::acos(1.0 / ray.norm());
      sum += e;
      sum_sq += e * e;
      expected_sq += std::pow(axial_sigma(1.0, theta), 2);
      ++n;
    }
  }
  const double sigma = std::sqrt(sum_sq / n - std::pow(sum / n, 2));
  const double expected = std::sqrt(expected_sq / n);
  EXPECT_NEAR(expected, 0.0012 + 0.0019 * 0.36, 0.0002);  // sigma_z(1 m, ~0) = 1.88 mm
  EXPECT_NEAR(sigma, expected, 0.2 * expected);
  EXPECT_NEAR(sum / n, 0.0, 0.0001);
}

TEST(DepthSensor, QuantisationPutsDisparityOnTheSubpixelGrid) {
  const core::geometry::PinholeCamera K;
  const DepthSensorConfig c = only(&DepthSensorConfig::quantization);
  for (float z : {0.5f, 0.8f, 1.3f, 2.0f}) {
    const core::geometry::DepthImage q =
        apply_depth_sensor(wall(K, z), K, nullptr, Eigen::Isometry3d::Identity(), c, 1);
    const double d = K.fx * c.baseline / q.depth[1000];
    EXPECT_NEAR(d / c.subpixel, std::round(d / c.subpixel), 1e-3);
    // The depth error is at most half a disparity step: z^2 / (f b) * subpixel / 2.
    EXPECT_LE(std::abs(q.depth[1000] - z), z * z / (K.fx * c.baseline) * c.subpixel / 2 * 1.01);
  }
}

TEST(DepthSensor, DropoutRemovesOutOfRangeAndGrazingPixels) {
  const core::geometry::PinholeCamera K;
  DepthSensorConfig c = only(&DepthSensorConfig::dropout);
  c.dropout_base = 0.0;
  EXPECT_EQ(apply_depth_sensor(wall(K, 0.1f), K, nullptr, Eigen::Isometry3d::Identity(), c, 1)
                .depth[5000],
            0.0f);
  EXPECT_EQ(apply_depth_sensor(wall(K, 5.0f), K, nullptr, Eigen::Isometry3d::Identity(), c, 1)
                .depth[5000],
            0.0f);
  EXPECT_EQ(apply_depth_sensor(wall(K, 1.0f), K, nullptr, Eigen::Isometry3d::Identity(), c, 1)
                .depth[5000],
            1.0f);
}

TEST(DepthSensor, GrazingSurfacesDropOutFarMoreThanFrontalOnes) {
  // A floor seen at about 80 degrees incidence against a wall seen head-on.
  const core::geometry::PinholeCamera K;
  core::geometry::DepthImage floor = wall(K, 1.0f);
  const double tilt = 80.0 * M_PI / 180.0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      // Plane through (0, 0, 1) with normal (0, -sin t, -cos t)... z = 1 / (1 + tan(t) (v - cy) /
      // fy).
      const double denom = 1.0 + std::tan(tilt) * (v - K.cy) / K.fy;
      floor.depth[static_cast<std::size_t>(v) * K.width + u] =
          denom > 0.2 ? static_cast<float>(1.0 / denom) : 0.0f;
    }
  }
  DepthSensorConfig c = only(&DepthSensorConfig::dropout);
  c.max_range = 5.0;
  const auto missing = [&](const core::geometry::DepthImage& in) {
    const core::geometry::DepthImage out =
        apply_depth_sensor(in, K, nullptr, Eigen::Isometry3d::Identity(), c, 2);
    int lost = 0, total = 0;
    for (int v = 200; v < 280; ++v) {
      for (int u = 200; u < 440; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
        if (in.depth[i] > 0.0f) {
          ++total;
          lost += out.depth[i] == 0.0f;
        }
      }
    }
    return static_cast<double>(lost) / total;
  };
  EXPECT_LT(missing(wall(K, 1.0f)), 0.01);
  EXPECT_GT(missing(floor), 0.2);
}

TEST(DepthSensor, LateralAndAxialFormulasKnownAnswers) {
  EXPECT_NEAR(lateral_sigma(0.0), 0.8, 1e-12);
  EXPECT_NEAR(lateral_sigma(M_PI / 4), 0.8 + 0.035, 1e-12);  // theta / (pi/2 - theta) = 1
  EXPECT_NEAR(axial_sigma(0.4, 0.0), 0.0012, 1e-12);
  EXPECT_NEAR(axial_sigma(1.0, M_PI / 4), 0.0012 + 0.0019 * 0.36 + 0.0001, 1e-12);
  EXPECT_GT(axial_sigma(1.0, 1.4), axial_sigma(1.0, 1.0));
}

TEST(DepthSensor, StereoShadowDropsWhatTheProjectorCannotSee) {
  // A near plate in the middle of a far wall; the projector 5 cm to the right sees the wall
  // behind the plate's right edge... the camera's pixels whose points the plate hides from the
  // projector are dropped.
  const core::geometry::PinholeCamera K;
  core::geometry::DepthImage ideal = wall(K, 1.0f);
  for (int v = 200; v < 280; ++v) {
    for (int u = 280; u < 360; ++u) ideal.depth[static_cast<std::size_t>(v) * K.width + u] = 0.5f;
  }
  Eigen::Isometry3d T_cam_projector = Eigen::Isometry3d::Identity();
  T_cam_projector.translation().x() = 0.05;
  // The projector's view of the same scene: the plate shifts left by f b (1/z_plate) in pixels.
  core::geometry::DepthImage projector = wall(K, 1.0f);
  const int shift = static_cast<int>(std::round(K.fx * 0.05 / 0.5));
  for (int v = 200; v < 280; ++v) {
    for (int u = 280 - shift; u < 360 - shift; ++u)
      projector.depth[static_cast<std::size_t>(v) * K.width + u] = 0.5f;
  }
  DepthSensorConfig c = only(&DepthSensorConfig::dropout);
  c.dropout_base = 0.0;
  c.stereo_shadow = true;
  const core::geometry::DepthImage out =
      apply_depth_sensor(ideal, K, &projector, T_cam_projector, c, 1);
  // Wall pixels just left of the plate are in its shadow; far from it they are not.
  int shadowed = 0;
  for (int u = 250; u < 280; ++u)
    shadowed += out.depth[static_cast<std::size_t>(240) * K.width + u] == 0.0f;
  EXPECT_GT(shadowed, 15);
  EXPECT_GT(out.depth[static_cast<std::size_t>(240) * K.width + 100], 0.0f);
  EXPECT_GT(out.depth[static_cast<std::size_t>(240) * K.width + 320], 0.0f);  // the plate itself
}

TEST(DepthSensor, SameSeedSameBytesOtherSeedDiffers) {
  const core::geometry::PinholeCamera K;
  const core::geometry::DepthImage ideal = wall(K, 0.8f);
  const DepthSensorConfig c;
  const auto a = apply_depth_sensor(ideal, K, nullptr, Eigen::Isometry3d::Identity(), c, 5);
  const auto b = apply_depth_sensor(ideal, K, nullptr, Eigen::Isometry3d::Identity(), c, 5);
  const auto d = apply_depth_sensor(ideal, K, nullptr, Eigen::Isometry3d::Identity(), c, 6);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_NE(a.depth, d.depth);
}

TEST(DepthSensor, InvalidParametersNameTheKey) {
  DepthSensorConfig c;
  c.min_range = 2.0;
  c.max_range = 1.0;
  try {
    validate(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), "sensor.max_range");
  }
  c = DepthSensorConfig{};
  c.subpixel = -1.0;
  EXPECT_THROW(validate(c), core::InputError);
  c = DepthSensorConfig{};
  c.flying_probability = 1.5;
  EXPECT_THROW(validate(c), core::InputError);
}

}  // namespace
}  // namespace posetriage::sim
