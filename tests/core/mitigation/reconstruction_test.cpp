// The reconstruction mitigation's rounds, budget and failure report, with a small untrained
// network (what is tested is the loop around it, not what it learned), and the data-seeded ICP
// starts it and next-best-view share.

#include "core/mitigation/reconstruction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "tests/support/small_reconstructor.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::mitigation {
namespace {

learning::Architecture small() { return testing::small_reconstructor(); }

struct Scene {
  std::unique_ptr<registration::ModelIndex> model;
  Input input;
};

// A 6 x 10 x 14 cm box 50 cm in front of the camera, seen from one side; the hypothesis is
// 3 cm and 20 degrees off, the estimate 1 cm off.
Scene box_scene() {
  Scene s;
  const geometry::TriangleMesh mesh = geometry::make_box(Eigen::Vector3d(0.06, 0.10, 0.14));
  s.model =
      std::make_unique<registration::ModelIndex>(geometry::sample_surface(mesh, 2000, 1).points);
  Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
  T_true.linear() =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  T_true.translation() = Eigen::Vector3d(0.01, -0.02, 0.5);
  s.input.model = s.model.get();
  s.input.scene = testing::single_view(mesh, T_true);
  s.input.up_scene = Eigen::Vector3d(0, -1, 0);
  s.input.T_scene_model_init = T_true;
  s.input.T_scene_model_init.translation() += Eigen::Vector3d(0.03, 0, 0);
  s.input.T_scene_model_init.linear() =
      Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()).toRotationMatrix() * T_true.linear();
  s.input.T_scene_model = T_true;
  s.input.T_scene_model.translation() += Eigen::Vector3d(0, 0.01, 0);
  return s;
}

std::shared_ptr<const learning::Reconstructor> network() {
  return std::make_shared<const learning::Reconstructor>(small(), 128, 64, 1);
}

TEST(Reconstruction, RunsTheConfiguredRoundsEachConditionedOnTheLastEstimate) {
  const Scene s = box_scene();
  ASSERT_GT(s.input.scene.size(), 500u);
  ReconstructionConfig config;
  config.rounds = 3;
  config.converged_translation = 0.0;  // never converged: every round runs
  config.converged_rotation = 0.0;
  Reconstruction r(network(), config);
  const Result out = r.run(s.input, {});
  EXPECT_EQ(out.stop, StopReason::finished) << out.message;
  EXPECT_EQ(out.evaluations, 3);
  ASSERT_EQ(out.trace.size(), 6u);
  EXPECT_EQ(out.trace[0].what, "reconstruct 1");
  EXPECT_EQ(out.trace[5].what, "icp 3");
  // The first round is conditioned on the hypothesis, every later one on the previous estimate.
  EXPECT_TRUE(out.trace[0].T_scene_model.isApprox(s.input.T_scene_model_init));
  EXPECT_TRUE(out.trace[2].T_scene_model.isApprox(out.trace[1].T_scene_model));
  EXPECT_TRUE(out.trace[4].T_scene_model.isApprox(out.trace[3].T_scene_model));
  EXPECT_TRUE(out.T_scene_model.isApprox(out.trace[5].T_scene_model));
  EXPECT_EQ(out.scene.size(), s.input.scene.size());  // every scene point is moved, none lost
}

TEST(Reconstruction, StartsFromTheEstimateWhenConfigured) {
  const Scene s = box_scene();
  ReconstructionConfig config;
  config.start = ReconstructionStart::estimate;
  Reconstruction r(network(), config);
  const Result out = r.run(s.input, {});
  ASSERT_EQ(out.trace.size(), 2u);
  EXPECT_TRUE(out.trace[0].T_scene_model.isApprox(s.input.T_scene_model));
}

TEST(Reconstruction, LaterRoundsStopAtTheBudget) {
  const Scene s = box_scene();
  ReconstructionConfig config;
  config.rounds = 5;
  config.converged_translation = 0.0;
  config.converged_rotation = 0.0;
  Reconstruction r(network(), config);
  Budget budget;
  budget.max_evaluations = 2;
  const Result out = r.run(s.input, budget);
  EXPECT_EQ(out.stop, StopReason::evaluations);
  EXPECT_EQ(out.evaluations, 2);
  budget.max_evaluations = 1;  // the first round runs whatever the budget
  EXPECT_EQ(r.run(s.input, budget).evaluations, 1);
}

TEST(Reconstruction, ConvergedRoundsStopEarly) {
  const Scene s = box_scene();
  ReconstructionConfig config;
  config.rounds = 10;
  config.converged_translation = 1.0;  // any move counts as converged after the second round
  config.converged_rotation = 10.0;
  Reconstruction r(network(), config);
  EXPECT_EQ(r.run(s.input, {}).evaluations, 2);
}

TEST(Reconstruction, ReportsFailureAndKeepsTheEstimateWhenTheFitStaysFar) {
  const Scene s = box_scene();
  ReconstructionConfig config;
  config.max_scene_distance = 1e-9;  // no fit is this close
  Reconstruction r(network(), config);
  const Result out = r.run(s.input, {});
  EXPECT_EQ(out.stop, StopReason::failed);
  EXPECT_NE(out.message.find("max_scene_distance"), std::string::npos) << out.message;
  EXPECT_TRUE(out.T_scene_model.isApprox(s.input.T_scene_model));
}

TEST(Reconstruction, DataStartsAreTried) {
  const Scene s = box_scene();
  ReconstructionConfig config;
  config.data_starts = true;
  config.yaw_starts = 4;
  Reconstruction with(network(), config);
  // One reconstruction, ICP from the prior, 4 centroid starts, the estimate and the hypothesis:
  // the result is at least as good as the prior's alone by the objective on the same cloud.
  const Result a = with.run(s.input, {});
  config.data_starts = false;
  Reconstruction without(network(), config);
  const Result b = without.run(s.input, {});
  EXPECT_GE(a.score, b.score - 1e-9);
}

TEST(Reconstruction, RefusesBadSettingsAndSmallClouds) {
  ReconstructionConfig config;
  config.rounds = 0;
  EXPECT_THROW(Reconstruction(network(), config), InputError);
  Scene s = box_scene();
  s.input.scene.points.resize(100);  // the network takes 128
  Reconstruction r(network());
  const Result out = r.run(s.input, {});
  EXPECT_EQ(out.stop, StopReason::not_applicable);
  EXPECT_TRUE(out.T_scene_model.isApprox(s.input.T_scene_model));
}

TEST(CentroidStarts, PutTheModelCentroidOnTheCloudsAndTurnAboutUp) {
  const Eigen::Vector3d model_centroid(0.01, 0.02, -0.03);
  const std::vector<Eigen::Vector3d> cloud{{0.1, 0.0, 0.5}, {0.3, 0.2, 0.7}};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d up(0, -1, 0);
  const std::vector<Eigen::Isometry3d> starts = centroid_starts(model_centroid, cloud, R, up, 4);
  ASSERT_EQ(starts.size(), 4u);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    EXPECT_TRUE((starts[k] * model_centroid).isApprox(Eigen::Vector3d(0.2, 0.1, 0.6), 1e-12));
    const Eigen::Matrix3d turn = starts[k].linear() * R.transpose();
    const Eigen::AngleAxisd aa(turn);
    EXPECT_NEAR(aa.angle(), k == 3 ? M_PI / 2 : k * M_PI / 2, 1e-9);
    if (k > 0) {
      EXPECT_NEAR(std::abs(aa.axis().dot(up)), 1.0, 1e-9);
    }
  }
  EXPECT_TRUE(centroid_starts(model_centroid, {}, R, up, 4).empty());
  EXPECT_TRUE(centroid_starts(model_centroid, cloud, R, up, 0).empty());
}

}  // namespace
}  // namespace posetriage::core::mitigation
