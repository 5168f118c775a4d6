#include "core/pipeline/triage_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <memory>
#include <random>

#include "core/error.hpp"
#include "core/geometry/depth_raster.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/pipeline/features.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::pipeline {
namespace {

// A detector that gives scripted verdicts in turn (then its last one) and records its inputs.
class ScriptedDetector : public FailureDetector {
 public:
  explicit ScriptedDetector(std::vector<double> p) : p_(std::move(p)) {}
  double success_probability(const DetectorFeatures& f) const override {
    seen.push_back(f);
    const std::size_t k = std::min(seen.size() - 1, p_.size() - 1);
    return p_[k];
  }
  double threshold() const override { return 0.5; }
  mutable std::vector<DetectorFeatures> seen;

 private:
  std::vector<double> p_;
};

class FixedAttributor : public ErrorAttributor {
 public:
  explicit FixedAttributor(CaseProbabilities p) : p_(p) {}
  CaseProbabilities probabilities(const geometry::PointCloud& scene,
                                  const JudgedEstimate& estimate) const override {
    ++calls;
    sizes.push_back(scene.size());
    judged.push_back(estimate);
    return p_;
  }
  std::string name() const override { return "fixed"; }
  mutable int calls = 0;
  mutable std::vector<std::size_t> sizes;
  mutable std::vector<JudgedEstimate> judged;  ///< what the pipeline passed with each cloud

 private:
  CaseProbabilities p_;
};

// A mitigation that answers with a given pose and cloud, and records what it was given.
class FakeMitigation : public mitigation::Mitigation {
 public:
  FakeMitigation(ErrorCase source, Eigen::Isometry3d answer, geometry::PointCloud cloud)
      : source_(source), answer_(answer), cloud_(std::move(cloud)) {}
  std::string_view name() const override {
    return "fake_" + std::string(source_ == ErrorCase::noise ? "noise" : "other");
  }
  ErrorCase source() const override { return source_; }
  mitigation::Result run(const mitigation::Input& input, const mitigation::Budget&) override {
    inputs.push_back(input.attribution);
    had_camera.push_back(input.camera.has_value());
    mitigation::Result r;
    r.T_scene_model = answer_;
    r.scene = cloud_;
    r.evaluations = 3;
    r.views = views;
    r.score = 0.5;
    r.refit = refit;
    r.scene_is_input_view = scene_is_input_view;
    return r;
  }
  std::vector<ErrorCase> inputs;
  std::vector<bool> had_camera;      ///< per run: whether the input carried the scene camera
  bool scene_is_input_view = false;  ///< what it reports as Result::scene_is_input_view
  int views = 0;                     ///< views it reports to have taken
  bool refit = true;                 ///< what it reports as Result::refit

 private:
  ErrorCase source_;
  Eigen::Isometry3d answer_;
  geometry::PointCloud cloud_;
};

// A box seen from a camera 0.6 m away, its model, the truth and a hypothesis 40 degrees off.
struct Scene {
  std::unique_ptr<registration::ModelIndex> model;
  Observation obs;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
};

Scene make_scene() {
  Scene s;
  const geometry::TriangleMesh mesh = geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21));
  s.model =
      std::make_unique<registration::ModelIndex>(geometry::sample_surface(mesh, 2000, 1).points);
  s.truth.linear() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  s.truth.translation() = Eigen::Vector3d(0.02, -0.01, 0.6);
  s.obs.model = s.model.get();
  s.obs.scene =
      select(testing::single_view(mesh, s.truth),
             geometry::farthest_point_sampling(testing::single_view(mesh, s.truth).points, 1500));
  s.obs.T_scene_model_init = s.truth;
  s.obs.T_scene_model_init.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix() * s.truth.linear();
  return s;
}

std::vector<std::string> stages(const TriageResult& r) {
  std::vector<std::string> out;
  for (const StageRecord& s : r.trace)
    out.push_back(std::string(to_string(s.stage)) + ":" + std::to_string(s.round) + ":" +
                  s.decision);
  return out;
}

TEST(TriagePipeline, AnAcceptedEstimateIsGraspedWithoutAttribution) {
  Scene s = make_scene();
  s.obs.T_scene_model_init = s.truth;
  ScriptedDetector detector({0.9});
  FixedAttributor attributor({0, 1, 0, 0});
  const TriageResult r = TriagePipeline(detector, attributor, {}, {}).run(s.obs);
  EXPECT_EQ(r.decision, Decision::grasp);
  EXPECT_TRUE(r.first_accepted);
  EXPECT_EQ(r.rounds, 0);
  EXPECT_EQ(attributor.calls, 0);
  EXPECT_EQ(stages(r), (std::vector<std::string>{"estimate:0:converged", "detect:0:accept",
                                                 "decide:0:grasp"}));
  EXPECT_LT(metrics::adds_error(s.model->points(), r.T_scene_model, s.truth), 0.002);
  EXPECT_TRUE(r.T_scene_model.isApprox(r.T_icp));
  // Every stage's time is counted, and the total covers them.
  EXPECT_GT(r.ms.estimate, 0.0);
  EXPECT_GE(r.ms.total, r.ms.estimate + r.ms.metrics + r.ms.detect);
}

TEST(TriagePipeline, TheDetectorSeesTheFeaturesOfTheIcpRun) {
  Scene s = make_scene();
  s.obs.T_scene_model_init = s.truth;
  ScriptedDetector detector({0.9});
  FixedAttributor attributor({0, 1, 0, 0});
  const TriageResult r = TriagePipeline(detector, attributor, {}, {}).run(s.obs);
  ASSERT_EQ(detector.seen.size(), 1u);
  const DetectorFeatures expected = detector_features(
      r.trace[0].metrics, r.T_icp, s.obs.T_scene_model_init, s.obs.model->diameter());
  for (int k = 0; k < kDetectorFeatures; ++k)
    EXPECT_FLOAT_EQ(detector.seen[0][k], expected[k]) << kDetectorFeatureNames[k];
  // A good fit from the truth: the seen side of the model (a third or more) fits within 1 cm, a
  // millimetre inlier RMSE (the model is sampled) and a correction near the identity.
  EXPECT_GT(detector.seen[0][0], 0.3f);
  EXPECT_LT(detector.seen[0][2], 4e-3f);
  EXPECT_NEAR(detector.seen[0][8], 1.0f, 1e-3);
  EXPECT_NEAR(detector.seen[0][12], 1.0f, 1e-3);
  EXPECT_FLOAT_EQ(detector.seen[0][14], static_cast<float>(s.obs.model->diameter()));
  EXPECT_GT(detector.seen[0][14], 0.0f);
}

TEST(TriagePipeline, ARejectionRunsTheAttributedMitigationAndEstimatesAgain) {
  Scene s = make_scene();
  ScriptedDetector detector({0.1, 0.8});
  FixedAttributor attributor({0.0, 0.1, 0.8, 0.1});
  FakeMitigation bo(ErrorCase::bad_init, s.truth, s.obs.scene);
  const TriageResult r =
      TriagePipeline(detector, attributor, {nullptr, nullptr, &bo, nullptr}, {}).run(s.obs);
  EXPECT_EQ(r.decision, Decision::grasp);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.first_accepted);
  EXPECT_EQ(r.rounds, 1);
  EXPECT_EQ(r.attributed, (std::vector<ErrorCase>{ErrorCase::bad_init}));
  EXPECT_EQ(bo.inputs, (std::vector<ErrorCase>{ErrorCase::bad_init}));
  // The attributor judged the first ICP estimate of the observation's model.
  ASSERT_EQ(attributor.judged.size(), 1u);
  EXPECT_EQ(attributor.judged[0].model, s.obs.model);
  EXPECT_TRUE(attributor.judged[0].T_scene_model.isApprox(r.T_icp));
  EXPECT_EQ(r.evaluations, 3);
  EXPECT_EQ(stages(r), (std::vector<std::string>{"estimate:0:converged", "detect:0:reject",
                                                 "attribute:1:bad_init", "mitigate:1:fake_other",
                                                 "estimate:1:converged", "detect:1:accept",
                                                 "decide:1:grasp"}));
  // The re-estimate starts at the mitigation's answer (the truth) and stays there.
  EXPECT_LT(metrics::adds_error(s.model->points(), r.T_scene_model, s.truth), 0.002);
  EXPECT_GT(metrics::adds_error(s.model->points(), r.T_icp, s.truth), 0.01)
      << "the scene must defeat plain ICP";
  // The second detection judges the re-estimate's own ICP run: a correction near the identity.
  ASSERT_EQ(detector.seen.size(), 2u);
  EXPECT_NEAR(detector.seen[1][5], 0.0f, 2e-3);
  EXPECT_NEAR(detector.seen[1][8], 1.0f, 1e-3);
}

TEST(TriagePipeline, AMitigationThatAsksForNoRefitKeepsItsEstimate) {
  // The mitigation answers 2 cm off the truth, where ICP on the cloud would not stay.
  Scene s = make_scene();
  Eigen::Isometry3d off = s.truth;
  off.translation() += Eigen::Vector3d(0.02, 0.0, 0.0);
  for (const bool refit : {true, false}) {
    ScriptedDetector detector({0.1, 0.8});
    FixedAttributor attributor({0.0, 0.8, 0.1, 0.1});
    FakeMitigation noise(ErrorCase::noise, off, s.obs.scene);
    noise.refit = refit;
    const TriageResult r =
        TriagePipeline(detector, attributor, {nullptr, &noise, nullptr, nullptr}, {}).run(s.obs);
    ASSERT_EQ(r.decision, Decision::grasp);
    if (refit) {
      EXPECT_LT(metrics::adds_error(s.model->points(), r.T_scene_model, s.truth), 0.01);
    } else {
      EXPECT_TRUE(r.T_scene_model.isApprox(off, 1e-12));
      ASSERT_GE(r.trace.size(), 5u);
      EXPECT_NE(r.trace[4].detail.find("no ICP"), std::string::npos) << r.trace[4].detail;
      // The detector judged it as it stands: a correction of the identity from where it started.
      ASSERT_EQ(detector.seen.size(), 2u);
      EXPECT_NEAR(detector.seen[1][5], 0.0f, 1e-9);
    }
  }
}

// Views that only informed the pose leave the scene camera's cloud, so the next round still gets
// that camera's image; views whose points replaced the cloud do not.
TEST(TriagePipeline, ViewsThatKeptTheSceneCamerasCloudKeepItsImageForTheNextRound) {
  for (const bool kept : {true, false}) {
    Scene s = make_scene();
    const geometry::PinholeCamera camera;
    s.obs.depth = std::make_shared<geometry::DepthImage>(geometry::render_depth(
        geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21)), s.truth, camera));
    s.obs.camera = camera;
    ScriptedDetector detector({0.1, 0.1, 0.1});
    FixedAttributor attributor({0.0, 0.8, 0.1, 0.1});
    FakeMitigation noise(ErrorCase::noise, s.truth, s.obs.scene);
    noise.views = 2;
    noise.scene_is_input_view = kept;
    PipelineConfig config;
    config.max_rounds = 2;
    config.visibility.enabled = false;
    const TriageResult r =
        TriagePipeline(detector, attributor, {nullptr, &noise, nullptr, nullptr}, config)
            .run(s.obs);
    EXPECT_EQ(r.views, 4);
    ASSERT_EQ(noise.had_camera.size(), 2u);
    EXPECT_TRUE(noise.had_camera[0]);
    EXPECT_EQ(noise.had_camera[1], kept);
  }
}

TEST(TriagePipeline, RoundsStopAtKThenTheExhaustedPolicyDecides) {
  for (int k = 0; k <= 3; ++k) {
    for (const ExhaustedPolicy policy : {ExhaustedPolicy::grasp, ExhaustedPolicy::give_up}) {
      Scene s = make_scene();
      ScriptedDetector detector({0.1});
      FixedAttributor attributor({0.0, 0.9, 0.05, 0.05});
      FakeMitigation noise(ErrorCase::noise, s.obs.T_scene_model_init, s.obs.scene);
      PipelineConfig config;
      config.max_rounds = k;
      config.exhausted = policy;
      const TriageResult r =
          TriagePipeline(detector, attributor, {nullptr, &noise, nullptr, nullptr}, config)
              .run(s.obs);
      EXPECT_EQ(r.rounds, k);
      EXPECT_EQ(static_cast<int>(noise.inputs.size()), k);
      EXPECT_EQ(attributor.calls, k);
      EXPECT_EQ(detector.seen.size(), static_cast<std::size_t>(k + 1));
      EXPECT_FALSE(r.accepted);
      const bool grasp = k > 0 && policy == ExhaustedPolicy::grasp;
      EXPECT_EQ(r.decision, grasp ? Decision::grasp : Decision::give_up) << "K " << k;
      EXPECT_EQ(r.trace.back().stage, Stage::decide);
    }
  }
}

TEST(TriagePipeline, AnUncertainAttributionTriesTheTopTwoInTurnOrGivesUp) {
  Scene s = make_scene();
  const CaseProbabilities p{0.0, 0.45, 0.40, 0.15};
  {
    ScriptedDetector detector({0.1});
    FixedAttributor attributor(p);
    FakeMitigation noise(ErrorCase::noise, s.obs.T_scene_model_init, s.obs.scene);
    FakeMitigation bo(ErrorCase::bad_init, s.obs.T_scene_model_init, s.obs.scene);
    PipelineConfig config;
    config.max_rounds = 2;
    const TriageResult r =
        TriagePipeline(detector, attributor, {nullptr, &noise, &bo, nullptr}, config).run(s.obs);
    EXPECT_EQ(r.attributed, (std::vector<ErrorCase>{ErrorCase::noise, ErrorCase::bad_init}));
    EXPECT_EQ(attributor.calls, 1) << "the second source comes from the same attribution";
    EXPECT_EQ(noise.inputs.size(), 1u);
    EXPECT_EQ(bo.inputs.size(), 1u);
  }
  {
    ScriptedDetector detector({0.1});
    FixedAttributor attributor(p);
    FakeMitigation noise(ErrorCase::noise, s.obs.T_scene_model_init, s.obs.scene);
    PipelineConfig config;
    config.uncertain = UncertainPolicy::give_up;
    const TriageResult r =
        TriagePipeline(detector, attributor, {nullptr, &noise, nullptr, nullptr}, config)
            .run(s.obs);
    EXPECT_EQ(r.decision, Decision::give_up);
    EXPECT_TRUE(noise.inputs.empty());
    EXPECT_NE(r.reason.find("uncertain"), std::string::npos) << r.reason;
  }
  {
    // A confident attribution (above min_attribution) runs only its own source.
    ScriptedDetector detector({0.1, 0.9});
    FixedAttributor attributor({0.0, 0.7, 0.2, 0.1});
    FakeMitigation noise(ErrorCase::noise, s.obs.T_scene_model_init, s.obs.scene);
    FakeMitigation bo(ErrorCase::bad_init, s.obs.T_scene_model_init, s.obs.scene);
    const TriageResult r =
        TriagePipeline(detector, attributor, {nullptr, &noise, &bo, nullptr}, {}).run(s.obs);
    EXPECT_EQ(r.attributed, (std::vector<ErrorCase>{ErrorCase::noise}));
    EXPECT_TRUE(bo.inputs.empty());
  }
}

TEST(TriagePipeline, AMissingMitigationIsReportedAndItsRoundUsed) {
  Scene s = make_scene();
  ScriptedDetector detector({0.1});
  FixedAttributor attributor({0.0, 0.0, 0.0, 1.0});
  PipelineConfig config;
  config.max_rounds = 1;
  const TriageResult r = TriagePipeline(detector, attributor, {}, config).run(s.obs);
  EXPECT_EQ(r.rounds, 1);
  bool reported = false;
  for (const StageRecord& t : r.trace)
    reported |= t.stage == Stage::mitigate && t.detail.find("occlusion") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_TRUE(r.T_scene_model.isApprox(r.T_icp));
}

TEST(TriagePipeline, AttributionToNoneGraspsAndAnUnjudgedCloudGivesUp) {
  Scene s = make_scene();
  {
    ScriptedDetector detector({0.1});
    FixedAttributor attributor({0.8, 0.1, 0.1, 0.0});
    const TriageResult r = TriagePipeline(detector, attributor, {}, {}).run(s.obs);
    EXPECT_EQ(r.decision, Decision::grasp);
    EXPECT_EQ(r.rounds, 0);
  }
  {
    ScriptedDetector detector({0.1});
    FixedAttributor attributor({0.0, 0.0, 0.0, 0.0});
    const TriageResult r = TriagePipeline(detector, attributor, {}, {}).run(s.obs);
    EXPECT_EQ(r.decision, Decision::give_up);
  }
}

TEST(TriagePipeline, AFailedMitigationLeavesTheEstimate) {
  Scene s = make_scene();
  ScriptedDetector detector({0.1});
  FixedAttributor attributor({0.0, 1.0, 0.0, 0.0});
  FakeMitigation empty(ErrorCase::noise, s.truth, geometry::PointCloud{});  // returns no cloud
  PipelineConfig config;
  config.max_rounds = 1;
  const TriageResult r =
      TriagePipeline(detector, attributor, {nullptr, &empty, nullptr, nullptr}, config).run(s.obs);
  EXPECT_TRUE(r.T_scene_model.isApprox(r.T_icp));
}

TEST(MitigateAll, KeepsTheCandidateWithTheBestOverlapScore) {
  Scene s = make_scene();
  FakeMitigation noise(ErrorCase::noise, s.obs.T_scene_model_init,
                       s.obs.scene);                             // back to the bad start
  FakeMitigation bo(ErrorCase::bad_init, s.truth, s.obs.scene);  // the truth
  const TriageResult r = mitigate_all(s.obs, {nullptr, &noise, &bo, nullptr}, {});
  EXPECT_EQ(r.decision, Decision::grasp);
  EXPECT_EQ(r.rounds, 2);
  EXPECT_EQ(noise.inputs.size(), 1u);
  EXPECT_EQ(bo.inputs.size(), 1u);
  EXPECT_LT(metrics::adds_error(s.model->points(), r.T_scene_model, s.truth), 0.002);
  // Without mitigations it is plain ICP.
  const TriageResult plain = mitigate_all(s.obs, {}, {});
  EXPECT_TRUE(plain.T_scene_model.isApprox(plain.T_icp));
  EXPECT_EQ(plain.rounds, 0);
}

// The visibility gate: an estimate 5 cm beside the box (ICP held at its start), which the
// detector accepts, is rejected because the camera saw the wall behind where it puts the box;
// the mitigation's answer at the truth passes. Off, the gate only records the fraction; without
// a depth image nothing is recorded.
TEST(TriagePipeline, TheVisibilityGateRejectsAnEstimateTheCameraSawThrough) {
  Scene s = make_scene();
  const geometry::PinholeCamera camera;
  auto depth = std::make_shared<geometry::DepthImage>(geometry::render_depth(
      geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21)), s.truth, camera));
  for (float& z : depth->depth) {
    if (!(z > 0.0f)) z = 1.0f;  // a wall behind the box
  }
  s.obs.T_scene_model_init = s.truth;
  s.obs.T_scene_model_init.translation().x() += 0.05;
  PipelineConfig config;
  config.icp.max_iterations = 0;  // the estimate stays at the start
  config.visibility.enabled = true;
  config.visibility.max_seen_through = 0.1;
  FakeMitigation fix(ErrorCase::bad_init, s.truth, s.obs.scene);
  Mitigations mitigations{};
  mitigations[static_cast<std::size_t>(ErrorCase::bad_init)] = &fix;
  ScriptedDetector detector({0.9});
  FixedAttributor attributor({0, 0, 1, 0});
  const auto run = [&](bool with_depth, bool enabled) {
    Observation obs = s.obs;
    if (with_depth) obs.depth = depth, obs.camera = camera;
    config.visibility.enabled = enabled;
    return TriagePipeline(detector, attributor, mitigations, config).run(obs);
  };
  const TriageResult gated = run(true, true);
  ASSERT_EQ(stages(gated), (std::vector<std::string>{
                               "estimate:0:max_iterations", "detect:0:reject",
                               "attribute:1:bad_init", "mitigate:1:fake_other",
                               "estimate:1:max_iterations", "detect:1:accept", "decide:1:grasp"}));
  EXPECT_GT(gated.trace[1].seen_through, config.visibility.max_seen_through);
  EXPECT_NE(gated.trace[1].detail.find("rejected by visibility"), std::string::npos);
  EXPECT_LT(gated.trace[5].occluded, 0.15);      // nothing in front of the box: the cells' misses
  EXPECT_LT(gated.trace[5].seen_through, 0.03);  // a few points on the box's outline
  EXPECT_TRUE(gated.T_scene_model.isApprox(s.truth));
  const TriageResult recorded = run(true, false);
  EXPECT_EQ(stages(recorded), (std::vector<std::string>{"estimate:0:max_iterations",
                                                        "detect:0:accept", "decide:0:grasp"}));
  EXPECT_DOUBLE_EQ(recorded.trace[1].seen_through, gated.trace[1].seen_through);
  const TriageResult blind = run(false, true);
  EXPECT_EQ(stages(blind), stages(recorded));
  EXPECT_TRUE(std::isnan(blind.trace[1].seen_through));
}

// The occlusion part of the gate: the true pose of a box half behind a board is rejected while
// only the scene camera has seen it (the view cannot pin it down), and accepted once a
// mitigation reports another view; a mitigation without a new view leaves it rejected, and with
// no mitigation that could take one, occlusion does not reject at all.
TEST(TriagePipeline, AnOccludedViewIsNotTrustedUntilAnotherViewIsTaken) {
  Scene s = make_scene();
  const geometry::PinholeCamera camera;
  auto depth = std::make_shared<geometry::DepthImage>(geometry::render_depth(
      geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21)), s.truth, camera));
  for (int v = 0; v < depth->height; ++v) {
    for (int u = 0; u < depth->width; ++u) {
      float& z = depth->depth[static_cast<std::size_t>(v) * depth->width + u];
      if (!(z > 0.0f)) z = 1.0f;
      if (u < depth->width / 2 + 10) z = 0.4f;  // a board in front of the left part
    }
  }
  s.obs.T_scene_model_init = s.truth;
  s.obs.depth = depth;
  s.obs.camera = camera;
  PipelineConfig config;
  config.icp.max_iterations = 0;
  config.max_rounds = 2;
  config.visibility.enabled = true;
  config.visibility.max_occluded = 0.12;
  ScriptedDetector detector({0.9});
  FixedAttributor attributor({0, 0, 0, 1});
  for (const int views : {1, 0}) {
    FakeMitigation look(ErrorCase::occlusion, s.truth, s.obs.scene);
    look.views = views;
    Mitigations mitigations{};
    mitigations[static_cast<std::size_t>(ErrorCase::occlusion)] = &look;
    const TriageResult r = TriagePipeline(detector, attributor, mitigations, config).run(s.obs);
    ASSERT_GE(r.trace.size(), 2u);
    EXPECT_GT(r.trace[1].occluded, config.visibility.max_occluded) << views;
    EXPECT_EQ(r.trace[1].decision, "reject") << views;
    EXPECT_EQ(r.accepted, views > 0) << views;
    EXPECT_EQ(r.rounds, views > 0 ? 1 : 2) << views;
  }
  // Without a mitigation that can take another view, occlusion does not reject.
  const TriageResult recorded = TriagePipeline(detector, attributor, {}, config).run(s.obs);
  EXPECT_TRUE(recorded.first_accepted);
  EXPECT_GT(recorded.trace[1].occluded, config.visibility.max_occluded);
}

TEST(TriagePipeline, BadConfigsAndObservationsAreRefused) {
  ScriptedDetector detector({0.9});
  FixedAttributor attributor({0, 1, 0, 0});
  PipelineConfig config;
  config.max_rounds = -1;
  EXPECT_THROW(TriagePipeline(detector, attributor, {}, config), InputError);
  config = {};
  config.min_attribution = 1.5;
  EXPECT_THROW(TriagePipeline(detector, attributor, {}, config), InputError);
  config = {};
  config.visibility.tolerance = 0.0;
  EXPECT_EQ(check(config).key, "visibility.tolerance");
  config.visibility.tolerance = 0.01;
  config.visibility.max_seen_through = 1.5;
  EXPECT_EQ(check(config).key, "visibility.max_seen_through");
  config.visibility.max_seen_through = 0.5;
  config.visibility.max_occluded = -0.5;
  EXPECT_EQ(check(config).key, "visibility.max_occluded");
  EXPECT_THROW(TriagePipeline(detector, attributor, {}, config), InputError);
  EXPECT_THROW(TriagePipeline(detector, attributor, {}, {}).run(Observation{}), InputError);
  EXPECT_THROW(mitigate_all(Observation{}, {}, {}), InputError);
}

TEST(TriagePipeline, AnEmptySceneIsRejectedNotThrown) {
  Scene s = make_scene();
  s.obs.scene = geometry::PointCloud{};
  ScriptedDetector detector({0.9});
  FixedAttributor attributor({0, 1, 0, 0});
  PipelineConfig config;
  config.max_rounds = 1;
  const TriageResult r = TriagePipeline(detector, attributor, {}, config).run(s.obs);
  EXPECT_FALSE(r.first_accepted) << "no cloud is no evidence of success";
  EXPECT_EQ(r.trace.front().decision, "too_few_points");
}

TEST(Features, AttributorInputIsAFarthestPointPrefixInTheUnitSphere) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 0.05);
  geometry::PointCloud cloud;
  for (int i = 0; i < 3000; ++i)
    cloud.points.emplace_back(0.3 + g(rng), -0.1 + g(rng), 0.7 + 0.3 * g(rng));
  const std::vector<float> x = attributor_input(cloud, 512);
  ASSERT_EQ(x.size(), 512u * 3);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double radius = 0.0;
  for (int i = 0; i < 512; ++i) {
    const Eigen::Vector3d p(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    c += p / 512.0;
    radius = std::max(radius, p.norm());
  }
  EXPECT_LT(c.norm(), 1e-5);
  EXPECT_NEAR(radius, 1.0, 1e-5);
  // The first 512 of a 2,048-point farthest point sample give the same input (what training saw).
  const geometry::PointCloud stored =
      select(cloud, geometry::farthest_point_sampling(cloud.points, 2048));
  EXPECT_EQ(attributor_input(stored, 512), x);
  // A cloud smaller than the input is repeated; an empty one gives nothing.
  geometry::PointCloud small;
  for (int i = 0; i < 10; ++i) small.points.emplace_back(i * 0.01, 0.0, 0.5);
  EXPECT_EQ(attributor_input(small, 512).size(), 512u * 3);
  EXPECT_TRUE(attributor_input(geometry::PointCloud{}, 512).empty());
}

TEST(Features, TargetCloudDropsIsolatedPointsAndKeepsN) {
  geometry::PointCloud crop;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) crop.points.emplace_back(0.002 * i, 0.002 * j, 0.6);
  }
  crop.points.emplace_back(0.5, 0.5, 0.1);  // a flying pixel
  const geometry::PointCloud t = target_cloud(crop, {500, 0.005, 6});
  EXPECT_EQ(t.size(), 500u);
  for (const Eigen::Vector3d& p : t.points) EXPECT_LT(p.x(), 0.1);
  EXPECT_EQ(target_cloud(crop, {5000, 0.005, 6}).size(), 1600u);
}

}  // namespace
}  // namespace posetriage::core::pipeline

namespace posetriage::core::pipeline {
namespace {

// A stage that answers NaN (a broken model) stops the pipeline with an error naming the stage,
// instead of rejecting every round (NaN < threshold) and grasping anyway.
TEST(TriagePipeline, NonFiniteProbabilitiesStopWithAnError) {
  Scene s = make_scene();
  ScriptedDetector nan_detector({std::nan("")});
  FixedAttributor attributor({0, 1, 0, 0});
  try {
    TriagePipeline(nan_detector, attributor, {}, {}).run(s.obs);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("detector"), std::string::npos) << e.what();
  }
  ScriptedDetector rejecting({0.1});
  FixedAttributor nan_attributor({0, std::nan(""), 0, 0});
  try {
    TriagePipeline(rejecting, nan_attributor, {}, {}).run(s.obs);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fixed"), std::string::npos) << e.what();
  }
  // A probability above 1 is as broken.
  ScriptedDetector above({1.5});
  EXPECT_THROW(TriagePipeline(above, attributor, {}, {}).run(s.obs), InputError);
}

}  // namespace
}  // namespace posetriage::core::pipeline
