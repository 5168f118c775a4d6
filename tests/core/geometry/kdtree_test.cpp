#include "core/geometry/kdtree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace posetriage::core::geometry {
namespace {

TEST(KdTree, MatchesBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  const KdTree tree(points);
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d query(2 * u(rng), 2 * u(rng), 2 * u(rng));
    std::vector<std::pair<double, std::size_t>> all;
    for (std::size_t i = 0; i < points.size(); ++i)
      all.emplace_back((points[i] - query).squaredNorm(), i);
    std::sort(all.begin(), all.end());
    const KdTree::Neighbor n = tree.nearest(query);
    EXPECT_EQ(n.index, all[0].second);
    EXPECT_DOUBLE_EQ(n.squared_distance, all[0].first);
    const auto knn = tree.knn(query, 5);
    ASSERT_EQ(knn.size(), 5u);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(knn[k].index, all[k].second);
  }
  EXPECT_EQ(tree.knn(points[0], 5000).size(), points.size());
}

}  // namespace
}  // namespace posetriage::core::geometry
