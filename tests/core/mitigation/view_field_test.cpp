// Next-best-view's planners on synthetic scenes: the TGV field moves the camera away from an
// occluder and vanishes without one; occluder extraction finds a board and ignores the table and
// the target; the discrete planner finds a clearer view; NextBestView keeps to its view budget,
// skips unreachable views and reports them, and re-estimates from the new view.

#include "core/mitigation/view_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <tuple>

#include "core/metrics/pose_error.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::mitigation {
namespace {

// Points on the faces of a box (edges `size`, m) centred at `centre`, about `step` apart.
std::vector<Eigen::Vector3d> box_surface(const Eigen::Vector3d& size, const Eigen::Vector3d& centre,
                                         double step) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d h = size / 2.0;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = std::max(1, static_cast<int>(std::round(size[a] / step)));
    const int nb = std::max(1, static_cast<int>(std::round(size[b] / step)));
    for (double side : {-1.0, 1.0}) {
      for (int i = 0; i <= na; ++i) {
        for (int j = 0; j <= nb; ++j) {
          Eigen::Vector3d p;
          p[axis] = side * h[axis];
          p[a] = -h[a] + size[a] * i / na;
          p[b] = -h[b] + size[b] * j / nb;
          points.push_back(centre + p);
        }
      }
    }
  }
  return points;
}

// The table (z = 0) around the origin.
std::vector<Eigen::Vector3d> table_points() {
  std::vector<Eigen::Vector3d> points;
  for (double x = -0.3; x <= 0.3; x += 0.005) {
    for (double y = -0.3; y <= 0.3; y += 0.005) points.emplace_back(x, y, 0.0);
  }
  return points;
}

// A scene for the planners: a 10 x 10 x 15 cm target on the table at the origin and a board
// 12 cm towards the camera (which looks from +x, 40 deg up).
struct BoardScene {
  Eigen::Vector3d target_size{0.10, 0.10, 0.15};
  Eigen::Vector3d target_centre{0.0, 0.0, 0.075};
  Eigen::Vector3d board_size{0.02, 0.18, 0.22};
  Eigen::Vector3d board_centre{0.12, 0.0, 0.11};
  Eigen::Vector3d camera =
      Eigen::Vector3d(0.0, 0.0, 0.075) + 0.6 * Eigen::Vector3d(std::cos(0.7), 0.0, std::sin(0.7));
  std::vector<Eigen::Vector3d> model =
      box_surface(target_size, Eigen::Vector3d::Zero(), 0.005);  // object frame

  TargetRegion target() const {
    TargetRegion t;
    t.centre = target_centre;
    t.radius = target_size.norm() / 2.0;
    for (const Eigen::Vector3d& p : model) t.surface.push_back(p + target_centre);
    return t;
  }
  std::vector<Eigen::Vector3d> cloud(bool with_board = true) const {
    std::vector<Eigen::Vector3d> points = table_points();
    for (const Eigen::Vector3d& p : model) points.push_back(p + target_centre);
    if (with_board) {
      for (const Eigen::Vector3d& p : box_surface(board_size, board_centre, 0.005))
        points.push_back(p);
    }
    return points;
  }
};

// An occluder box from its centre and edge lengths (axis-aligned).
Occluder box_occluder(const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
  Occluder o;
  o.centre = centre;
  o.half_extents = size / 2.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
    o.corners[c] = centre + s.cwiseProduct(o.half_extents);
  }
  o.points = 100;
  return o;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// (elevation rad, azimuth rad, fraction of the way from camera to target, sideways m, upwards m)
using Placement = std::tuple<double, double, double, double, double>;
class FieldAwayFromOccluder : public testing::TestWithParam<Placement> {};

TEST_P(FieldAwayFromOccluder, EveryStepTurnsTheSightLineAwayFromTheOccluder) {
  const auto [elevation, azimuth, fraction, sideways, upwards] = GetParam();
  const Eigen::Vector3d target(0.0, 0.0, 0.08);
  // The free field: no elevation limit in the way of the ten steps.
  ViewFieldConfig config;
  config.min_elevation = -1.0;
  config.equator_band = 0.0;
  const Eigen::Vector3d camera =
      target + config.radius * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                               std::cos(elevation) * std::sin(azimuth),
                                               std::sin(elevation));
  // A small box near the line of sight, off it sideways and up by the given amounts.
  const Eigen::Vector3d sight = (target - camera).normalized();
  const Eigen::Vector3d side = sight.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d lift = side.cross(sight);
  const Eigen::Vector3d centre =
      camera + fraction * (target - camera) + sideways * side + upwards * lift;
  const std::vector<Eigen::Vector3d> p1 =
      occluder_points({box_occluder(centre, Eigen::Vector3d::Constant(0.04))});

  // Ten steps: the angle at the camera between the target and the occluder grows every time.
  Eigen::Vector3d eye = camera;
  double angle = angle_between(target - eye, centre - eye);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector3d v = view_field(eye, target, p1);
    ASSERT_GT(v.norm(), 0.0);
    const Eigen::Vector3d next = field_step(eye, target, v, Eigen::Vector3d::UnitZ(), config);
    const double next_angle = angle_between(target - next, centre - next);
    EXPECT_GT(next_angle, angle) << "step " << k;
    EXPECT_NEAR((next - target).norm(), config.radius, 1e-9);
    eye = next;
    angle = next_angle;
  }
}

INSTANTIATE_TEST_SUITE_P(Placements, FieldAwayFromOccluder,
                         testing::Combine(testing::Values(0.5, 0.9, 1.2),
                                          testing::Values(0.0, 2.0, -2.5),
                                          testing::Values(0.4, 0.7),
                                          testing::Values(-0.02, 0.0, 0.03),
                                          testing::Values(-0.03, 0.01)));

TEST(ViewField, VanishesWhenNothingIsBetweenCameraAndTarget) {
  const BoardScene scene;
  const std::vector<Occluder> occluders =
      extract_occluders(scene.cloud(false), scene.camera, scene.target());
  EXPECT_TRUE(occluders.empty());
  const ViewFieldConfig config;
  const Eigen::Vector3d v =
      view_field(scene.camera, scene.target_centre, occluder_points(occluders));
  EXPECT_LT(v.norm(), config.stagnation);
  const FieldPath path =
      integrate_field(scene.camera, scene.target_centre, {}, Eigen::Vector3d::UnitZ(), config);
  EXPECT_TRUE(path.stagnated);
  EXPECT_EQ(path.positions.size(), 1u);
}

TEST(ViewField, VanishesForAnOccluderBehindTheTarget) {
  // The same board on the far side of the target does not hide it.
  BoardScene scene;
  scene.board_centre.x() = -0.12;
  EXPECT_TRUE(extract_occluders(scene.cloud(), scene.camera, scene.target()).empty());
}

TEST(ViewField, StaysOnTheHemisphereAboveTheMinimumElevation) {
  const Eigen::Vector3d target(0.0, 0.0, 0.08);
  ViewFieldConfig config;
  // An occluder above the line of sight pushes the camera down: it stops at the floor.
  const Eigen::Vector3d camera =
      target + config.radius * Eigen::Vector3d(std::cos(0.7), 0.0, std::sin(0.7));
  const std::vector<Eigen::Vector3d> p1 = occluder_points({box_occluder(
      0.5 * (camera + target) + Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d::Constant(0.04))});
  const FieldPath path = integrate_field(camera, target, p1, Eigen::Vector3d::UnitZ(), config);
  for (const Eigen::Vector3d& p : path.positions) {
    EXPECT_NEAR((p - target).norm(), config.radius, 1e-9);
    EXPECT_GE(std::asin((p - target).z() / config.radius), config.min_elevation - 1e-9);
  }
}

TEST(OccluderExtraction, FindsTheBoardAndIgnoresTableAndTarget) {
  const BoardScene scene;
  const TargetRegion target = scene.target();
  const std::vector<Occluder> occluders = extract_occluders(scene.cloud(), scene.camera, target);
  ASSERT_EQ(occluders.size(), 1u);
  const Occluder& board = occluders.front();
  // Its box lies within the board (grown by a voxel) and is not a sliver of it.
  const Eigen::AlignedBox3d truth(
      scene.board_centre - scene.board_size / 2 - Eigen::Vector3d::Constant(0.006),
      scene.board_centre + scene.board_size / 2 + Eigen::Vector3d::Constant(0.006));
  for (const Eigen::Vector3d& c : board.corners) EXPECT_TRUE(truth.contains(c)) << c.transpose();
  EXPECT_GT(2.0 * board.half_extents.maxCoeff(), 0.1);
  // No target or table point is inside it.
  for (const Eigen::Vector3d& p : target.surface) EXPECT_FALSE(board.contains(p)) << p.transpose();
  for (const Eigen::Vector3d& p : table_points()) ASSERT_FALSE(board.contains(p)) << p.transpose();
  // Nine field points per occluder.
  EXPECT_EQ(occluder_points(occluders).size(), 9u);
}

TEST(LookAt, IsOpenCvWithImageYDownAndHandlesTheTopView) {
  const Eigen::Isometry3d T = look_at(Eigen::Vector3d(1, 0, 1), Eigen::Vector3d::Zero());
  EXPECT_TRUE((T.linear().col(2) - Eigen::Vector3d(-1, 0, -1).normalized()).norm() < 1e-9);
  EXPECT_LT(T.linear().col(1).z(), 0.0);  // image y points down in the world
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-9);
  const Eigen::Isometry3d top = look_at(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
  EXPECT_TRUE(top.linear().allFinite());
  EXPECT_NEAR(top.linear().determinant(), 1.0, 1e-9);
  EXPECT_NEAR(top.linear().col(2).z(), -1.0, 1e-9);
}

TEST(DiscretePlanner, PicksAViewThatSeesMoreOfTheTargetThanTheStart) {
  const BoardScene scene;
  const TargetRegion target = scene.target();
  const DiscreteViewConfig config;
  const std::vector<ViewCandidate> views = rank_views(scene.cloud(), target, config);
  ASSERT_FALSE(views.empty());
  for (std::size_t i = 1; i < views.size(); ++i)
    EXPECT_GE(views[i - 1].visible_fraction, views[i].visible_fraction);
  // The start, scored the same way on the same sphere.
  const std::vector<Eigen::Vector3d> board =
      box_surface(scene.board_size, scene.board_centre, 0.005);
  const Occupancy occupancy(board, config.voxel_size);
  const std::vector<Eigen::Vector3d> normals = outward_normals(target.surface);
  const Eigen::Vector3d start =
      scene.target_centre + config.radius * (scene.camera - scene.target_centre).normalized();
  const double from_start =
      expected_visible_fraction(occupancy, target.surface, normals, start, config.surface_margin);
  const double from_best = expected_visible_fraction(occupancy, target.surface, normals,
                                                     views.front().eye, config.surface_margin);
  EXPECT_GT(from_best, from_start + 0.1) << "start " << from_start << ", best " << from_best;
  // The unblocked model sees about half of a box from anywhere: the board blocks the start.
  const Occupancy empty({}, config.voxel_size);
  EXPECT_GT(expected_visible_fraction(empty, target.surface, normals, start, config.surface_margin),
            from_start + 0.1);
}

using WorldFn = std::function<std::vector<Eigen::Vector3d>(const Eigen::Isometry3d&)>;

// A camera in a synthetic world: a reachable view captures `world` (a function of the pose, or
// fixed points); views that `reachable` rejects (pose, request number) are unreachable.
class FakeViewSource : public ViewSource {
 public:
  FakeViewSource(std::vector<Eigen::Vector3d> world,
                 std::function<bool(const Eigen::Isometry3d&, int)> reachable)
      : world_([world](const Eigen::Isometry3d&) { return world; }),
        reachable_(std::move(reachable)) {}
  FakeViewSource(WorldFn world, std::function<bool(const Eigen::Isometry3d&, int)> reachable)
      : world_(std::move(world)), reachable_(std::move(reachable)) {}
  Eigen::Isometry3d current_view() override { return Eigen::Isometry3d::Identity(); }
  ViewAttempt capture_from(const Eigen::Isometry3d& T_world_cam) override {
    ViewAttempt a;
    if (!reachable_(T_world_cam, requests_++)) {
      a.reason = "fake unreachable";
      return a;
    }
    ++captures_;
    View v;
    v.T_world_cam = T_world_cam;
    v.points_world.points = world_(T_world_cam);
    a.view = v;
    return a;
  }
  int captures_ = 0;
  int requests_ = 0;

 private:
  WorldFn world_;
  std::function<bool(const Eigen::Isometry3d&, int)> reachable_;
};

// The board scene as the mitigation gets it: the scene camera's frame, its cloud (board, table,
// target) and an estimate 2 cm and 2 deg off.
struct NbvCase {
  BoardScene scene;
  registration::ModelIndex index{scene.model};
  Eigen::Isometry3d T_world_scene = look_at(scene.camera, scene.target_centre);
  Eigen::Isometry3d T_world_truth =
      Eigen::Translation3d(scene.target_centre) * Eigen::Isometry3d::Identity();
  Input input() const {
    Input in;
    in.model = &index;
    const Eigen::Isometry3d T_scene_world = T_world_scene.inverse();
    in.T_world_scene = T_world_scene;
    in.full_scene.points = geometry::transformed(scene.cloud(), T_scene_world);
    in.scene = in.full_scene;
    Eigen::Isometry3d off = T_world_truth;
    off.translation() += Eigen::Vector3d(0.012, -0.015, 0.006);
    off.linear() = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    in.T_scene_model_init = in.T_scene_model = T_scene_world * off;
    in.up_scene = T_scene_world.linear() * Eigen::Vector3d::UnitZ();
    return in;
  }
  // The world without the board: what a clear view of the target shows.
  std::vector<Eigen::Vector3d> clear_view() const { return scene.cloud(false); }
};

class NextBestViewBudget : public testing::TestWithParam<ViewPlanner> {};

TEST_P(NextBestViewBudget, CapturesNoMoreViewsThanTheBudgetAllows) {
  const NbvCase c;
  for (int views : {1, 2, 3}) {
    // Every view shows a box in its line of sight, so the mitigation would go on if it could.
    const WorldFn world = [&](const Eigen::Isometry3d& T_world_cam) {
      std::vector<Eigen::Vector3d> points = c.clear_view();
      // Half-way along the line of sight, 3 cm to the side of it.
      const Eigen::Vector3d centre = c.scene.target_centre +
                                     0.5 * (T_world_cam.translation() - c.scene.target_centre) +
                                     0.03 * T_world_cam.linear().col(0);
      for (const Eigen::Vector3d& p : box_surface(Eigen::Vector3d::Constant(0.06), centre, 0.005))
        points.push_back(p);
      return points;
    };
    FakeViewSource source(world, [](const Eigen::Isometry3d&, int) { return true; });
    NextBestViewConfig config;
    config.planner = GetParam();
    config.max_views = 5;
    NextBestView nbv(source, config);
    Budget budget;
    budget.max_views = views;
    const Result r = nbv.run(c.input(), budget);
    EXPECT_LE(r.views, views);
    EXPECT_EQ(r.views, source.captures_);
    EXPECT_EQ(r.views, views) << r.message;
    EXPECT_EQ(r.stop, StopReason::views) << r.message;
  }
}

TEST_P(NextBestViewBudget, SkipsUnreachableViewsAndSaysWhy) {
  const NbvCase c;
  // The first two requests fail; the third is reached.
  FakeViewSource source(c.clear_view(),
                        [](const Eigen::Isometry3d&, int request) { return request >= 2; });
  NextBestViewConfig config;
  config.planner = GetParam();
  NextBestView nbv(source, config);
  const Result r = nbv.run(c.input(), Budget{});
  EXPECT_EQ(source.requests_, 3);
  EXPECT_EQ(r.views, 1);
  int skipped = 0;
  for (const Step& s : r.trace)
    skipped += s.what.find("view skipped: fake unreachable") != std::string::npos;
  EXPECT_EQ(skipped, 2);
  EXPECT_EQ(r.stop, StopReason::finished) << r.message;
}

TEST_P(NextBestViewBudget, FailsWithTheInputsEstimateWhenNoViewIsReachable) {
  const NbvCase c;
  FakeViewSource source(c.clear_view(), [](const Eigen::Isometry3d&, int) { return false; });
  NextBestViewConfig config;
  config.planner = GetParam();
  config.max_attempts = 5;
  NextBestView nbv(source, config);
  const Input in = c.input();
  const Result r = nbv.run(in, Budget{});
  EXPECT_EQ(r.stop, StopReason::failed);
  EXPECT_EQ(r.views, 0);
  EXPECT_LE(source.requests_, 5);
  EXPECT_NE(r.message.find("fake unreachable"), std::string::npos) << r.message;
  EXPECT_TRUE(r.T_scene_model.isApprox(in.T_scene_model));
  EXPECT_EQ(r.scene.size(), in.scene.size());
}

TEST_P(NextBestViewBudget, ReestimatesFromTheClearViewInTheInputsSceneFrame) {
  const NbvCase c;
  FakeViewSource source(c.clear_view(), [](const Eigen::Isometry3d&, int) { return true; });
  NextBestViewConfig config;
  config.planner = GetParam();
  NextBestView nbv(source, config);
  const Input in = c.input();
  const Result r = nbv.run(in, Budget{});
  EXPECT_EQ(r.views, 1) << r.message;
  EXPECT_EQ(r.stop, StopReason::finished) << r.message;
  const Eigen::Isometry3d T_scene_truth = c.T_world_scene.inverse() * c.T_world_truth;
  const double before = metrics::adds_error(c.scene.model, in.T_scene_model, T_scene_truth);
  const double after = metrics::adds_error(c.scene.model, r.T_scene_model, T_scene_truth);
  EXPECT_GT(before, 0.005);
  EXPECT_LT(after, 0.004) << r.message;
  EXPECT_LT(after, 0.5 * before);
  // The new cloud is the target's (scene frame): no table, no board.
  for (const Eigen::Vector3d& p : r.scene.points) {
    EXPECT_GT((c.T_world_scene * p).z(), 0.004);
    EXPECT_LT((c.T_world_scene * p - c.scene.target_centre).norm(), 0.15);
  }
}

TEST(NextBestView, IsNotApplicableWithoutAnOccluder) {
  NbvCase c;
  Input in = c.input();
  in.full_scene.points = geometry::transformed(c.clear_view(), c.T_world_scene.inverse());
  in.scene = in.full_scene;
  FakeViewSource source(c.clear_view(), [](const Eigen::Isometry3d&, int) { return true; });
  NextBestView nbv(source);
  const Result r = nbv.run(in, Budget{});
  EXPECT_EQ(r.stop, StopReason::not_applicable);
  EXPECT_EQ(source.requests_, 0);
  EXPECT_EQ(nbv.name(), "next_best_view");
  EXPECT_EQ(nbv.source(), ErrorCase::occlusion);
}

// An estimate ICP pulled away from the target (here 25 cm aside): nothing stands in front of it,
// but the board stands in front of the target where the hypothesis expects it. The view is
// planned and cut about that.
TEST(NextBestView, LooksInFrontOfTheHypothesisWhenNothingStandsInFrontOfTheEstimate) {
  const NbvCase c;
  Input in = c.input();
  Eigen::Isometry3d aside = c.T_world_truth;
  aside.translation() += Eigen::Vector3d(0.0, 0.25, 0.0);
  in.T_scene_model = c.T_world_scene.inverse() * aside;
  const Eigen::Isometry3d T_scene_truth = c.T_world_scene.inverse() * c.T_world_truth;
  for (const bool at_hypothesis : {false, true}) {
    FakeViewSource source(c.clear_view(), [](const Eigen::Isometry3d&, int) { return true; });
    NextBestViewConfig config;
    config.occluders_at_hypothesis = at_hypothesis;
    NextBestView nbv(source, config);
    const Result r = nbv.run(in, Budget{});
    if (!at_hypothesis) {
      EXPECT_EQ(r.stop, StopReason::not_applicable) << r.message;
      EXPECT_EQ(source.requests_, 0);
      continue;
    }
    EXPECT_GE(r.views, 1) << r.message;
    EXPECT_LT(metrics::adds_error(c.scene.model, r.T_scene_model, T_scene_truth), 0.004)
        << r.message;
    ASSERT_FALSE(r.trace.empty());
    EXPECT_EQ(r.trace.front().what, "occluders found in front of the hypothesis, not the estimate");
  }
  // With the hypothesis where the estimate is, there is nothing else to look at.
  in.T_scene_model_init = in.T_scene_model;
  FakeViewSource source(c.clear_view(), [](const Eigen::Isometry3d&, int) { return true; });
  EXPECT_EQ(NextBestView(source).run(in, Budget{}).stop, StopReason::not_applicable);
}

// An estimate 25 cm behind the target: things stand in front of it (the target itself among
// them), but the new view's cut about it holds nothing. The cut is tried once more about the
// hypothesis, where the target is.
TEST(NextBestView, CutsANewViewAboutTheHypothesisWhenTheEstimatesCutIsEmpty) {
  const NbvCase c;
  Input in = c.input();
  Eigen::Isometry3d behind = c.T_world_truth;
  behind.translation() += Eigen::Vector3d(-0.25, 0.0, 0.0);
  in.T_scene_model = c.T_world_scene.inverse() * behind;
  const Eigen::Isometry3d T_scene_truth = c.T_world_scene.inverse() * c.T_world_truth;
  for (const bool at_hypothesis : {false, true}) {
    FakeViewSource source(c.clear_view(), [](const Eigen::Isometry3d&, int) { return true; });
    NextBestViewConfig config;
    config.occluders_at_hypothesis = at_hypothesis;
    config.max_views = 1;
    const Result r = NextBestView(source, config).run(in, Budget{});
    EXPECT_EQ(r.views, 1) << r.message;
    bool empty_cut = false;
    for (const Step& step : r.trace)
      empty_cut = empty_cut || step.what == "view 1: only 0 target points, not used";
    EXPECT_TRUE(empty_cut) << r.message;
    if (!at_hypothesis) {
      EXPECT_EQ(r.stop, StopReason::views) << r.message;
      EXPECT_NE(r.message.find("no usable view"), std::string::npos) << r.message;
      EXPECT_TRUE(r.T_scene_model.isApprox(in.T_scene_model));
    } else {
      EXPECT_LT(metrics::adds_error(c.scene.model, r.T_scene_model, T_scene_truth), 0.004)
          << r.message;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, NextBestViewBudget,
                         testing::Values(ViewPlanner::field, ViewPlanner::discrete),
                         [](const testing::TestParamInfo<ViewPlanner>& info) {
                           return std::string(to_string(info.param));
                         });

}  // namespace
}  // namespace posetriage::core::mitigation
