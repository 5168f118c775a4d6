#include "core/registration/icp_pairs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::registration {
namespace {

// The correspondence pass as it was before the single-precision local frames: every scene
// point placed by the float transform, ModelIndex::nearest, the pair summed in double.
PairSums reference_pass(const ModelIndex& model, const IcpScene& scene,
                        const Eigen::Isometry3d& T_scene_model, double max_sq) {
  const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
  const Eigen::Vector3d& model_centre = model.local_grid().centre;
  PairSums sums;
  for (const Eigen::Vector3d& s : scene.points()) {
    const ModelIndex::Match match = model.nearest(T_model_scene * s);
    if (match.squared_distance <= max_sq) {
      sums.add(match.point - model_centre, s - scene.centre(), match.squared_distance);
    }
  }
  return sums;
}

struct Problem {
  geometry::PointCloud model, scene;
  Eigen::Isometry3d T_truth, T_start;
};

// A box seen whole with 1 mm noise, `count` scene points, the start `angle` rad off, plus a few
// points far out of the grid.
Problem make_problem(std::size_t count, double angle, std::uint64_t seed) {
  const geometry::TriangleMesh box = geometry::make_box({0.06, 0.158, 0.21});
  Problem p;
  p.model = geometry::sample_surface(box, 2048, 1);
  p.T_truth = geometry::pose_from_xyz_rpy({0.05, -0.02, 0.6}, 0.4, -1.1, 2.0);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.001);
  for (const auto& q : geometry::sample_surface(box, count, seed + 10).points) {
    p.scene.points.push_back(p.T_truth * q + Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  if (count > 8) {
    for (int k = 0; k < 3; ++k)
      p.scene.points[static_cast<std::size_t>(k)] += Eigen::Vector3d(0.4, -0.3, 0.2);
  }
  p.T_start =
      p.T_truth * geometry::pose_from_axis_angle({1.0, 2.0, -0.5}, angle, {0.01, -0.015, 0.008});
  return p;
}

void expect_equal(const PairSums& a, const PairSums& b) {
  EXPECT_EQ(a.count, b.count);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.sum_m[i], b.sum_m[i]);
    EXPECT_EQ(a.sum_s[i], b.sum_s[i]);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(a.sum_m_sT(i, j), b.sum_m_sT(i, j));
  }
  EXPECT_EQ(a.sum_squared_distance, b.sum_squared_distance);
}

// Scene sizes that leave every remainder of the four-point groups, and more than one block of
// single-precision partial sums.
class IcpPairsSizes : public ::testing::TestWithParam<std::size_t> {};

// One model index for every case (its build dominates the tests' time).
const ModelIndex& box_index() {
  static const ModelIndex index(make_problem(1, 0.0, 1).model.points);
  return index;
}

TEST_P(IcpPairsSizes, SimdAndScalarPathsAreEqual) {
  const ModelIndex& index = box_index();
  for (double angle : {0.0, 0.2, 0.6}) {
    const Problem p = make_problem(GetParam(), angle, 3);
    const IcpScene scene(p.scene, 0.0);
    for (double reach : {0.002, 0.05}) {
      const PairSums simd =
          pair_scene_to_model(index.local_grid(), scene, p.T_start, reach * reach, PairPath::simd);
      const PairSums scalar = pair_scene_to_model(index.local_grid(), scene, p.T_start,
                                                  reach * reach, PairPath::scalar);
      expect_equal(simd, scalar);
    }
  }
}

TEST_P(IcpPairsSizes, MatchesThePerPointReference) {
  const ModelIndex& index = box_index();
  for (double angle : {0.0, 0.2, 0.6}) {
    const Problem p = make_problem(GetParam(), angle, 4);
    const IcpScene scene(p.scene, 0.0);
    for (double reach : {0.01, 0.05}) {
      const PairSums got = pair_scene_to_model(index.local_grid(), scene, p.T_start, reach * reach);
      const PairSums want = reference_pass(index, scene, p.T_start, reach * reach);
      // The same pairs up to a rounding at a cell boundary or at the reach: sums agree to
      // single precision.
      EXPECT_NEAR(static_cast<double>(got.count), static_cast<double>(want.count),
                  0.002 * want.count + 1.0);
      if (want.count < 50) continue;  // a fit of a few pairs is too sensitive to compare
      const double n = static_cast<double>(want.count);
      EXPECT_NEAR(got.rmse(), want.rmse(), 2e-5 + 1e-3 * want.rmse());
      EXPECT_LT((got.sum_m - want.sum_m).norm() / n, 2e-5);
      EXPECT_LT((got.sum_s - want.sum_s).norm() / n, 2e-5);
      EXPECT_LT((got.sum_m_sT - want.sum_m_sT).norm() / n, 2e-6);
      const Eigen::Isometry3d Tg = got.fit(index.local_grid().centre, scene.centre());
      const Eigen::Isometry3d Tw = want.fit(index.local_grid().centre, scene.centre());
      const geometry::PoseDelta d = geometry::pose_delta(Tg, Tw);
      EXPECT_LT(d.translation, 2e-5);
      EXPECT_LT(d.angle, 2e-4);
    }
  }
}

// Far and huge points (as IcpScene keeps them) stay out of the sums on both paths.
TEST(IcpPairs, FarPointsPairWithNothingOnEitherPath) {
  const ModelIndex& index = box_index();
  Problem p = make_problem(200, 0.1, 5);
  p.scene.points.emplace_back(1e8, 0.0, 0.0);
  p.scene.points.emplace_back(0.0, -3e38, 1e30);
  const IcpScene scene(p.scene, 0.0);
  for (PairPath path : {PairPath::simd, PairPath::scalar}) {
    const PairSums sums =
        pair_scene_to_model(index.local_grid(), scene, p.T_start, 0.05 * 0.05, path);
    EXPECT_LE(sums.count, 200u - 3u);
    EXPECT_GT(sums.count, 150u);
    EXPECT_TRUE(sums.sum_m_sT.allFinite() && std::isfinite(sums.sum_squared_distance));
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, IcpPairsSizes,
                         ::testing::Values(1u, 3u, 4u, 5u, 63u, 64u, 65u, 1023u, 2048u));

TEST(PairSums, FitRecoversAKnownTransformFromExactPairs) {
  const Eigen::Isometry3d T = geometry::pose_from_xyz_rpy({0.3, -0.2, 0.9}, 2.5, 0.7, -1.2);
  const Eigen::Vector3d model_centre(0.01, 0.02, -0.03), scene_centre(0.3, -0.1, 0.8);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 0.05);
  PairSums sums;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d m(g(rng), g(rng), g(rng));
    sums.add(m - model_centre, T * m - scene_centre, 0.0);
  }
  const geometry::PoseDelta d = geometry::pose_delta(sums.fit(model_centre, scene_centre), T);
  EXPECT_LT(d.translation, 1e-12);
  EXPECT_LT(d.angle, 1e-12);
  EXPECT_EQ(sums.rmse(), 0.0);
}

}  // namespace
}  // namespace posetriage::core::registration
