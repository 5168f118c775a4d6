// The simulated scene camera's frames: a depth image, as a depth camera delivers it, unless the
// noise case moved points off their pixels' rays; then the organised cloud comes along.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/geometry/camera.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "tests/support/objects.hpp"

namespace posetriage::robot {
namespace {

scenes::ObjectCatalog catalog() { return testing::cracker_box_catalog(); }

TEST(SimSceneCamera, DeliversADepthImageUnlessPointsLeftTheirRays) {
  mujoco::SimBackend backend(catalog(), sim::SampleConfig{});
  for (const std::string error_case : {"none", "bad_init", "occlusion", "noise"}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      backend.prepare({"", error_case, seed});
      const Frame frame = backend.scene_camera()->capture();
      const core::geometry::PointCloud rays = core::geometry::back_project(frame.depth, frame.K);
      const core::geometry::PointCloud points = frame_points(frame);
      ASSERT_EQ(points.size(), rays.size()) << error_case << " " << seed;
      if (error_case != "noise") {
        EXPECT_TRUE(frame.xyz.empty()) << error_case << " " << seed;
        continue;
      }
      // The shifted patches: many points off their rays by centimetres.
      ASSERT_EQ(frame.xyz.size(), 3 * frame.depth.depth.size()) << seed;
      std::size_t off = 0;
      for (std::size_t i = 0; i < points.size(); ++i)
        off += (points.points[i] - rays.points[i]).norm() > 0.01;
      EXPECT_GT(off, 200u) << seed;
    }
  }
}

// A reflective surface is reflective from every view: the noise case's patches, drawn on the
// target in the scene camera's view, displace the wrist camera's depth along its own rays.
TEST(SimWristCamera, SeesTheNoiseCasesReflectivePatchesOnTheTarget) {
  mujoco::SimBackend backend(catalog(), sim::SampleConfig{});
  mujoco::SimBackend again(catalog(), sim::SampleConfig{});
  for (const std::string error_case : {"none", "noise"}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      backend.prepare({"", error_case, seed});
      const Frame seen = backend.sim_robot().capture();
      again.prepare({"", error_case, seed});
      EXPECT_EQ(again.sim_robot().capture().depth.depth, seen.depth.depth)
          << error_case << " " << seed << ": the same scene, the same wrist capture";
      backend.sim_robot().set_reflective(1, {});
      const Frame ideal = backend.sim_robot().capture();
      std::size_t target = 0, changed = 0, elsewhere = 0;
      for (std::size_t i = 0; i < seen.depth.depth.size(); ++i) {
        const bool differs = std::abs(seen.depth.depth[i] - ideal.depth.depth[i]) > 0.01f;
        if (ideal.segmentation[i] == 1) {
          ++target;
          changed += differs;
        } else {
          elsewhere += differs;
        }
      }
      ASSERT_GT(target, 500u) << error_case << " " << seed << ": the wrist camera sees the target";
      EXPECT_EQ(elsewhere, 0u) << error_case << " " << seed;
      if (error_case == "none") {
        EXPECT_EQ(changed, 0u) << seed;
      } else {
        EXPECT_GT(changed, target / 10) << seed << ": " << changed << " of " << target;
      }
    }
  }
  EXPECT_THROW(backend.sim_robot().set_reflective(7, backend.sample().reflective),
               core::InputError);
}

}  // namespace
}  // namespace posetriage::robot
