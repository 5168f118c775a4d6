// The simulated scene camera's frames: a depth image, as a depth camera delivers it, unless the
// noise case moved points off their pixels' rays; then the organised cloud comes along.

#include <gtest/gtest.h>

#include <string>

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

}  // namespace
}  // namespace posetriage::robot
