#include "sim/renderer.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <set>

#include "core/geometry/camera.hpp"
#include "sim/mujoco_error.hpp"
#include "sim/mujoco_model.hpp"
#include "tests/support/mujoco_test.hpp"

namespace posetriage::sim {
namespace {

// A camera 1 m above a ground plane looking straight down, a 10 cm cube on the plane to the
// side, and a sphere; three distinct geoms for the segmentation.
constexpr const char* kScene = R"(
<mujoco>
  <visual><global offwidth="320" offheight="240"/><map znear="0.01" zfar="20"/>
    <quality offsamples="0"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <geom name="cube" type="box" size="0.05 0.05 0.05" pos="0.15 0 0.05"/>
    <geom name="ball" type="sphere" size="0.04" pos="-0.15 0.05 0.04"/>
    <camera name="down" pos="0 0 1" xyaxes="1 0 0 0 1 0" fovy="60"/>
  </worldbody>
</mujoco>)";

class RendererTest : public testing::MujocoTest {
 protected:
  void SetUp() override {
    MujocoTest::SetUp();
    model_ = load_model(kScene, {}, "renderer test scene");
    data_ = make_data(model_.get());
    mj_forward(model_.get(), data_.get());
  }
  ModelPtr model_;
  DataPtr data_;
};

TEST_F(RendererTest, PlaneAndBoxDepthAtKnownDistances) {
  Renderer renderer(model_.get(), 320, 240);
  const RenderedView view = renderer.render(model_.get(), data_.get(), 0, true, true);
  const core::geometry::PinholeCamera& K = view.camera;
  // The camera looks down -z_world: the floor is 1 m away, the cube's top 0.9 m.
  int floor_pixels = 0, cube_pixels = 0;
  const int cube = mj_name2id(model_.get(), mjOBJ_GEOM, "cube");
  const int floor = mj_name2id(model_.get(), mjOBJ_GEOM, "floor");
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * 320 + u;
      const double z = view.depth.depth[i];
      // Pixel centre -> world point on the ground or on the cube top.
      const double x = (u - K.cx) / K.fx * z, y = (v - K.cy) / K.fy * z;
      const Eigen::Vector3d p_world = view.T_world_cam * Eigen::Vector3d(x, y, z);
      if (view.geom[i] == floor && std::abs(p_world.x() - 0.15) > 0.06) {
        EXPECT_NEAR(z, 1.0, 1e-3) << u << "," << v;
        EXPECT_NEAR(p_world.z(), 0.0, 1e-3);
        ++floor_pixels;
      }
      if (view.geom[i] == cube && std::abs(p_world.x() - 0.15) < 0.045 &&
          std::abs(p_world.y()) < 0.045) {
        EXPECT_NEAR(z, 0.9, 1e-3) << u << "," << v;
        ++cube_pixels;
      }
    }
  }
  EXPECT_GT(floor_pixels, 30000);
  // The cube top spans 0.09 m / 0.9 m * f pixels square.
  EXPECT_NEAR(cube_pixels, std::pow(0.09 / 0.9 * K.fx, 2), 0.15 * std::pow(0.09 / 0.9 * K.fx, 2));
}

TEST_F(RendererTest, IntrinsicsFollowFovyAndOpenCvFrame) {
  const core::geometry::PinholeCamera K = camera_intrinsics(model_.get(), 0, 320, 240);
  EXPECT_NEAR(K.fy, 120.0 / std::tan(M_PI / 6.0), 1e-9);
  EXPECT_EQ(K.fx, K.fy);
  EXPECT_DOUBLE_EQ(K.cx, 159.5);
  const Eigen::Isometry3d T = camera_pose(model_.get(), data_.get(), 0);
  // OpenCV z (forward) points down the world, x stays world x, y (down the image) is world -y.
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0, 0, 1)));
}

TEST_F(RendererTest, SegmentationNamesEveryVisibleGeom) {
  Renderer renderer(model_.get(), 320, 240);
  const RenderedView view = renderer.render(model_.get(), data_.get(), 0, false, true);
  const std::set<int> seen(view.geom.begin(), view.geom.end());
  EXPECT_EQ(seen, (std::set<int>{0, 1, 2}));
  EXPECT_TRUE(view.rgb.empty());
  // The ball's pixels are where its depth is (closer than the floor).
  for (std::size_t i = 0; i < view.geom.size(); ++i) {
    if (view.geom[i] == 2) {
      EXPECT_LT(view.depth.depth[i], 0.97f);
    }
  }
}

TEST_F(RendererTest, ZBufferLinearisationRoundTrips) {
  const double znear = 0.05, zfar = 10.0;
  for (double z : {0.06, 0.3, 1.0, 2.5, 9.0}) {
    const double d = (1.0 / znear - 1.0 / z) / (1.0 / znear - 1.0 / zfar);
    EXPECT_NEAR(linear_depth(static_cast<float>(d), znear, zfar), z, 1e-6 * z * z / znear);
  }
  EXPECT_EQ(linear_depth(1.0f, znear, zfar), 0.0f);
}

TEST(Renderer, TooSmallOffscreenBufferIsAnError) {
  const ModelPtr model = load_model(
      "<mujoco><visual><global offwidth='64' offheight='48'/></visual><worldbody>"
      "<camera name='c' pos='0 0 1'/></worldbody></mujoco>",
      {}, "small buffer scene");
  EXPECT_THROW(Renderer(model.get(), 640, 480), MujocoError);
}

}  // namespace
}  // namespace posetriage::sim
