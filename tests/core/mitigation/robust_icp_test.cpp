// The data-seeded robust re-registration for structural noise: its config checks, the consensus
// and image-agreement scores on known answers, and the mitigation on a synthetic view whose
// patches are displaced along the viewing rays.

#include "core/mitigation/robust_icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/registration/icp_scene.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::mitigation {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string error_of(const RobustIcpConfig& c) {
  try {
    validate(c);
  } catch (const InputError& e) {
    return e.where();
  }
  return "";
}

TEST(RobustIcp, BadSettingsNameTheKey) {
  EXPECT_EQ(error_of({}), "");
  const auto with = [](auto change) {
    RobustIcpConfig c;
    change(c);
    return error_of(c);
  };
  EXPECT_EQ(with([](auto& c) { c.schedule.clear(); }), "robust_icp.schedule");
  EXPECT_EQ(with([](auto& c) { c.schedule = {0.01, 0.02}; }), "robust_icp.schedule");
  EXPECT_EQ(with([](auto& c) { c.schedule = {0.01, -0.005}; }), "robust_icp.schedule");
  EXPECT_EQ(with([](auto& c) { c.schedule = {NAN}; }), "robust_icp.schedule");
  EXPECT_EQ(with([](auto& c) { c.stage_iterations = 0; }), "robust_icp.stage_iterations");
  EXPECT_EQ(with([](auto& c) { c.yaw_starts = -1; }), "robust_icp.yaw_starts");
  EXPECT_EQ(with([](auto& c) { c.depth_offsets = {-0.5}; }), "robust_icp.depth_offsets");
  EXPECT_EQ(with([](auto& c) {
              c.yaw_starts = 2;
              c.depth_offsets.clear();
            }),
            "robust_icp.depth_offsets");
  EXPECT_EQ(with([](auto& c) { c.inlier_distance = 0.0; }), "robust_icp.inlier_distance");
  EXPECT_EQ(with([](auto& c) { c.image_evaluations = -1; }), "robust_icp.image_evaluations");
  EXPECT_EQ(with([](auto& c) { c.cell_pixels = 0; }), "robust_icp.cell_pixels");
  EXPECT_EQ(with([](auto& c) { c.image_restarts = -1; }), "robust_icp.image_restarts");
  EXPECT_EQ(with([](auto& c) { c.depth_weight = -0.5; }), "robust_icp.depth_weight");
  EXPECT_EQ(with([](auto& c) { c.support_weight = NAN; }), "robust_icp.support_weight");
  EXPECT_EQ(with([](auto& c) { c.support_cap = 0.0; }), "robust_icp.support_cap");
  EXPECT_EQ(with([](auto& c) { c.depth_cap = 0.0; }), "robust_icp.depth_cap");
  EXPECT_EQ(with([](auto& c) { c.min_consensus = 1.5; }), "robust_icp.min_consensus");
  EXPECT_EQ(with([](auto& c) { c.views = -1; }), "robust_icp.views");
  EXPECT_EQ(with([](auto& c) { c.views = 9; }), "robust_icp.views");
  EXPECT_EQ(with([](auto& c) {
              c.views = 1;
              c.view_azimuths.clear();
            }),
            "robust_icp.view_azimuths");
  EXPECT_EQ(with([](auto& c) { c.view_azimuths = {200.0}; }), "robust_icp.view_azimuths");
  EXPECT_EQ(with([](auto& c) { c.view_elevation = 85.0; }), "robust_icp.view_elevation");
  EXPECT_EQ(with([](auto& c) { c.view_distance = 0.05; }), "robust_icp.view_distance");
  EXPECT_EQ(with([](auto& c) { c.view_margin = -0.01; }), "robust_icp.view_margin");
  EXPECT_EQ(with([](auto& c) { c.view_depth_slack = NAN; }), "robust_icp.view_depth_slack");
  EXPECT_EQ(with([](auto& c) { c.table_clearance = 0.1; }), "robust_icp.table_clearance");
  EXPECT_THROW(RobustIcp(RobustIcpConfig{{}}), InputError);
}

TEST(RobustIcp, ConsensusCountsTheSceneShareNearTheModel) {
  // A 10 cm square of points 2 mm apart in the plane z = 0.
  std::vector<Eigen::Vector3d> plane;
  for (int i = 0; i <= 50; ++i)
    for (int j = 0; j <= 50; ++j) plane.emplace_back(0.002 * i, 0.002 * j, 0.0);
  const registration::ModelIndex model(plane);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  EXPECT_DOUBLE_EQ(consensus(model, plane, T, 0.001), 1.0);
  EXPECT_DOUBLE_EQ(consensus(model, {}, T, 0.001), 0.0);
  // The scene 3 mm off the plane: explained within 4 mm, not within 2 mm.
  std::vector<Eigen::Vector3d> lifted = plane;
  for (std::size_t k = 0; k < lifted.size() / 4; ++k) lifted[k].z() = 0.003;
  EXPECT_DOUBLE_EQ(consensus(model, lifted, T, 0.004), 1.0);
  EXPECT_NEAR(consensus(model, lifted, T, 0.002),
              1.0 - static_cast<double>(lifted.size() / 4) / static_cast<double>(lifted.size()),
              1e-12);
  // Moving the model moves what it explains: 1 cm along the normal leaves nothing.
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.01);
  EXPECT_DOUBLE_EQ(consensus(model, plane, T, 0.004), 0.0);
}

// An L-shaped block 0.6 m in front of the camera and its single view, with `displaced` of the
// view's points pushed along their viewing rays by +-3 cm in coherent patches.
struct NoisyView {
  geometry::TriangleMesh mesh;
  std::vector<Eigen::Vector3d> dense;
  std::unique_ptr<registration::ModelIndex> model;
  Eigen::Isometry3d T_truth;
  geometry::PointCloud clean, noisy;
  geometry::PinholeCamera camera;  // the single view's (640 x 480, f = 525)
};

NoisyView noisy_view(std::uint64_t seed) {
  NoisyView v;
  v.mesh = geometry::make_box({0.16, 0.04, 0.05});
  geometry::TriangleMesh arm = geometry::make_box({0.04, 0.12, 0.05});
  const int offset = static_cast<int>(v.mesh.vertices.size());
  for (const Eigen::Vector3d& p : arm.vertices)
    v.mesh.vertices.push_back(p + Eigen::Vector3d(-0.06, 0.08, 0.0));
  for (const Eigen::Vector3i& t : arm.triangles)
    v.mesh.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  v.dense = geometry::sample_surface(v.mesh, 20000, 9).points;
  v.model =
      std::make_unique<registration::ModelIndex>(geometry::sample_surface(v.mesh, 2048, 3).points);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  v.T_truth = geometry::pose_from_xyz_rpy(Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.6),
                                          0.7 + 0.2 * u(rng), 0.4 + 0.2 * u(rng), M_PI * u(rng));
  const geometry::PointCloud view = testing::single_view(v.mesh, v.T_truth);
  // Every third point of the view (about 2,000 at this distance), then the patches: three balls
  // of 3.5 cm about random view points, each pushed one way along the rays.
  for (std::size_t i = 0; i < view.size(); i += 3) v.clean.points.push_back(view.points[i]);
  v.noisy = v.clean;
  for (int patch = 0; patch < 3; ++patch) {
    const Eigen::Vector3d centre =
        v.clean.points[static_cast<std::size_t>((u(rng) + 1.0) / 2.0 * (v.clean.size() - 1))];
    const double shift = patch % 2 == 0 ? 0.03 : -0.03;
    for (std::size_t i = 0; i < v.clean.size(); ++i) {
      if ((v.clean.points[i] - centre).norm() < 0.035)
        v.noisy.points[i] = v.clean.points[i] + shift * v.clean.points[i].normalized();
    }
  }
  return v;
}

Eigen::Isometry3d offset_pose(const Eigen::Isometry3d& T, std::uint64_t seed, double metres,
                              double radians) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d t = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * metres;
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(radians, axis).toRotationMatrix() * T.linear();
  out.translation() += t;
  return out;
}

TEST(ImageAgreement, IsLeastAtTheTruthAndBlindToShiftsAlongTheRays) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const NoisyView v = noisy_view(seed);
    const ImageAgreement clean(v.camera, v.clean.points, v.model->points(), 6, 0.015);
    const ImageAgreement noisy(v.camera, v.noisy.points, v.model->points(), 6, 0.015);
    const double at_truth = clean.cost(v.T_truth);
    EXPECT_GE(at_truth, 0.0);
    EXPECT_LT(at_truth, 0.6) << "seed " << seed;
    // Moved 1.5 cm or turned 10 degrees, the pose agrees less, with or without the patches.
    for (std::uint64_t k = 0; k < 6; ++k) {
      const Eigen::Isometry3d moved = offset_pose(v.T_truth, 100 * seed + k, 0.015, 0.0);
      const Eigen::Isometry3d turned = offset_pose(v.T_truth, 100 * seed + k, 0.0, 10 * kDeg);
      EXPECT_GT(clean.cost(moved), at_truth) << "seed " << seed << " k " << k;
      EXPECT_GT(clean.cost(turned), at_truth) << "seed " << seed << " k " << k;
      EXPECT_GT(noisy.cost(moved), noisy.cost(v.T_truth)) << "seed " << seed << " k " << k;
    }
    // Outside the image nothing agrees: no shared cell, every depth capped.
    Eigen::Isometry3d behind = v.T_truth;
    behind.translation().z() = -1.0;
    EXPECT_DOUBLE_EQ(clean.cost(behind), 2.0);
    EXPECT_DOUBLE_EQ(ImageAgreement(v.camera, {}, v.model->points(), 6, 0.015).cost(v.T_truth),
                     2.0);
  }
}

TEST(ImageAgreement, TheSupportTermCountsTheLowestPointsDistanceFromThePlane) {
  const NoisyView v = noisy_view(2);
  // A plane through the model's lowest point along the camera's -y (image up) at the truth.
  const Eigen::Vector3d up = -Eigen::Vector3d::UnitY();
  double lowest = 1e9;
  for (const Eigen::Vector3d& p : v.model->points())
    lowest = std::min(lowest, up.dot(v.T_truth * p));
  ImageAgreement plain(v.camera, v.clean.points, v.model->points(), 6, 0.015, 0.0);
  ImageAgreement resting = plain;
  resting.set_support(up, -lowest, 0.01, 0.5);
  EXPECT_NEAR(resting.cost(v.T_truth), plain.cost(v.T_truth), 1e-12);  // resting on it: no cost
  for (const double lift : {0.002, 0.005, 0.02, -0.004}) {
    Eigen::Isometry3d lifted = v.T_truth;
    lifted.translation() += lift * up;
    EXPECT_NEAR(resting.cost(lifted) - plain.cost(lifted),
                0.5 * std::min(std::abs(lift), 0.01) / 0.01, 1e-9)
        << lift;
  }
}

Input input_of(const NoisyView& v, const Eigen::Isometry3d& start) {
  Input in;
  in.model = v.model.get();
  in.scene = v.noisy;
  in.T_scene_model_init = start;
  in.T_scene_model = registration::icp(*v.model, v.noisy, start, in.icp).T_scene_model;
  in.up_scene = -Eigen::Vector3d::UnitY();
  in.camera = v.camera;
  return in;
}

TEST(RobustIcp, RecoversFromAFarPriorOnRayDisplacedPatches) {
  RobustIcpConfig config;
  config.yaw_starts = 0;
  const RobustIcp mitigation(config);
  int better = 0, good = 0, icp_good = 0;
  const int n = 8;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    const NoisyView v = noisy_view(seed);
    const Input in = input_of(v, offset_pose(v.T_truth, seed, 0.025, 20 * kDeg));
    const double before = metrics::adds_error(v.dense, in.T_scene_model, v.T_truth);
    RobustIcp copy = mitigation;
    const Result r = copy.run(in, {});
    const double after = metrics::adds_error(v.dense, r.T_scene_model, v.T_truth);
    EXPECT_EQ(r.stop, StopReason::finished) << r.message;
    EXPECT_EQ(r.scene.size(), in.scene.size());  // judged on the cloud as captured
    ASSERT_FALSE(r.trace.empty());
    EXPECT_EQ(r.trace.back().what, "image agreement");
    better += after < before;
    good += after < 0.005;
    icp_good += before < 0.005;
  }
  EXPECT_GE(better, n - 2);
  EXPECT_GT(good, icp_good);
  EXPECT_GE(good, n / 2);
}

TEST(RobustIcp, NeverScoresBelowTheIncomingEstimateAndSkipsTheImageWithoutACamera) {
  const NoisyView v = noisy_view(11);
  Input in = input_of(v, offset_pose(v.T_truth, 11, 0.02, 15 * kDeg));
  RobustIcpConfig config;
  config.image_evaluations = 0;
  RobustIcp icp_only(config);
  const Result r = icp_only.run(in, {});
  const double incoming =
      consensus(*v.model, registration::IcpScene(v.noisy, in.icp.voxel_size).points(),
                in.T_scene_model, config.inlier_distance);
  EXPECT_GE(r.score, incoming);
  for (const Step& s : r.trace) EXPECT_NE(s.what, "image agreement");
  // Without the camera the image phase cannot run either; with a budget of one evaluation only
  // the estimate's start runs.
  in.camera.reset();
  RobustIcp full;
  const Result limited = full.run(in, {1, 0.0, 0});
  EXPECT_EQ(limited.evaluations, 1);
  EXPECT_EQ(limited.stop, StopReason::evaluations);
  for (const Step& s : limited.trace) EXPECT_NE(s.what, "image agreement");
}

// The L-block resting on a table (world z = 0) and a movable camera that captures wherever it is
// asked (unless unreachable). The block's surface has three reflective spots (3.5 cm, object
// frame): every view, the scene camera's included, sees their points pushed 3 cm along its own
// rays, alternately nearer and farther.
class ReflectiveTable : public ViewSource {
 public:
  explicit ReflectiveTable(std::uint64_t seed) {
    const NoisyView block = noisy_view(seed);  // its mesh and model; its pose is not used
    mesh = block.mesh;
    dense = block.dense;
    model = std::make_unique<registration::ModelIndex>(block.model->points());
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    T_world_object = geometry::pose_from_xyz_rpy(
        Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.025), 0.0, 0.0, M_PI * u(rng));
    T_world_scene = testing::looking_at(T_world_object.translation(), 0.6, 0.8, 0.5 * u(rng), 0.0);
    const geometry::PointCloud seen = testing::single_view(mesh, T_camera_object(T_world_scene));
    for (int k = 0; k < 4; ++k)
      spots.push_back(
          T_world_object.inverse() * T_world_scene *
          seen.points[static_cast<std::size_t>((u(rng) + 1.0) / 2.0 * (seen.size() - 1))]);
  }
  Eigen::Isometry3d T_camera_object(const Eigen::Isometry3d& T_world_cam) const {
    return T_world_cam.inverse() * T_world_object;
  }
  // A capture from T_world_cam, its camera's frame, every third pixel.
  geometry::PointCloud capture(const Eigen::Isometry3d& T_world_cam) const {
    const Eigen::Isometry3d T_cam_object = T_camera_object(T_world_cam);
    const geometry::PointCloud view = testing::single_view(mesh, T_cam_object);
    geometry::PointCloud out;
    for (std::size_t i = 0; i < view.size(); i += 3) {
      Eigen::Vector3d p = view.points[i];
      const Eigen::Vector3d on_object = T_cam_object.inverse() * p;
      for (std::size_t k = 0; k < spots.size(); ++k) {
        if ((on_object - spots[k]).norm() < 0.045) {
          p += (k % 2 == 0 ? 0.03 : -0.03) * p.normalized();
          break;
        }
      }
      out.points.push_back(p);
    }
    return out;
  }
  Eigen::Isometry3d current_view() override { return T_world_scene; }
  ViewAttempt capture_from(const Eigen::Isometry3d& T_world_cam) override {
    asked.push_back(T_world_cam);
    if (!reachable) return {std::nullopt, "unreachable"};
    View v;
    v.T_world_cam = T_world_cam;
    v.points_world = geometry::transformed(capture(T_world_cam), T_world_cam);
    v.camera = geometry::PinholeCamera{};
    return {v, ""};
  }
  Input input(const Eigen::Isometry3d& start) const {
    Input in;
    in.model = model.get();
    in.scene = capture(T_world_scene);
    in.T_world_scene = T_world_scene;
    in.T_scene_model_init = start;
    in.T_scene_model = registration::icp(*model, in.scene, start, in.icp).T_scene_model;
    in.up_scene = T_world_scene.linear().transpose() * Eigen::Vector3d::UnitZ();
    in.camera = geometry::PinholeCamera{};
    const Eigen::Vector3d table_in_scene = T_world_scene.inverse() * Eigen::Vector3d::Zero();
    in.support = SupportPlane{in.up_scene, -in.up_scene.dot(table_in_scene)};
    return in;
  }
  Eigen::Isometry3d truth() const { return T_camera_object(T_world_scene); }

  geometry::TriangleMesh mesh;
  std::vector<Eigen::Vector3d> dense;
  std::unique_ptr<registration::ModelIndex> model;
  Eigen::Isometry3d T_world_object, T_world_scene;
  std::vector<Eigen::Vector3d> spots;
  std::vector<Eigen::Isometry3d> asked;
  bool reachable = true;
};

TEST(RobustIcp, OtherViewsPinDownWhatOneViewsSilhouetteCannot) {
  RobustIcpConfig with_views;
  with_views.views = 2;
  int one_good = 0, all_good = 0;
  const int n = 8;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    ReflectiveTable table(seed);
    const Input in = table.input(offset_pose(table.truth(), seed, 0.03, 25 * kDeg));
    const Result one = RobustIcp().run(in, {});
    const Result all = RobustIcp(with_views, &table).run(in, {});
    EXPECT_EQ(one.views, 0);
    EXPECT_EQ(all.views, 2) << seed;
    EXPECT_TRUE(all.scene_is_input_view);
    EXPECT_FALSE(all.refit);
    EXPECT_EQ(all.scene.size(), in.scene.size());
    ASSERT_FALSE(all.trace.empty());
    EXPECT_EQ(all.trace.back().what, "agreement in 3 images") << seed;
    const double one_error = metrics::adds_error(table.dense, one.T_scene_model, table.truth());
    const double all_error = metrics::adds_error(table.dense, all.T_scene_model, table.truth());
    one_good += one_error < 0.002;
    all_good += all_error < 0.002;
    // The views were asked for round the target, 0.4 m off, 50 degrees up, looking at it.
    ASSERT_EQ(table.asked.size(), 2u);
    const Eigen::Vector3d centre = table.T_world_object * geometry::centroid(table.model->points());
    for (const Eigen::Isometry3d& T : table.asked) {
      const Eigen::Vector3d towards = centre - T.translation();
      EXPECT_NEAR(towards.norm(), 0.4, 0.04) << seed;
      EXPECT_NEAR(std::asin(-towards.normalized().z()), 50 * kDeg, 5 * kDeg) << seed;
      EXPECT_LT(std::acos(std::min(1.0, towards.normalized().dot(T.linear().col(2)))), 6 * kDeg);
      EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-9);
    }
  }
  // Measured: every multi-view estimate within 1.3 mm, the single view's 1.2-7.1 mm.
  EXPECT_GE(all_good, n - 1);
  EXPECT_GE(all_good, one_good + 3);
}

TEST(RobustIcp, ViewsItCannotTakeLeaveTheOneViewResult) {
  ReflectiveTable table(4);
  const Input in = table.input(offset_pose(table.truth(), 4, 0.02, 15 * kDeg));
  RobustIcpConfig config;
  config.views = 2;
  const Result one = RobustIcp().run(in, {});
  // Unreachable: every direction asked for, none taken, the one-view answer.
  table.reachable = false;
  const Result none = RobustIcp(config, &table).run(in, {});
  EXPECT_EQ(table.asked.size(), config.view_azimuths.size());
  EXPECT_EQ(none.views, 0);
  EXPECT_TRUE(none.T_scene_model.isApprox(one.T_scene_model, 1e-12));
  // The budget's views cap the mitigation's own; no table, no views.
  table.reachable = true;
  table.asked.clear();
  EXPECT_EQ(RobustIcp(config, &table).run(in, {0, 0.0, 1}).views, 1);
  Input no_table = in;
  no_table.support.reset();
  table.asked.clear();
  EXPECT_EQ(RobustIcp(config, &table).run(no_table, {}).views, 0);
  EXPECT_TRUE(table.asked.empty());
}

TEST(RobustIcp, RefusesWhatItCannotRunOn) {
  RobustIcp m;
  Input none;
  EXPECT_THROW(m.run(none, {}), InputError);
  const NoisyView v = noisy_view(3);
  Input tiny = input_of(v, v.T_truth);
  tiny.scene.points.resize(5);
  const Result r = m.run(tiny, {});
  EXPECT_EQ(r.stop, StopReason::not_applicable);
  EXPECT_TRUE(r.T_scene_model.isApprox(tiny.T_scene_model));
}

}  // namespace
}  // namespace posetriage::core::mitigation
