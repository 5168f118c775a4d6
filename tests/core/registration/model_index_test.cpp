#include "core/registration/model_index.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/mesh_io.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::registration {
namespace {

// Queries near the surface against brute force: the answer's distance is the true distance to
// the returned point, at most one cell diagonal above the nearest distance, and exact for at
// least `min_exact` of the queries, with a mean excess far below the bound.
void check_against_brute_force(const geometry::TriangleMesh& mesh, double resolution,
                               double min_exact) {
  const std::vector<Eigen::Vector3d> model = geometry::sample_surface(mesh, 2048, 1).points;
  ModelIndexConfig config;
  config.grid_resolution = resolution;
  const ModelIndex index(model, config);
  const std::vector<Eigen::Vector3d> surface = geometry::sample_surface(mesh, 1500, 2).points;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (double spread : {0.001, 0.003, 0.008}) {
    int exact = 0;
    double excess_sum = 0.0;
    for (const auto& s : surface) {
      const Eigen::Vector3d q = s + spread * Eigen::Vector3d(g(rng), g(rng), g(rng));
      double best = std::numeric_limits<double>::infinity();
      for (const auto& p : model) best = std::min(best, (p - q).norm());
      const ModelIndex::Match m = index.nearest(q);
      ASSERT_LT(m.index, model.size());
      const double d = std::sqrt(m.squared_distance);
      EXPECT_NEAR(d, (model[m.index] - q).norm(), 1e-6);
      EXPECT_LE(d - best, std::sqrt(3.0) * index.resolution() + 1e-6);
      exact += d - best < 1e-6;
      excess_sum += d - best;
    }
    EXPECT_GE(exact, min_exact * surface.size())
        << "spread " << spread << ", resolution " << resolution;
    // The misses are near-ties: on average far below the bound.
    EXPECT_LT(excess_sum / surface.size(), 0.02 * index.resolution()) << "spread " << spread;
  }
}

TEST(ModelIndex, BoxMatchesBruteForce) {
  check_against_brute_force(geometry::make_box({0.06, 0.158, 0.21}), 0.003, 0.98);
}

TEST(ModelIndex, CoarseGridStillWithinBound) {
  check_against_brute_force(geometry::make_cylinder(0.05, 0.14), 0.006, 0.9);
}

TEST(ModelIndex, YcbMeshMatchesBruteForce) {
  // Needs ../shared/ycb.
  check_against_brute_force(io::load_mesh(testing::ycb_mesh_path("010_potted_meat_can")), 0.003,
                            0.975);
}

TEST(ModelIndex, CellBudgetCoarsensTheGrid) {
  const std::vector<Eigen::Vector3d> model =
      geometry::sample_surface(geometry::make_box({0.2, 0.2, 0.2}), 500, 1).points;
  ModelIndexConfig config;
  config.grid_resolution = 0.001;
  config.max_grid_cells = 20000;
  const ModelIndex index(model, config);
  EXPECT_LE(index.cell_count(), 20000u);
  EXPECT_GT(index.resolution(), 0.001);
  // Far outside the grid (up to where float coordinates overflow) the answer is still a model
  // point, near the truth: every model point is almost equally far from there.
  for (const Eigen::Vector3d& far :
       {Eigen::Vector3d(2.0, -1.0, 0.5), Eigen::Vector3d(1e7, 0, 0),
        Eigen::Vector3d(-1e8, 3e8, -1e8), Eigen::Vector3d(0, 0, 1e39)}) {
    const ModelIndex::Match m = index.nearest(far);
    ASSERT_LT(m.index, model.size());
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : model) best = std::min(best, (p - far).norm());
    EXPECT_LT((model[m.index] - far).norm() - best, 0.4) << far.transpose();
  }
}

TEST(ModelIndex, SinglePointModel) {
  const ModelIndex index({Eigen::Vector3d(0.1, 0.2, 0.3)});
  const ModelIndex::Match m = index.nearest(Eigen::Vector3d(0.1, 0.2, 0.4));
  EXPECT_EQ(m.index, 0u);
  EXPECT_NEAR(m.squared_distance, 0.01, 1e-7);
}

}  // namespace
}  // namespace posetriage::core::registration
