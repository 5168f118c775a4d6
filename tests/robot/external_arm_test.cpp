// An arm loaded from an MJCF file instead of the built-in one: its names come from the config, its
// kinematics from MuJoCo, and it moves and grasps like the built-in arm.

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "core/error.hpp"
#include "robot/grasp.hpp"
#include "robot/mujoco/mujoco_kinematics.hpp"
#include "robot/mujoco/panda_mjcf.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "sim/scene_generator.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::robot {
namespace {

// The built-in arm written to a file with every name changed ("panda_" -> "ext_"), standing
// 10 cm further from the table than the built-in one, so nothing can come from the defaults.
struct ExternalArmFile {
  ExternalArmFile() {
    mujoco::PandaMount mount;
    mount.T_world_base.translation() = Eigen::Vector3d(-0.6, 0.0, 0.0);
    std::string xml = mujoco::panda_mjcf_document(mount);
    for (std::size_t at = xml.find("panda_"); at != std::string::npos;
         at = xml.find("panda_", at)) {
      xml.replace(at, 6, "ext_");
    }
    path = dir.file("arm.xml");
    std::ofstream(path) << xml;
    config.external.mjcf = path;
    for (int i = 0; i < 7; ++i) {
      config.external.joints[static_cast<std::size_t>(i)] = "ext_joint" + std::to_string(i + 1);
      config.external.servos[static_cast<std::size_t>(i)] =
          "ext_joint" + std::to_string(i + 1) + "_servo";
    }
    config.external.fingers = {"ext_finger_left_joint", "ext_finger_right_joint"};
    config.external.finger_motors = {"ext_finger_left_force", "ext_finger_right_force"};
    config.external.pads = {"ext_finger_left_pad", "ext_finger_right_pad"};
    config.external.tcp_site = "ext_tcp";
    config.external.wrist_camera = "ext_wrist_camera";
    config.external.base_body = "ext_base";
  }
  testing::TempDir dir;
  std::string path;
  mujoco::SimRobotConfig config;
};

scenes::ObjectSpec gelatin_box() {
  scenes::ObjectSpec o;
  o.name = "gelatin_box";
  o.shape = scenes::ShapeKind::box;
  o.size = Eigen::Vector3d(0.028, 0.085, 0.073);
  o.mass = 0.097;
  return o;
}

scenes::SceneSpec box_scene(std::uint64_t seed) {
  scenes::ObjectCatalog objects;
  objects.objects.push_back(gelatin_box());
  sim::SceneGeneratorConfig scene;
  scene.target = "gelatin_box";
  return sim::generate_scene(objects, scene, 11, seed);
}

class ExternalArmTest : public testing::MujocoTest {};

TEST_F(ExternalArmTest, MujocoKinematicsAgreeWithTheDhModelOfTheSameArm) {
  ExternalArmFile file;
  mujoco::SimRobot robot(box_scene(0), file.config, 0.05);
  const kinematics::ArmKinematics& k = robot.kinematics();
  EXPECT_NE(dynamic_cast<const mujoco::MujocoKinematics*>(&k), nullptr);
  EXPECT_TRUE(robot.T_world_base().translation().isApprox(Eigen::Vector3d(-0.6, 0, 0), 1e-9));
  const kinematics::PandaKinematics dh;
  EXPECT_TRUE(k.lower().isApprox(dh.lower(), 1e-6));
  EXPECT_TRUE(k.upper().isApprox(dh.upper(), 1e-6));
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    kinematics::JointVector q;
    for (int i = 0; i < 7; ++i)
      q[i] = std::uniform_real_distribution<double>(dh.lower()[i], dh.upper()[i])(rng);
    EXPECT_LT((k.forward(q).matrix() - dh.forward(q).matrix()).cwiseAbs().maxCoeff(), 1e-6)
        << trial;
    EXPECT_LT((k.jacobian(q) - dh.jacobian(q)).cwiseAbs().maxCoeff(), 1e-6) << trial;
  }
}

TEST_F(ExternalArmTest, MovesAndGraspsLikeTheBuiltInArm) {
  ExternalArmFile file;
  for (const std::uint64_t seed : {0u, 1u}) {
    mujoco::SimRobot robot(box_scene(seed), file.config, 0.5);
    Eigen::Isometry3d target = robot.state().T_world_ee;
    target.translation() += Eigen::Vector3d(0.05, 0.05, -0.1);
    const MotionResult m = robot.move_to(target, MotionLimits{});
    ASSERT_EQ(m.status, MotionStatus::reached) << m.message;
    EXPECT_LT((robot.state().T_world_ee.translation() - target.translation()).norm(), 0.001);
    const GraspResult g =
        mujoco::execute_grasp(robot, gelatin_box(), 1, robot.world().T_world_object(1));
    EXPECT_EQ(g.outcome, GraspOutcome::success)
        << seed << ": " << to_string(g.outcome) << " " << g.message;
    EXPECT_FALSE(robot.capture().depth.depth.empty());
  }
}

// A plan-only motion (what `run --dry-run` asks) plans with the arm's own kinematics, moves
// nothing, and says what the motion then does: reached with the same path time, or unreachable.
TEST_F(ExternalArmTest, PlanOnlyMotionsPredictTheMotionAndMoveNothing) {
  ExternalArmFile file;
  file.config.safety.workspace.max().x() = 1.5;  // let the arm be asked beyond its reach
  mujoco::SimRobot robot(box_scene(0), file.config, 0.05);
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  int reached = 0, unreachable = 0;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.1, 0.1, 0.3), Eigen::Vector3d(-0.1, -0.2, 0.25),
        Eigen::Vector3d(1.2, 0.0, 0.3), Eigen::Vector3d(0.0, 0.0, 0.2)}) {
    Eigen::Isometry3d target = down;
    target.translation() = p;
    const kinematics::JointVector before = robot.state().q;
    MotionLimits check;
    check.plan_only = true;
    const MotionResult planned = robot.move_to(target, check);
    EXPECT_LT((robot.state().q - before).cwiseAbs().maxCoeff(), 1e-6) << p.transpose();
    const MotionResult moved = robot.move_to(target, MotionLimits{});
    ASSERT_EQ(planned.status, moved.status)
        << p.transpose() << ": " << planned.message << " / " << moved.message;
    if (moved.status == MotionStatus::reached) {
      ++reached;
      EXPECT_NEAR(planned.duration + file.config.settle_after_motion, moved.duration, 1e-9);
    } else {
      ++unreachable;
      EXPECT_EQ(planned.message, moved.message);
    }
  }
  EXPECT_EQ(reached, 3);
  EXPECT_EQ(unreachable, 1);
}

TEST_F(ExternalArmTest, MissingFilesAndNamesAreNamedInTheError) {
  ExternalArmFile file;
  mujoco::SimRobotConfig missing = file.config;
  missing.external.mjcf = file.dir.file("nowhere.xml");
  EXPECT_THROW(mujoco::SimRobot(box_scene(0), missing, 0.0), core::InputError);
  mujoco::SimRobotConfig unnamed = file.config;
  unnamed.external.joints[3] = "elbow";
  try {
    mujoco::SimRobot robot(box_scene(0), unnamed, 0.0);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.arm.joints"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("elbow"), std::string::npos) << e.what();
  }
  mujoco::SimRobotConfig no_site = file.config;
  no_site.external.tcp_site = "panda_tcp";  // the built-in name: not in this file
  EXPECT_THROW(mujoco::SimRobot(box_scene(0), no_site, 0.0), core::InputError);
}

}  // namespace
}  // namespace posetriage::robot
