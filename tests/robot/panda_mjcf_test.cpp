// The MJCF arm against PandaKinematics: the same TCP pose for the same joint angles, limits and
// actuators as documented, and a model MuJoCo compiles without warnings.

#include "robot/mujoco/panda_mjcf.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>

#include "sim/mujoco_model.hpp"
#include "tests/support/mujoco_test.hpp"

namespace posetriage::robot {
namespace {

class PandaMjcfTest : public testing::MujocoTest {};

TEST_F(PandaMjcfTest, MujocoForwardKinematicsMatchesTheDhTable) {
  mujoco::PandaMount mount;
  mount.T_world_base.translation() = Eigen::Vector3d(-0.5, 0.1, 0.0);
  mount.T_world_base.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const kinematics::PandaKinematics kinematics;
  const mujoco::PandaMjcf arm = mujoco::panda_mjcf(mount, kinematics);
  const std::string xml = "<mujoco><compiler angle=\"radian\"/><worldbody>\n" + arm.bodies +
                          "</worldbody><actuator>\n" + arm.actuators + "</actuator></mujoco>\n";
  const sim::ModelPtr model = sim::load_model(xml, {}, "panda test");
  const sim::DataPtr data = sim::make_data(model.get());
  EXPECT_EQ(model->nu, 9);
  EXPECT_EQ(model->njnt, 9);
  const int tcp = mj_name2id(model.get(), mjOBJ_SITE, mujoco::kPandaTcpSite);
  ASSERT_GE(tcp, 0);
  ASSERT_GE(mj_name2id(model.get(), mjOBJ_CAMERA, mujoco::kPandaWristCamera), 0);
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 50; ++trial) {
    kinematics::JointVector q;
    for (int i = 0; i < 7; ++i) {
      const int j = mj_name2id(model.get(), mjOBJ_JOINT, mujoco::panda_joint_name(i).c_str());
      ASSERT_GE(j, 0);
      EXPECT_DOUBLE_EQ(model->jnt_range[2 * j], kinematics::PandaKinematics::kLower[i]);
      EXPECT_DOUBLE_EQ(model->jnt_range[2 * j + 1], kinematics::PandaKinematics::kUpper[i]);
      std::uniform_real_distribution<double> u(kinematics::PandaKinematics::kLower[i],
                                               kinematics::PandaKinematics::kUpper[i]);
      q[i] = u(rng);
      data->qpos[model->jnt_qposadr[j]] = q[i];
    }
    mj_kinematics(model.get(), data.get());
    const Eigen::Isometry3d expected = mount.T_world_base * kinematics.forward(q);
    const Eigen::Vector3d p(data->site_xpos[3 * tcp], data->site_xpos[3 * tcp + 1],
                            data->site_xpos[3 * tcp + 2]);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = data->site_xmat[9 * tcp + 3 * r + c];
    }
    EXPECT_LT((p - expected.translation()).norm(), 1e-6) << "trial " << trial;
    EXPECT_LT((R - expected.linear()).norm(), 1e-6) << "trial " << trial;
  }
}

}  // namespace
}  // namespace posetriage::robot
