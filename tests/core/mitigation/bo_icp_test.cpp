#include "core/mitigation/bo_icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::mitigation {
namespace {

constexpr double kDeg = M_PI / 180.0;

// An L-shaped block (two boxes, 16 cm and 12 cm arms, 4 cm thick): no symmetry, so a wrong
// local minimum of ICP shows in ADD-S.
geometry::TriangleMesh l_shape() {
  geometry::TriangleMesh mesh = geometry::make_box({0.16, 0.04, 0.04});
  geometry::TriangleMesh arm = geometry::make_box({0.04, 0.12, 0.04});
  const int offset = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3d& v : arm.vertices)
    mesh.vertices.push_back(v + Eigen::Vector3d(-0.06, 0.08, 0.0));
  for (const Eigen::Vector3i& t : arm.triangles)
    mesh.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  return mesh;
}

// One synthetic bad-initialisation case: a partial view with 1 mm noise, the truth, and plain
// ICP's estimate from a start 90 deg and 15 cm off.
struct Case {
  std::vector<Eigen::Vector3d> dense;  // for ADD-S
  std::unique_ptr<registration::ModelIndex> model;
  Input input;
  Eigen::Isometry3d T_truth;
};

Case make_case(std::uint64_t seed) {
  static const geometry::TriangleMesh mesh = l_shape();
  Case c;
  c.dense = geometry::sample_surface(mesh, 20000, 9).points;
  c.model =
      std::make_unique<registration::ModelIndex>(geometry::sample_surface(mesh, 2048, 3).points);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // The object 0.6 m in front of the camera, turned so that the view shows two or three faces.
  c.T_truth = geometry::pose_from_xyz_rpy(Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.6),
                                          0.6 + 0.3 * u(rng), 0.5 + 0.3 * u(rng), M_PI * u(rng));
  const geometry::PointCloud view = testing::single_view(mesh, c.T_truth);
  // 2048 points of the view with 1 mm noise.
  std::vector<std::size_t> order(view.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (std::size_t i = 0; i < std::min<std::size_t>(2048, order.size()); ++i) {
    c.input.scene.points.push_back(view.points[order[i]] +
                                   Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  // The bad start: 90 deg about a random axis, 15 cm in a random direction, about the object.
  const Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  const Eigen::Vector3d shift = 0.15 * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  Eigen::Isometry3d T_init = c.T_truth;
  T_init.linear() =
      Eigen::AngleAxisd(90.0 * kDeg, axis.normalized()).toRotationMatrix() * c.T_truth.linear();
  T_init.translation() += shift;
  c.input.model = c.model.get();
  c.input.T_scene_model_init = T_init;
  c.input.T_scene_model = icp(*c.model, c.input.scene, T_init, c.input.icp).T_scene_model;
  c.input.up_scene = Eigen::Vector3d(0.0, -0.8, -0.6);
  c.input.attribution = ErrorCase::bad_init;
  return c;
}

double official_score(const Input& input, const Eigen::Isometry3d& T) {
  const metrics::AlignmentMetrics m =
      metrics::alignment_metrics(input.model->tree(), input.scene.points, T, input.metrics);
  return overlap_score(m, input.model->points(), input.scene.points, T);
}

TEST(BoIcp, RecoversFromBadStartsThatPlainIcpCannotFix) {
  // Over a range of views and 90 deg / 15 cm starts, every case where plain ICP ends in a wrong
  // minimum (ADD-S > 2 cm) ends below 5 mm after BO-ICP; enough such cases must occur.
  int plain_failures = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const Case c = make_case(seed);
    const double plain = metrics::adds_error(c.dense, c.input.T_scene_model, c.T_truth);
    if (plain <= 0.02) continue;
    ++plain_failures;
    BoIcpConfig config;
    config.seed = seed;
    const Result r = BoIcp(config).run(c.input, {});
    const double after = metrics::adds_error(c.dense, r.T_scene_model, c.T_truth);
    EXPECT_LT(after, 0.005) << "seed " << seed << ": plain ICP " << plain << " m, " << r.message
                            << ", " << r.evaluations << " runs";
    EXPECT_GE(r.score, official_score(c.input, c.input.T_scene_model)) << "seed " << seed;
    EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(r.evaluations) + 1);
    EXPECT_EQ(r.stop, StopReason::finished) << r.message;
  }
  EXPECT_GE(plain_failures, 5) << "too few cases where plain ICP fails: the test shows nothing";
}

TEST(BoIcp, NamesItsSource) {
  BoIcp bo;
  EXPECT_EQ(bo.name(), "bo_icp");
  EXPECT_EQ(bo.source(), ErrorCase::bad_init);
}

TEST(BoIcp, DeterministicForASeed) {
  const Case c = make_case(2);
  BoIcpConfig config;
  config.target_score = 2.0;
  config.patience = 0;
  config.rotation_samples = 8;
  config.rotation_iterations = 5;
  config.translation_samples = 4;
  config.translation_iterations = 5;
  const Result a = BoIcp(config).run(c.input, {});
  const Result b = BoIcp(config).run(c.input, {});
  // Both stages ran in full: 8 + 5 + 4 + 5 search runs and the final one.
  EXPECT_EQ(a.evaluations, 23);
  EXPECT_EQ(a.trace[22].what, "translation bo 4");
  EXPECT_EQ(a.trace[23].what, "final icp");
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    EXPECT_EQ(a.trace[i].score, b.trace[i].score) << i;
    EXPECT_TRUE(a.trace[i].T_scene_model.isApprox(b.trace[i].T_scene_model, 0.0)) << i;
  }
  EXPECT_TRUE(a.T_scene_model.isApprox(b.T_scene_model, 0.0));
}

TEST(BoIcp, EvaluationBudgetCapsTheIcpRuns) {
  const Case c = make_case(3);
  BoIcpConfig config;
  config.target_score = 2.0;  // never reached and no patience: only the budget stops it
  config.patience = 0;
  for (int budget : {1, 2, 7, 30}) {
    const Result r = BoIcp(config).run(c.input, Budget{budget, 0.0, 0});
    EXPECT_EQ(r.evaluations, budget) << r.message;
    EXPECT_EQ(r.stop, StopReason::evaluations) << r.message;
    EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(budget) + 1);
  }
  // The config's own limit ends the schedule instead.
  config.max_evaluations = 9;
  const Result own = BoIcp(config).run(c.input, Budget{20, 0.0, 0});
  EXPECT_EQ(own.evaluations, 9);
  EXPECT_EQ(own.stop, StopReason::finished);
}

TEST(BoIcp, PatienceEndsAStagnantSearch) {
  const Case c = make_case(3);
  BoIcpConfig config;
  config.target_score = 2.0;
  config.patience = 6;
  config.min_improvement = 10.0;  // no run can gain this much: it stops after exactly 6 runs
  const Result r = BoIcp(config).run(c.input, {});
  EXPECT_EQ(r.stop, StopReason::finished);
  EXPECT_NE(r.message.find("no score gain"), std::string::npos) << r.message;
  EXPECT_EQ(r.evaluations, 6 + 1);
}

TEST(BoIcp, TimeBudgetStopsWithBoundedOverrun) {
  const Case c = make_case(4);
  BoIcpConfig config;
  config.target_score = 2.0;
  config.patience = 0;
  const Result r = BoIcp(config).run(c.input, Budget{0, 0.01, 0});
  EXPECT_EQ(r.stop, StopReason::time) << r.message;
  // Overrun: at most one candidate, one BO step and the final run (each a few ms here).
  EXPECT_LT(r.ms, 10.0 + 250.0);
  EXPECT_GE(r.evaluations, 1);
  EXPECT_LT(r.evaluations, 60);
}

TEST(BoIcp, NeverWorsensTheIncomingEstimate) {
  // Good and bad incoming estimates, tiny budgets included: the result never scores lower.
  for (std::uint64_t seed : {1u, 5u}) {
    Case c = make_case(seed);
    for (const Eigen::Isometry3d& incoming : {c.input.T_scene_model, c.T_truth}) {
      c.input.T_scene_model = incoming;
      const double before = official_score(c.input, incoming);
      for (int budget : {1, 3, 0}) {
        const Result r = BoIcp().run(c.input, Budget{budget, 0.0, 0});
        EXPECT_GE(r.score, before) << "seed " << seed << " budget " << budget;
        EXPECT_NEAR(r.score, official_score(c.input, r.T_scene_model), 1e-12);
        EXPECT_TRUE(r.T_scene_model.linear().isUnitary(1e-9));
      }
    }
  }
}

TEST(BoIcp, MissingModelIsAnInputError) {
  Input input;
  input.scene.points = {{0, 0, 1}, {0, 0.01, 1}, {0.01, 0, 1}};
  EXPECT_THROW(BoIcp().run(input, {}), InputError);
}

TEST(BoIcp, EmptySceneIsNotApplicable) {
  const Case c = make_case(1);
  Input input = c.input;
  input.scene.points.clear();
  const Result r = BoIcp().run(input, {});
  EXPECT_EQ(r.stop, StopReason::not_applicable);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.T_scene_model.isApprox(input.T_scene_model, 0.0));
  EXPECT_EQ(r.evaluations, 0);
  // Non-finite points only: the same.
  input.scene.points.assign(5, Eigen::Vector3d::Constant(std::nan("")));
  EXPECT_EQ(BoIcp().run(input, {}).stop, StopReason::not_applicable);
}

TEST(BoIcp, BadConfigValuesNameTheirKey) {
  const auto key_of = [](BoIcpConfig config) -> std::string {
    try {
      validate(config);
    } catch (const InputError& e) {
      return e.where();
    }
    return "no error";
  };
  EXPECT_EQ(key_of({}), "no error");
  BoIcpConfig c;
  c.rotation_samples = -1;
  EXPECT_EQ(key_of(c), "bo_icp.rotation_samples");
  c = {};
  c.yaw_range = 4.0;
  EXPECT_EQ(key_of(c), "bo_icp.yaw_range");
  c = {};
  c.translation_min_half_extent = 0.0;
  EXPECT_EQ(key_of(c), "bo_icp.translation_min_half_extent");
  c = {};
  c.inner_icp_iterations = 0;
  EXPECT_EQ(key_of(c), "bo_icp.inner_icp_iterations");
  c = {};
  c.refit_every = 0;
  EXPECT_EQ(key_of(c), "bo_icp.refit_every");
  c = {};
  c.xi = -0.1;
  EXPECT_EQ(key_of(c), "bo_icp.xi");
  c = {};
  c.max_seconds = -1.0;
  EXPECT_EQ(key_of(c), "bo_icp.max_seconds");
  c = {};
  c.target_score = std::nan("");
  EXPECT_EQ(key_of(c), "bo_icp.target_score");
  c.target_score = 0.5;
  c.score_model_points = -3;
  EXPECT_THROW(BoIcp{c}, InputError);
}

}  // namespace
}  // namespace posetriage::core::mitigation
