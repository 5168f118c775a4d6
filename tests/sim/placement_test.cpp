// Stable placement of any shape: every YCB mesh of ../shared/ycb, dropped at its nominal pose,
// comes to rest on the table (long ones lie, round ones stop rolling) near where it was dropped,
// in the camera's view.

#include <gtest/gtest.h>

#include "core/geometry/point_cloud.hpp"
#include "scenes/object_spec.hpp"
#include "sim/scene_generator.hpp"
#include "sim/world.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::sim {
namespace {

class PlacementTest : public testing::MujocoTest {};

TEST_F(PlacementTest, EveryYcbMeshSettlesInViewWhereItWasDropped) {
  // Folder, mass (kg), friction: ../shared/ycb/README.md.
  const std::vector<std::tuple<std::string, double, double>> meshes = {
      {"001_chips_can", 0.205, 0.5},   {"002_master_chef_can", 0.404, 0.5},
      {"003_cracker_box", 0.411, 0.5}, {"005_tomato_soup_can", 0.349, 0.8},
      {"009_gelatin_box", 0.097, 0.3}, {"010_potted_meat_can", 0.370, 0.6},
      {"012_strawberry", 0.018, 0.5},  {"016_pear", 0.049, 0.6},
      {"048_hammer", 0.665, 1.0},      {"050_medium_clamp", 0.059, 0.6},
      {"056_tennis_ball", 0.058, 0.8}, {"061_foam_brick", 0.028, 0.5}};
  scenes::ObjectCatalog catalog;
  for (const auto& [folder, mass, friction] : meshes) {
    scenes::ObjectSpec o;
    o.name = folder;
    o.shape = scenes::ShapeKind::mesh;
    o.visual_mesh = testing::ycb_mesh_path(folder);
    if (HasFailure()) return;
    o.collision_mesh = testing::ycb_dir() + "/" + folder + "/collision.obj";
    o.mass = mass;
    o.friction = friction;
    catalog.objects.push_back(o);
  }
  for (const scenes::ObjectSpec& o : catalog.objects) {
    for (const std::uint64_t index : {0}) {
      SceneGeneratorConfig config;
      config.target = o.name;
      const scenes::SceneSpec spec = generate_scene(catalog, config, 5, index);
      SimWorld world(spec);
      world.settle(1.0);
      EXPECT_FALSE(world.moving()) << o.name << " still moves";
      const Eigen::Isometry3d T = world.T_world_object(1);
      ASSERT_TRUE(T.matrix().allFinite()) << o.name;
      const std::vector<Eigen::Vector3d>& v = scenes::surface_mesh(o).vertices;
      Eigen::AlignedBox3d box;
      for (const auto& p : v) box.extend(T * p);
      EXPECT_NEAR(box.min().z(), 0.0, 0.004) << o.name << ": not resting on the table";
      // Its footprint's centre near where it was dropped, at the table centre (plus jitter): a
      // shape whose drop pose is not a stable one tips over (the strawberry, by up to 3 cm), a
      // round one does not roll away.
      Eigen::AlignedBox3d dropped;
      for (const auto& p : v) dropped.extend(spec.objects.front().T_world_object * p);
      EXPECT_LT((box.center() - dropped.center()).head<2>().norm(), 0.035) << o.name << " moved";
      EXPECT_LT(dropped.center().head<2>().norm(), 0.05) << o.name << ": dropped off-centre";
      EXPECT_GT(world.render(false).pixels_of(1), 1000u) << o.name << " out of view";
    }
  }
}

}  // namespace
}  // namespace posetriage::sim
