#include "sim/mujoco_error.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "sim/mujoco_model.hpp"

namespace posetriage::sim {
namespace {

TEST(MujocoError, RejectedModelCarriesMujocosMessageAndContext) {
  try {
    load_model("<mujoco><worldbody><geom type='box' size='-1'/></worldbody></mujoco>", {},
               "scene 'broken'");
    FAIL() << "expected MujocoError";
  } catch (const MujocoError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("scene 'broken'"), std::string::npos) << message;
    EXPECT_NE(message.find("size"), std::string::npos) << message;
  }
}

TEST(MujocoError, MissingMeshFileIsAnError) {
  EXPECT_THROW(load_model("<mujoco/>", {{"mesh.obj", "/nonexistent/mesh.obj"}}, "scene"),
               MujocoError);
}

TEST(MujocoError, WarningDuringSimulationThrowsWithContext) {
  const ModelPtr model = load_model(
      "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>", {},
      "ball");
  const DataPtr data = make_data(model.get());
  data->qvel[0] = 1e300;
  try {
    MujocoScope scope("settling 'ball'");
    for (int i = 0; i < 5; ++i) mj_step(model.get(), data.get());
    FAIL() << "expected MujocoError";
  } catch (const MujocoError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("warning while settling 'ball'"), std::string::npos) << message;
    EXPECT_NE(message.find("QVEL"), std::string::npos) << message;
  }
  EXPECT_TRUE(MujocoScope::current().empty());
}

TEST(MujocoError, WarningsAreCounted) {
  install_mujoco_hooks();
  const std::size_t before = mujoco_warning_count();
  EXPECT_THROW(mju_warning("deliberate"), MujocoError);
  EXPECT_EQ(mujoco_warning_count(), before + 1);
}

TEST(MujocoError, ErrorHookUnwindsThroughMujoco) {
  install_mujoco_hooks();
  MujocoScope outer("outer");
  MujocoScope inner("inner");
  EXPECT_EQ(MujocoScope::current(), "outer: inner");
  try {
    mju_error("deliberate");
    FAIL();
  } catch (const MujocoError& e) {
    EXPECT_STREQ(e.what(), "MuJoCo error while outer: inner: deliberate");
  }
}

}  // namespace
}  // namespace posetriage::sim
