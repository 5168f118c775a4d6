// Grasp execution in simulation with the ground-truth pose: analytic grasps of the built-in
// primitives and antipodal grasps of the YCB meshes succeed across seeds; a pose far off fails
// with a reason. The antipodal sampler's properties on a box, and its hand against the MJCF's.

#include "robot/grasp.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "core/registration/icp.hpp"
#include "robot/mujoco/panda_mjcf.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "sim/mujoco_model.hpp"
#include "sim/scene_generator.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::robot {
namespace {

scenes::ObjectSpec box(const std::string& name, Eigen::Vector3d size, double mass) {
  scenes::ObjectSpec o;
  o.name = name;
  o.shape = scenes::ShapeKind::box;
  o.size = size;
  o.mass = mass;
  return o;
}

scenes::ObjectSpec can(const std::string& name, double diameter, double height, double mass) {
  scenes::ObjectSpec o;
  o.name = name;
  o.shape = scenes::ShapeKind::cylinder;
  o.size = Eigen::Vector3d(diameter, diameter, height);
  o.mass = mass;
  o.friction = 0.8;
  return o;
}

scenes::ObjectCatalog catalog() {
  return {{box("cracker_box", {0.060, 0.158, 0.210}, 0.411),
           box("sugar_box", {0.038, 0.089, 0.175}, 0.514),
           can("tomato_soup_can", 0.066, 0.101, 0.349),
           box("gelatin_box", {0.028, 0.085, 0.073}, 0.097),
           box("potted_meat_can", {0.050, 0.097, 0.082}, 0.370),
           box("foam_brick", {0.050, 0.075, 0.050}, 0.028)}};
}

// The YCB meshes of ../shared/ycb with objects.yaml's masses and frictions.
scenes::ObjectSpec ycb(const std::string& name, const std::string& folder, double mass,
                       double friction) {
  scenes::ObjectSpec o;
  o.name = name;
  o.shape = scenes::ShapeKind::mesh;
  o.visual_mesh = testing::ycb_mesh_path(folder);  // fails the test, naming the folder, if missing
  o.collision_mesh = testing::ycb_dir() + "/" + folder + "/collision.obj";
  o.mass = mass;
  o.friction = friction;
  return o;
}

scenes::ObjectCatalog ycb_catalog() {
  return {{ycb("ycb_cracker_box", "003_cracker_box", 0.411, 0.5),
           ycb("ycb_tomato_soup_can", "005_tomato_soup_can", 0.349, 0.8),
           ycb("ycb_gelatin_box", "009_gelatin_box", 0.097, 0.3),
           ycb("ycb_potted_meat_can", "010_potted_meat_can", 0.370, 0.6),
           ycb("ycb_foam_brick", "061_foam_brick", 0.028, 0.5)}};
}

class GraspTest : public testing::MujocoTest {};

TEST_F(GraspTest, GroundTruthGraspsOfThePrimitivesSucceed) {
  const scenes::ObjectCatalog objects = catalog();
  std::map<std::string, int> successes;
  constexpr int kSeeds = 3;
  for (const scenes::ObjectSpec& o : objects.objects) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      sim::SceneGeneratorConfig config;
      config.target = o.name;
      mujoco::SimRobot robot(
          sim::generate_scene(objects, config, 11, static_cast<std::uint64_t>(seed)));
      const GraspResult r = execute_grasp(robot, o, 1, robot.world().T_world_object(1));
      successes[o.name] += r.outcome == GraspOutcome::success;
      EXPECT_EQ(r.outcome, GraspOutcome::success)
          << o.name << " seed " << seed << ": " << r.message;
      EXPECT_GT(r.lift, 0.05);
      EXPECT_NEAR(r.width, r.grasp.width, 0.006) << o.name;  // the jaws hold the object, not less
    }
  }
  for (const auto& [name, n] : successes) EXPECT_EQ(n, kSeeds) << name;
}

// Needs ../shared/ycb. The antipodal grasps of the real scans, executed with the true pose: the
// grasp itself must not be what fails a pose estimate's label.
TEST_F(GraspTest, GroundTruthGraspsOfTheYcbMeshesSucceed) {
  const scenes::ObjectCatalog objects = ycb_catalog();
  ASSERT_FALSE(HasFailure()) << "the YCB meshes are missing";
  constexpr int kSeeds = 8;
  for (const scenes::ObjectSpec& o : objects.objects) {
    ASSERT_FALSE(object_grasps(o).empty()) << o.name;
    int successes = 0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      sim::SceneGeneratorConfig config;
      config.target = o.name;
      mujoco::SimRobot robot(
          sim::generate_scene(objects, config, 11, static_cast<std::uint64_t>(seed)));
      const GraspResult r = execute_grasp(robot, o, 1, robot.world().T_world_object(1));
      successes += r.outcome == GraspOutcome::success;
      EXPECT_EQ(r.outcome, GraspOutcome::success)
          << o.name << " seed " << seed << ": " << r.message;
      EXPECT_GT(r.width, 0.5 * r.grasp.width) << o.name;  // the jaws hold the object, not nothing
    }
    EXPECT_GE(successes, 0.95 * kSeeds) << o.name;
  }
  // The master chef can (9.9 cm across its collision hull) does not fit the 8 cm hand.
  const scenes::ObjectSpec chef = ycb("ycb_master_chef_can", "002_master_chef_can", 0.404, 0.5);
  EXPECT_TRUE(object_grasps(chef).empty());
}

// A nearly symmetric scan estimated upside down (ADD-S cannot tell) is still grasped from above:
// the grasps come from every side and the table is checked in the world. Needs ../shared/ycb.
// The estimate: the scan turned half about a horizontal axis through its middle, then ICP on
// the true surface.
TEST_F(GraspTest, AnUpsideDownEstimateOfASymmetricMeshIsStillGraspedFromAbove) {
  const scenes::ObjectCatalog objects = ycb_catalog();
  ASSERT_FALSE(HasFailure()) << "the YCB meshes are missing";
  for (const char* name : {"ycb_gelatin_box", "ycb_foam_brick"}) {
    const scenes::ObjectSpec& o = objects.find(name);
    const Eigen::Vector3d centre =
        core::geometry::bounds(scenes::surface_mesh(o).vertices).center();
    for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)}) {
      sim::SceneGeneratorConfig config;
      config.target = name;
      mujoco::SimRobot robot(sim::generate_scene(objects, config, 11, 3));
      // Half a turn about a horizontal axis through the middle of the scan's box.
      const Eigen::Isometry3d flip = Eigen::Translation3d(centre) * Eigen::AngleAxisd(M_PI, axis) *
                                     Eigen::Translation3d(-centre);
      // ICP settles the turned model on the scan's own surface, as on a scene.
      const std::vector<Eigen::Vector3d> model =
          core::geometry::sample_surface(scenes::surface_mesh(o), 3000, 5).points;
      core::geometry::PointCloud scene;
      for (const Eigen::Vector3d& p : model)
        scene.points.push_back(robot.world().T_world_object(1) * p);
      const Eigen::Isometry3d estimate =
          core::registration::icp(core::registration::ModelIndex(model), scene,
                                  robot.world().T_world_object(1) * flip)
              .T_scene_model;
      const GraspPlan plan = plan_grasps(o, estimate, robot.state().T_world_base.translation());
      ASSERT_FALSE(plan.candidates.empty()) << name << ": " << plan.message;
      // What was the object's bottom is the estimate's top: those grasps come from below in
      // the object's frame.
      EXPECT_GT(plan.candidates.front().grasp.T_object_tcp.linear().col(2).z(), 0.7) << name;
      const GraspResult r = execute_grasp(robot, o, 1, estimate);
      EXPECT_EQ(r.outcome, GraspOutcome::success) << name << " about " << axis.transpose() << ": "
                                                  << to_string(r.outcome) << ", " << r.message;
    }
  }
}

// Planning in the world: every candidate approaches from above and keeps its open hand clear of
// the table, backing off along the approach within what the grasp allows; a flat box needs it.
TEST(GraspPlan, CandidatesComeFromAboveAndClearTheTable) {
  const scenes::ObjectSpec brick = box("flat_box", {0.050, 0.075, 0.020}, 0.05);
  const GraspConfig config;
  const std::vector<Eigen::Vector3d> corners = hand_corners(HandGeometry{});
  const Eigen::Vector3d base(-0.5, 0.0, 0.0);
  int backed_off = 0;
  for (int k = 0; k < 8; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(0.4 * k, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(k % 2 ? M_PI : 0.0, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.05 * k - 0.2, 0.1, 0.010);  // on the table, either way up
    const GraspPlan plan = plan_grasps(brick, T, base, config);
    ASSERT_EQ(plan.outcome, GraspOutcome::success) << plan.message;
    ASSERT_FALSE(plan.candidates.empty());
    for (std::size_t i = 0; i < plan.candidates.size(); ++i) {
      const GraspCandidate& c = plan.candidates[i];
      if (i > 0) {
        EXPECT_LE(c.score, plan.candidates[i - 1].score);
      }
      EXPECT_GE(-c.T_world_tcp.linear().col(2).z(), config.min_verticality);
      EXPECT_TRUE((T * c.grasp.T_object_tcp).isApprox(c.T_world_tcp, 1e-9));
      EXPECT_GE(c.grasp.backoff, -1e-12);
      double lowest = 1.0;
      for (const Eigen::Vector3d& p : corners) lowest = std::min(lowest, (c.T_world_tcp * p).z());
      EXPECT_GE(lowest, config.table_clearance - 1e-9);
      backed_off += lowest < config.table_clearance + 1e-6;
      EXPECT_NEAR((c.T_world_tcp.translation() - c.T_world_pre.translation()).norm(),
                  config.pre_grasp, 1e-9);
    }
  }
  EXPECT_GT(backed_off, 0);  // top-down at full depth the fingertips would touch the table
  // An estimate sunk into the table leaves nothing that clears it.
  Eigen::Isometry3d sunk = Eigen::Isometry3d::Identity();
  sunk.translation() = Eigen::Vector3d(0.0, 0.0, -0.01);
  EXPECT_EQ(plan_grasps(brick, sunk, base, config).outcome, GraspOutcome::no_approach);
  // The master chef can does not fit the Panda hand and fits a 0.14 m one.
  const scenes::ObjectSpec chef = can("master_chef_can", 0.102, 0.139, 0.414);
  Eigen::Isometry3d standing = Eigen::Isometry3d::Identity();
  standing.translation().z() = 0.0695;
  EXPECT_EQ(plan_grasps(chef, standing, base, config).outcome, GraspOutcome::no_grasp);
  GraspConfig wide;
  wide.max_opening = 0.14;
  EXPECT_FALSE(plan_grasps(chef, standing, base, wide).candidates.empty());
}

// An opened can too wide for the jaws is taken by its rim: one jaw inside, one outside, closing
// across the wall at the centre of each of the contact geometry's wall boxes. A hand opened so
// wide that its inner jaw would not fit inside the can gets no rim grasps.
TEST(GraspPlan, AnOpenedCanIsTakenByItsRim) {
  scenes::ObjectSpec can;
  can.name = "open_potted_meat_can";
  can.shape = scenes::ShapeKind::open_cylinder;
  can.size = Eigen::Vector3d(0.079, 0.079, 0.082);
  can.wall = 0.004;
  const std::vector<Grasp> rim = object_grasps(can, 0.07);
  const scenes::OpenCanCollision walls = scenes::open_can_collision(can);
  ASSERT_EQ(rim.size(), walls.centres.size());
  for (std::size_t k = 0; k < rim.size(); ++k) {
    const Grasp& g = rim[k];
    const Eigen::Vector3d radial =
        Eigen::Vector3d(walls.centres[k].x(), walls.centres[k].y(), 0.0).normalized();
    EXPECT_NEAR(g.width, can.wall, 1e-12);
    EXPECT_NEAR(g.T_object_tcp.linear().col(2).z(), -1.0, 1e-12);  // from the top
    EXPECT_NEAR(std::abs(g.T_object_tcp.linear().col(1).dot(radial)), 1.0,
                1e-12);  // across the wall
    const Eigen::Vector3d t = g.T_object_tcp.translation();
    EXPECT_NEAR(t.head<2>().norm(), 0.079 / 2 - can.wall / 2, 1e-12);  // on the wall's mid-line
    EXPECT_NEAR(t.z(), 0.041 - 0.03, 1e-12);                           // 3 cm below the rim
    EXPECT_LT(g.quality, 0.0);  // gravity's lever arm: the rim's radius
  }
  // A 7.9 cm can with a 0.14 m hand: body grasps across it, and no rim grasp.
  for (const Grasp& g : object_grasps(can, 0.13)) EXPECT_NEAR(g.width, 0.079, 1e-12);
  EXPECT_FALSE(object_grasps(can, 0.13).empty());
}

// An estimate 1 cm off across the jaws puts a jaw on the can's rim: the approach stops on the
// contact, and the grasp backs out, moves towards that jaw and succeeds; without re-centring it
// fails as a collision.
TEST_F(GraspTest, AJawLandingOnTheObjectRecentresTheGrasp) {
  const scenes::ObjectCatalog objects = catalog();
  const scenes::ObjectSpec& can = objects.find("tomato_soup_can");
  for (const double offset : {0.010, -0.012}) {
    sim::SceneGeneratorConfig config;
    config.target = can.name;
    GraspConfig plain;
    plain.recentre_attempts = 0;
    GraspResult results[2];
    for (int recentre = 0; recentre < 2; ++recentre) {
      mujoco::SimRobot robot(sim::generate_scene(objects, config, 11, 2));
      const Eigen::Isometry3d truth = robot.world().T_world_object(1);
      const GraspPlan plan = plan_grasps(can, truth, robot.state().T_world_base.translation());
      ASSERT_FALSE(plan.candidates.empty());
      Eigen::Isometry3d estimate = truth;
      const Eigen::Vector3d across = plan.candidates.front().T_world_tcp.linear().col(1);
      estimate.translation() += offset * across;
      const GraspPlan shifted =
          plan_grasps(can, estimate, robot.state().T_world_base.translation());
      ASSERT_GT(std::abs(shifted.candidates.front().T_world_tcp.linear().col(1).dot(across)), 0.99);
      results[recentre] = execute_grasp(robot, can, 1, estimate, recentre ? GraspConfig{} : plain);
    }
    EXPECT_EQ(results[0].outcome, GraspOutcome::collision_on_approach)
        << offset << ": " << results[0].message;
    EXPECT_EQ(results[0].recentred, 0);
    EXPECT_EQ(results[1].outcome, GraspOutcome::success) << offset << ": " << results[1].message;
    EXPECT_GE(results[1].recentred, 1);
  }
}

// A long, heavy rod lying on its side, taken from above across its 3.4 cm diameter 1.5 cm from its
// centre of mass: each pad meets it along a line, so only friction holds the gravity torque about
// the closing axis (0.1 N m). It must be lifted, held for 2 s and not turn in the jaws by more than
// 5 deg. With MuJoCo's soft friction alone (no no-slip pass) it turned 13-14 deg and fell out;
// with the pass, 3-3.6 deg.
TEST_F(GraspTest, AHeldRodDoesNotTurnInTheJaws) {
  scenes::ObjectSpec rod = can("rod", 0.034, 0.30, 0.665);
  rod.friction = 1.0;
  scenes::SceneSpec spec;
  spec.name = "rod";
  scenes::PlacedObject placed;
  placed.object = rod;
  // Its axis along the world's y, 2 mm above the table.
  placed.T_world_object.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  placed.T_world_object.translation() = Eigen::Vector3d(0.0, 0.0, 0.017 + 0.002);
  spec.objects.push_back(placed);
  for (const double along : {0.015, -0.015}) {
    mujoco::SimRobot robot(spec);
    const Eigen::Isometry3d truth = robot.world().T_world_object(1);
    GraspCandidate c;
    c.T_world_tcp.setIdentity();
    // The TCP's z down (the approach), y across the rod (the closing direction).
    c.T_world_tcp.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    c.T_world_tcp.translation() = truth.translation() + Eigen::Vector3d(0.0, along, 0.003);
    c.T_world_pre = c.T_world_tcp;
    c.T_world_pre.translation().z() += 0.1;
    c.grasp.T_object_tcp = truth.inverse() * c.T_world_tcp;
    c.grasp.width = 0.034;
    GraspConfig config;
    config.hold = 2.0;
    mujoco::SimRobotView view(robot);
    view.gripper().open();
    const std::optional<GraspResult> r = try_grasp(view, 1, c, truth, config);
    ASSERT_TRUE(r.has_value()) << along;
    EXPECT_EQ(r->outcome, GraspOutcome::success) << along << ": " << r->message;
    // The rod's axis in the hand's frame (its spin about that axis does not matter).
    const Eigen::Vector3d before = c.T_world_tcp.linear().transpose() * truth.linear().col(2);
    const Eigen::Vector3d after = robot.state().T_world_ee.linear().transpose() *
                                  robot.world().T_world_object(1).linear().col(2);
    EXPECT_LT(std::acos(std::min(1.0, std::abs(before.dot(after)))), 5.0 * M_PI / 180)
        << along << ": the rod turned in the jaws";
  }
}

// plan_pick: the plan execute_grasp follows and the first candidate whose pre-grasp the arm
// reaches, found with plan-only motions: the arm and the object do not move. An estimate out of
// the arm's reach leaves no candidate chosen and says why the first was refused.
TEST_F(GraspTest, APlannedPickChoosesAReachablePreGraspAndMovesNothing) {
  const scenes::ObjectCatalog objects = catalog();
  const scenes::ObjectSpec& box = objects.find("cracker_box");
  sim::SceneGeneratorConfig config;
  config.target = box.name;
  mujoco::SimRobot robot(sim::generate_scene(objects, config, 11, 3));
  mujoco::SimRobotView view(robot);
  const Eigen::Isometry3d truth = robot.world().T_world_object(1);
  const ArmState before = robot.state();
  const PickPlan pick = plan_pick(view, box, truth);
  ASSERT_FALSE(pick.plan.candidates.empty());
  ASSERT_TRUE(pick.chosen.has_value()) << pick.refusal;
  EXPECT_LT(*pick.chosen, pick.plan.candidates.size());
  EXPECT_TRUE(robot.state().q.isApprox(before.q, 1e-12)) << "a plan-only check moved the arm";
  EXPECT_TRUE(robot.world().T_world_object(1).isApprox(truth, 1e-12));
  // The chosen pre-grasp is really reachable: moving there reaches it.
  MotionLimits limits = GraspConfig{}.limits;
  EXPECT_EQ(robot.move_to(pick.plan.candidates[*pick.chosen].T_world_pre, limits).status,
            MotionStatus::reached);

  Eigen::Isometry3d far = truth;
  far.translation().x() += 3.0;  // 3 m beyond the table: planned, but out of the arm's reach
  const PickPlan none = plan_pick(view, box, far);
  ASSERT_FALSE(none.plan.candidates.empty());
  EXPECT_FALSE(none.chosen.has_value());
  EXPECT_FALSE(none.refusal.empty());
}

TEST_F(GraspTest, MotionsTrackStraightLinesAndRefuseWhatTheyCannotReach) {
  const scenes::ObjectCatalog objects = catalog();
  sim::SceneGeneratorConfig config;
  config.target = "foam_brick";
  mujoco::SimRobot robot(sim::generate_scene(objects, config, 11, 0));
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.1, 0.1, 0.3), Eigen::Vector3d(-0.1, -0.2, 0.25),
        Eigen::Vector3d(0.15, 0.0, 0.4)}) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    target.translation() = p;
    const kinematics::JointVector q_before = robot.state().q;
    const MotionResult m = robot.move_to(target, MotionLimits{});
    ASSERT_EQ(m.status, MotionStatus::reached) << m.message;
    // No joint was asked to move faster than its limit.
    for (int i = 0; i < 7; ++i) {
      EXPECT_LE(
          std::abs(robot.state().q[i] - q_before[i]) / kinematics::PandaKinematics::kMaxSpeed[i],
          m.duration + 1e-9);
    }
    EXPECT_LT((robot.state().T_world_ee.translation() - p).norm(), 0.001);
    EXPECT_LT(
        Eigen::AngleAxisd(robot.state().T_world_ee.linear() * target.linear().transpose()).angle(),
        0.01745);
    EXPECT_GT(m.duration, 0.0);
  }
  const kinematics::JointVector before = robot.state().q;
  // Inside the workspace box but beyond the arm's reach from its base at x = -0.5.
  mujoco::SimRobotConfig wide;
  wide.safety.workspace.max().x() = 1.5;
  mujoco::SimRobot roomy(sim::generate_scene(objects, config, 11, 0), wide);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1.2, 0.0, 0.3);
  const MotionResult m = roomy.move_to(far, MotionLimits{});
  EXPECT_EQ(m.status, MotionStatus::unreachable);
  EXPECT_NE(m.message.find("no joint path"), std::string::npos) << m.message;
  // Unsafe targets are refused with a reason and nothing moves.
  Eigen::Isometry3d nan = far;
  nan.translation().x() = std::nan("");
  MotionLimits fast;
  fast.max_linear_speed = 2.0;
  Eigen::Isometry3d near = Eigen::Isometry3d::Identity();
  near.translation() = Eigen::Vector3d(0.1, 0.0, 0.3);
  for (const auto& [target, limits, reason] :
       {std::tuple{far, MotionLimits{}, "outside the workspace"},
        std::tuple{nan, MotionLimits{}, "not finite"},
        std::tuple{near, fast, "exceeds the limit"}}) {
    const MotionResult r = robot.move_to(target, limits);
    EXPECT_EQ(r.status, MotionStatus::refused);
    EXPECT_NE(r.message.find(reason), std::string::npos) << r.message;
  }
  EXPECT_LT((robot.state().q - before).norm(), 1e-3);  // nothing moved
}

TEST_F(GraspTest, TheWristCameraSeesTheObjectFromAbove) {
  const scenes::ObjectCatalog objects = catalog();
  sim::SceneGeneratorConfig config;
  config.target = "cracker_box";
  mujoco::SimRobot robot(sim::generate_scene(objects, config, 11, 2));
  Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
  above.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  above.translation() =
      robot.world().T_world_object(1).translation() + Eigen::Vector3d(-0.06, 0.0, 0.45);
  ASSERT_EQ(robot.move_to(above, MotionLimits{}).status, MotionStatus::reached);
  const Frame f = robot.capture();
  ASSERT_EQ(f.depth.width, 640);
  const std::size_t target =
      static_cast<std::size_t>(std::count(f.segmentation.begin(), f.segmentation.end(), 1));
  EXPECT_GT(target, 5000u);  // the box's top fills a good part of the image
  // The camera looks down: its z axis points to the table.
  EXPECT_LT(f.T_world_cam.linear().col(2).z(), -0.9);
  // Depth at the box's pixels is the camera's height over the box's top.
  double sum = 0.0;
  for (std::size_t i = 0; i < f.segmentation.size(); ++i)
    sum += f.segmentation[i] == 1 ? f.depth.depth[i] : 0.0;
  const double top = robot.world().T_world_object(1).translation().z() + 0.105;
  EXPECT_NEAR(sum / target, f.T_world_cam.translation().z() - top, 0.02);
}

TEST_F(GraspTest, AWrongPoseFailsWithAReasonAndAWideCanHasNoGrasp) {
  const scenes::ObjectCatalog objects = catalog();
  sim::SceneGeneratorConfig config;
  config.target = "cracker_box";
  mujoco::SimRobot robot(sim::generate_scene(objects, config, 11, 1));
  // The estimate 7 cm beside the truth, across the jaws' closing direction.
  Eigen::Isometry3d estimate = robot.world().T_world_object(1);
  estimate.translation() += 0.07 * estimate.linear().col(0);
  const GraspResult r = execute_grasp(robot, objects.objects[0], 1, estimate);
  EXPECT_NE(r.outcome, GraspOutcome::success);
  EXPECT_FALSE(r.message.empty());
  // The master chef can (10.2 cm) does not fit the 8 cm gripper.
  const scenes::ObjectSpec chef = can("master_chef_can", 0.102, 0.139, 0.414);
  EXPECT_TRUE(object_grasps(chef).empty());
  EXPECT_EQ(execute_grasp(robot, chef, 1, estimate).outcome, GraspOutcome::no_grasp);
}

}  // namespace
}  // namespace posetriage::robot

namespace posetriage::robot {
namespace {

// The antipodal sampler on a box mesh: every grasp closes across the two faces that fit the
// jaws, centred between them so both pads arrive together, keeps the open hand clear of the box
// and may back off until the fingertips are kMinPadOverlap past the contact faces' edge;
// approaches come from all round, and one comes straight down through the centre of mass.
TEST(AntipodalGrasps, CloseAcrossOppositeFacesOfABoxAndKeepTheHandClear) {
  const Eigen::Vector3d size(0.05, 0.12, 0.2);
  const std::vector<Grasp> grasps = antipodal_grasps(core::geometry::make_box(size));
  ASSERT_FALSE(grasps.empty());
  const HandGeometry hand;
  const double palm_face = hand.pad_length - hand.pad_tip;  // behind the TCP
  int from_above = 0, from_below = 0, from_the_side = 0;
  for (const Grasp& g : grasps) {
    const Eigen::Vector3d x = g.T_object_tcp.linear().col(0), y = g.T_object_tcp.linear().col(1),
                          z = g.T_object_tcp.linear().col(2), t = g.T_object_tcp.translation();
    EXPECT_NEAR(std::abs(y.x()), 1.0, 1e-6);  // only the 5 cm axis fits the jaws
    EXPECT_NEAR(g.width, size.x(), 1e-6);
    EXPECT_NEAR(t.x(), 0.0, 1e-6);  // centred between the faces
    EXPECT_NEAR(y.dot(z), 0.0, 1e-9);
    EXPECT_LE(g.quality, 0.0);
    from_above += z.z() < -0.999;
    from_below += z.z() > 0.999;
    from_the_side += std::abs(z.y()) > 0.999;
    // Along an axis the contact faces start at the box's face the approach meets: backing off
    // leaves the fingertips kMinPadOverlap past it (within the surface samples' spacing).
    const int axis = std::abs(z.z()) > 0.999 ? 2 : std::abs(z.y()) > 0.999 ? 1 : -1;
    if (axis >= 0) {
      const double face_start = -size[axis] / 2.0 - t.dot(z);  // along z from the TCP
      EXPECT_NEAR(g.backoff, hand.pad_tip - kMinPadOverlap - face_start, 0.003);
    }
    // The palm face stays outside the box.
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d palm =
            t + sx * hand.palm_half_width * x + sy * g.width / 2 * y - palm_face * z;
        EXPECT_TRUE((palm.cwiseAbs() - size / 2).maxCoeff() > 0.0) << palm.transpose();
      }
    }
  }
  EXPECT_GT(from_above, 0);
  EXPECT_GT(from_below, 0);
  EXPECT_GT(from_the_side, 0);
  // Straight down, through the centre, the palm 4 mm above the top.
  const auto best = std::find_if(grasps.begin(), grasps.end(), [](const Grasp& g) {
    return g.T_object_tcp.linear().col(2).z() < -0.999999 &&
           std::abs(g.T_object_tcp.translation().y()) < 1e-6;
  });
  ASSERT_NE(best, grasps.end());
  EXPECT_NEAR(best->quality, 0.0, 1e-6);
  EXPECT_NEAR(best->T_object_tcp.translation().z(), size.z() / 2 + 0.004 - palm_face, 1e-4);
  EXPECT_TRUE(
      antipodal_grasps(core::geometry::make_box({0.09, 0.12, 0.2})).empty());  // nothing fits
}

// The sampler's hand is the simulated one.
TEST(AntipodalGrasps, HandGeometryIsTheSimulatedHand) {
  const kinematics::PandaKinematics kinematics;
  const mujoco::PandaMjcf arm = mujoco::panda_mjcf(mujoco::PandaMount{}, kinematics);
  const std::string xml = "<mujoco><worldbody>\n" + arm.bodies + "</worldbody><actuator>\n" +
                          arm.actuators + "</actuator></mujoco>\n";
  const sim::ModelPtr model = sim::load_model(xml, {}, "hand test");
  const mjModel* m = model.get();
  const int pad =
      mj_name2id(m, mjOBJ_GEOM, (std::string(mujoco::kPandaLeftFinger) + "_pad").c_str());
  const int palm = mj_name2id(m, mjOBJ_GEOM, "panda_palm");
  const int finger =
      mj_name2id(m, mjOBJ_JOINT, (std::string(mujoco::kPandaLeftFinger) + "_joint").c_str());
  ASSERT_GE(pad, 0);
  ASSERT_GE(palm, 0);
  ASSERT_GE(finger, 0);
  const HandGeometry hand;
  EXPECT_NEAR(hand.max_opening, 2 * m->jnt_range[2 * finger + 1], 1e-9);
  EXPECT_NEAR(hand.pad_half_width, m->geom_size[3 * pad], 1e-9);
  EXPECT_NEAR(hand.pad_thickness, 2 * m->geom_size[3 * pad + 1], 1e-9);
  EXPECT_NEAR(hand.pad_length, 2 * m->geom_size[3 * pad + 2], 1e-9);
  EXPECT_NEAR(hand.palm_half_width, m->geom_size[3 * palm], 1e-9);
  EXPECT_NEAR(hand.palm_half_length, m->geom_size[3 * palm + 1], 1e-9);
  EXPECT_NEAR(hand.palm_depth, 2 * m->geom_size[3 * palm + 2], 1e-9);
  // The fingertips past the TCP: palm depth plus pad length beyond the flange, minus the TCP's.
  EXPECT_NEAR(hand.pad_tip, hand.palm_depth + hand.pad_length - kinematics.tcp_offset, 1e-9);
  // The last link's capsule (radius, and its end cap behind the TCP).
  const int link7 = mj_name2id(m, mjOBJ_BODY, "panda_link7");
  ASSERT_GE(link7, 0);
  int capsule = -1;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == link7 && m->geom_type[g] == mjGEOM_CAPSULE) capsule = g;
  }
  ASSERT_GE(capsule, 0);
  EXPECT_NEAR(hand.wrist_radius, m->geom_size[3 * capsule], 1e-9);
  EXPECT_NEAR(hand.wrist_offset, kinematics.tcp_offset - hand.wrist_radius, 1e-9);
}

}  // namespace
}  // namespace posetriage::robot
