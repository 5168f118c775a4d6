// The point-set diameter: known answers, and bit-for-bit agreement with comparing every pair.

#include "core/geometry/diameter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::geometry {
namespace {

// The largest distance over every pair, the definition itself.
double brute_force_diameter(const std::vector<Eigen::Vector3d>& points) {
  double best = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j)
      best = std::max(best, (points[i] - points[j]).squaredNorm());
  }
  return std::sqrt(best);
}

TEST(Diameter, SmallSetsHaveTheirKnownDiameter) {
  EXPECT_DOUBLE_EQ(point_set_diameter({{0, 0, 0}, {0.1, 0, 0}, {0.3, 0.4, 0}}), 0.5);
  EXPECT_EQ(point_set_diameter({{1, 2, 3}}), 0.0);
  EXPECT_EQ(point_set_diameter({}), 0.0);
  EXPECT_EQ(point_set_diameter({{1, 2, 3}, {1, 2, 3}}), 0.0);
}

// A box's model cloud spans its space diagonal, up to how close the samples come to the corners.
TEST(Diameter, BoxModelCloudSpansTheSpaceDiagonal) {
  const Eigen::Vector3d extent(0.06, 0.1, 0.16);
  const std::vector<Eigen::Vector3d> points = sample_surface(make_box(extent), 2048, 4).points;
  const double d = point_set_diameter(points);
  EXPECT_LE(d, extent.norm() + 1e-12);
  EXPECT_GE(d, 0.95 * extent.norm());
  EXPECT_EQ(d, brute_force_diameter(points));
}

// Equal to the brute-force value exactly, for clouds of several shapes and sizes.
TEST(Diameter, EqualsBruteForceExactly) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const int n : {2, 3, 17, 500, 2048}) {
    for (const double stretch : {1.0, 0.1}) {
      std::vector<Eigen::Vector3d> points;
      for (int i = 0; i < n; ++i)
        points.emplace_back(0.1 * g(rng), 0.05 * g(rng), stretch * g(rng));
      EXPECT_EQ(point_set_diameter(points), brute_force_diameter(points)) << n << " points";
    }
  }
  // Every point on one sphere: the bound prunes nothing and still agrees.
  std::vector<Eigen::Vector3d> sphere;
  for (int i = 0; i < 400; ++i)
    sphere.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * 0.05);
  EXPECT_EQ(point_set_diameter(sphere), brute_force_diameter(sphere));
}

// The model index keeps the value computed once, the same as training's from the same points.
TEST(Diameter, ModelIndexHoldsTheDiameterOfItsPoints) {
  const Eigen::Vector3d extent(0.05, 0.07, 0.12);
  const std::vector<Eigen::Vector3d> points = sample_surface(make_box(extent), 2048, 9).points;
  const registration::ModelIndex index(points);
  EXPECT_EQ(index.diameter(), point_set_diameter(points));
  EXPECT_EQ(index.diameter(), brute_force_diameter(index.points()));
  EXPECT_NEAR(index.diameter(), extent.norm(), 0.05 * extent.norm());
}

}  // namespace
}  // namespace posetriage::core::geometry
