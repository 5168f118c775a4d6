#include "core/metrics/alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::metrics {
namespace {

double nearest_distance(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& cloud) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : cloud) best = std::min(best, (p - q).norm());
  return best;
}

// The paper's definitions (Sec. III-B), written out directly, O(N M).
AlignmentMetrics brute_force(const std::vector<Eigen::Vector3d>& model_in_scene,
                             const std::vector<Eigen::Vector3d>& scene,
                             const AlignmentMetricsConfig& c) {
  AlignmentMetrics m;
  double inlier_sq = 0.0;
  int inliers = 0;
  for (const auto& pm : model_in_scene) {
    const double d = nearest_distance(pm, scene);
    m.fitness_1 += d < c.fitness_threshold_1;
    m.fitness_2 += d < c.fitness_threshold_2;
    if (d < c.rmse_inlier_threshold) {
      inlier_sq += d * d;
      ++inliers;
    }
    m.d_model_scene += d;
  }
  for (const auto& p : scene) m.d_scene_model += nearest_distance(p, model_in_scene);
  m.fitness_1 /= model_in_scene.size();
  m.fitness_2 /= model_in_scene.size();
  m.rmse_inlier = inliers ? std::sqrt(inlier_sq / inliers) : 0.0;
  m.d_model_scene /= model_in_scene.size();
  m.d_scene_model /= scene.size();
  m.chamfer = m.d_model_scene + m.d_scene_model;
  return m;
}

class AlignmentMetricsRandom : public ::testing::TestWithParam<double> {};

TEST_P(AlignmentMetricsRandom, MatchesTheDefinitions) {
  // Random clouds whose spread (the parameter, m) sweeps all metrics through their range.
  const double spread = GetParam();
  std::mt19937_64 rng(static_cast<std::uint64_t>(spread * 1e6));
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Eigen::Vector3d> model, scene;
    for (int i = 0; i < 400; ++i) model.emplace_back(0.05 * g(rng), 0.05 * g(rng), 0.05 * g(rng));
    for (int i = 0; i < 300; ++i) {
      scene.push_back(model[i] + spread * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    // Place the model by a pose; the scene lives in the placed frame.
    const Eigen::Isometry3d T = geometry::pose_from_xyz_rpy({0.1, -0.3, 0.8}, 0.3, 0.2, -1.0);
    std::vector<Eigen::Vector3d> placed, scene_placed;
    for (const auto& p : model) placed.push_back(T * p);
    for (const auto& p : scene) scene_placed.push_back(T * p);
    const AlignmentMetricsConfig config;
    const AlignmentMetrics expected = brute_force(placed, scene_placed, config);
    const AlignmentMetrics got = alignment_metrics(model, scene_placed, T, config);
    EXPECT_NEAR(got.fitness_1, expected.fitness_1, 1e-12);
    EXPECT_NEAR(got.fitness_2, expected.fitness_2, 1e-12);
    EXPECT_NEAR(got.rmse_inlier, expected.rmse_inlier, 1e-9);
    EXPECT_NEAR(got.d_model_scene, expected.d_model_scene, 1e-9);
    EXPECT_NEAR(got.d_scene_model, expected.d_scene_model, 1e-9);
    EXPECT_NEAR(got.chamfer, expected.chamfer, 1e-9);
    // The form on geometry::PointBlocks gives the same numbers.
    const AlignmentMetrics blocks =
        alignment_metrics(geometry::PointBlocks(model), scene_placed, T, config);
    EXPECT_NEAR(blocks.fitness_1, expected.fitness_1, 1e-12);
    EXPECT_NEAR(blocks.fitness_2, expected.fitness_2, 1e-12);
    EXPECT_NEAR(blocks.rmse_inlier, expected.rmse_inlier, 1e-9);
    EXPECT_NEAR(blocks.d_model_scene, expected.d_model_scene, 1e-9);
    EXPECT_NEAR(blocks.d_scene_model, expected.d_scene_model, 1e-9);
    EXPECT_NEAR(blocks.chamfer, expected.chamfer, 1e-9);
  }
}

// The kd-tree form (the reference: how the metrics were computed before geometry::PointBlocks) and
// the geometry::PointBlocks form on what the pipeline sees: a 2,048-point model, a single view of
// it with 1 mm noise, estimates from exact to 5 cm / 40 degrees off. Same numbers within 1e-9 m.
TEST(AlignmentMetrics, PointBlocksFormEqualsTheKdTreeForm) {
  const geometry::TriangleMesh box = geometry::make_box({0.06, 0.158, 0.21});
  const std::vector<Eigen::Vector3d> model = geometry::sample_surface(box, 2048, 1).points;
  const geometry::PointBlocks model_blocks(model);
  const geometry::KdTree model_tree(model);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Isometry3d T_truth =
        geometry::pose_from_xyz_rpy({0.05 * g(rng), 0.05 * g(rng), 0.6}, g(rng), g(rng), g(rng));
    // The camera-facing half of a fresh sample (a partial view), with noise.
    std::vector<Eigen::Vector3d> scene;
    for (const auto& p : geometry::sample_surface(box, 4000, 100 + trial).points) {
      const Eigen::Vector3d q = T_truth * p;
      if ((q - T_truth.translation()).dot(q) < 0.0) {
        scene.push_back(q + 0.001 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
      }
    }
    const double off = trial / 11.0;
    const Eigen::Isometry3d T =
        T_truth * geometry::pose_from_axis_angle(
                      {g(rng), g(rng), g(rng)}, off * 0.7,
                      off * 0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
    const AlignmentMetrics want = alignment_metrics(model_tree, scene, T);
    const AlignmentMetrics got = alignment_metrics(model_blocks, scene, T);
    EXPECT_EQ(got.fitness_1, want.fitness_1);
    EXPECT_EQ(got.fitness_2, want.fitness_2);
    EXPECT_NEAR(got.rmse_inlier, want.rmse_inlier, 1e-9);
    EXPECT_NEAR(got.d_model_scene, want.d_model_scene, 1e-9);
    EXPECT_NEAR(got.d_scene_model, want.d_scene_model, 1e-9);
    EXPECT_NEAR(got.chamfer, want.chamfer, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Spreads, AlignmentMetricsRandom,
                         ::testing::Values(0.0005, 0.003, 0.008, 0.015, 0.04));

TEST(AlignmentMetrics, KnownAnswers) {
  // Model: two points; scene: one point 5 mm from the first, the second 3 cm away.
  const std::vector<Eigen::Vector3d> model = {{0, 0, 0}, {0.035, 0, 0}};
  const std::vector<Eigen::Vector3d> scene = {{0.005, 0, 0}};
  const AlignmentMetricsConfig config{0.01, 0.02, 0.006};
  const AlignmentMetrics m = alignment_metrics(model, scene, Eigen::Isometry3d::Identity(), config);
  EXPECT_DOUBLE_EQ(m.fitness_1, 0.5);
  EXPECT_DOUBLE_EQ(m.fitness_2, 0.5);
  EXPECT_NEAR(m.rmse_inlier, 0.005, 1e-15);
  EXPECT_NEAR(m.d_model_scene, (0.005 + 0.030) / 2, 1e-15);
  EXPECT_NEAR(m.d_scene_model, 0.005, 1e-15);
  EXPECT_NEAR(m.chamfer, 0.0175 + 0.005, 1e-15);
  // Thresholds are strict: a point exactly at tau is not an inlier.
  const AlignmentMetrics at = alignment_metrics(model, scene, Eigen::Isometry3d::Identity(),
                                                AlignmentMetricsConfig{0.005, 0.02, 0.005});
  EXPECT_LT(at.fitness_1, 0.5);
  EXPECT_EQ(at.rmse_inlier, 0.0);
}

TEST(AlignmentMetrics, PerfectAlignmentIsPerfect) {
  std::vector<Eigen::Vector3d> model;
  for (int i = 0; i < 100; ++i) model.emplace_back(0.001 * i, std::sin(i), 0.0);
  const Eigen::Isometry3d T = geometry::pose_from_xyz_rpy({1, 2, 3}, 0.1, 0.2, 0.3);
  std::vector<Eigen::Vector3d> scene;
  for (const auto& p : model) scene.push_back(T * p);
  const AlignmentMetrics m = alignment_metrics(model, scene, T);
  EXPECT_DOUBLE_EQ(m.fitness_1, 1.0);
  EXPECT_LT(m.rmse_inlier, 1e-12);
  EXPECT_LT(m.chamfer, 1e-12);
}

}  // namespace
}  // namespace posetriage::core::metrics
