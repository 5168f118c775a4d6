#include "core/geometry/point_blocks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::geometry {
namespace {

double brute_force_sq(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : points) best = std::min(best, (p - q).squaredNorm());
  return best;
}

// Sizes around the leaf and group boundaries (9,000 points: more than 64 groups, whose tests
// take two mask words), clouds from tight to spread out, queries from on
// the cloud to far outside it: the answer is a nearest point (its distance the brute-force one).
class PointBlocksSizes : public ::testing::TestWithParam<std::size_t> {};

TEST_P(PointBlocksSizes, MatchesBruteForce) {
  const std::size_t n = GetParam();
  std::mt19937_64 rng(n);
  std::normal_distribution<double> g(0.0, 1.0);
  for (double spread : {0.001, 0.05, 2.0}) {
    std::vector<Eigen::Vector3d> points;
    for (std::size_t i = 0; i < n; ++i) {
      points.push_back(Eigen::Vector3d(0.3, -0.1, 0.7) +
                       spread * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    const PointBlocks blocks(points);
    ASSERT_EQ(blocks.size(), n);
    for (double reach : {0.0, 0.5 * spread, 10.0 * spread}) {
      for (int k = 0; k < 50; ++k) {
        const Eigen::Vector3d q = points[static_cast<std::size_t>(k) % n] +
                                  reach * Eigen::Vector3d(g(rng), g(rng), g(rng));
        const PointBlocks::Neighbor nb = blocks.nearest(q);
        ASSERT_LT(nb.index, n);
        const double expected = brute_force_sq(points, q);
        EXPECT_NEAR(nb.squared_distance, (points[nb.index] - q).squaredNorm(), 1e-15);
        EXPECT_NEAR(std::sqrt(nb.squared_distance), std::sqrt(expected), 1e-6 * spread)
            << "n " << n << " spread " << spread << " reach " << reach;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, PointBlocksSizes,
                         ::testing::Values(1u, 2u, 15u, 16u, 17u, 127u, 128u, 129u, 2048u, 5000u,
                                           9000u));

TEST(PointBlocks, OrderIsAPermutation) {
  const std::vector<Eigen::Vector3d> points =
      sample_surface(make_box({0.1, 0.2, 0.3}), 777, 1).points;
  const PointBlocks blocks(points);
  std::vector<bool> seen(points.size(), false);
  for (const std::uint32_t i : blocks.order()) {
    ASSERT_LT(i, points.size());
    EXPECT_FALSE(seen[i]);
    seen[i] = true;
  }
  EXPECT_EQ(blocks.order().size(), points.size());
}

TEST(PointBlocks, BoundsOnlySaveWorkAndAWrongOneIsRepaired) {
  const std::vector<Eigen::Vector3d> points =
      sample_surface(make_cylinder(0.04, 0.12), 2048, 2).points;
  const PointBlocks blocks(points);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.03);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d q(g(rng), g(rng), g(rng));
    const double expected = brute_force_sq(points, q);
    // A true bound, an exact one, and one below the nearest distance (wrong).
    for (double bound : {4.0 * expected + 1e-6, expected, 0.25 * expected}) {
      EXPECT_NEAR(std::sqrt(blocks.nearest(q, bound).squared_distance), std::sqrt(expected), 1e-8);
    }
  }
}

TEST(PointBlocks, NearestAllAnswersEveryQueryAtItsIndex) {
  const std::vector<Eigen::Vector3d> points =
      sample_surface(make_box({0.06, 0.16, 0.21}), 2048, 3).points;
  const std::vector<Eigen::Vector3d> queries =
      sample_surface(make_box({0.07, 0.15, 0.23}), 1500, 4).points;
  const PointBlocks blocks(points), query_blocks(queries);
  std::vector<PointBlocks::Neighbor> out;
  blocks.nearest_all(queries, query_blocks.order(), out);
  ASSERT_EQ(out.size(), queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    EXPECT_NEAR(std::sqrt(out[i].squared_distance), std::sqrt(brute_force_sq(points, queries[i])),
                1e-8);
  }
}

TEST(PointBlocks, ReassignedBlocksAnswerAsNewOnes) {
  // One object rebuilt over a large, a small, an empty and a mid-sized cloud (its storage kept
  // from before): the same order and the same answers as blocks built afresh.
  PointBlocks reused;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 0.05);
  for (const std::size_t n :
       {std::size_t{3000}, std::size_t{40}, std::size_t{0}, std::size_t{700}}) {
    std::vector<Eigen::Vector3d> points;
    for (std::size_t i = 0; i < n; ++i) points.emplace_back(g(rng), g(rng), g(rng));
    reused.assign(points);
    const PointBlocks fresh(points);
    ASSERT_EQ(reused.size(), n);
    EXPECT_EQ(reused.order(), fresh.order());
    for (int k = 0; n > 0 && k < 100; ++k) {
      const Eigen::Vector3d q(g(rng), g(rng), g(rng));
      EXPECT_EQ(reused.nearest(q).index, fresh.nearest(q).index) << n << " points";
    }
  }
}

}  // namespace
}  // namespace posetriage::core::geometry
