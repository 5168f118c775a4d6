// The grasp layer against the shipped catalog (scenes/objects.yaml, built in, with the YCB meshes
// of ../shared/ycb): every object is grasped with its ground-truth pose across seeds, so the
// grasp itself is not what fails a pose estimate; the master chef cans by a hand wide enough.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "core/geometry/mesh.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/robot_config.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "robot/grasp.hpp"
#include "robot/mujoco/grasp_validation.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "sim/scene_generator.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

class CatalogGraspTest : public testing::MujocoTest {
 protected:
  // Grasps `o` with its true pose in `seeds` scenes on the robot `settings` describe; the count of
  // successes, and every other outcome with its message in `why`.
  int grasp(const scenes::ObjectCatalog& objects, const scenes::ObjectSpec& o,
            const config::RobotSettings& settings, int seeds, std::string& why) {
    int successes = 0;
    std::map<std::string, int> reasons;
    for (int seed = 0; seed < seeds; ++seed) {
      sim::SceneGeneratorConfig scene;
      scene.target = o.name;
      robot::mujoco::SimRobot robot(
          sim::generate_scene(objects, scene, 23, static_cast<std::uint64_t>(seed)),
          config::sim_robot_config(settings));
      const robot::GraspResult r = robot::mujoco::execute_grasp(
          robot, o, 1, robot.world().T_world_object(1), config::grasp_config(settings));
      if (r.outcome == robot::GraspOutcome::success) {
        ++successes;
      } else {
        ++reasons[robot::to_string(r.outcome) + " (" + r.message + ")"];
      }
    }
    for (const auto& [reason, n] : reasons) why += " " + std::to_string(n) + "x " + reason + ";";
    return successes;
  }
};

// Needs ../shared/ycb (the catalog's mesh entries).
TEST_F(CatalogGraspTest, EveryShippedObjectIsGraspedWithItsTruePose) {
  testing::ycb_mesh_path("002_master_chef_can");
  ASSERT_FALSE(HasFailure()) << "the YCB meshes are missing";
  config::RenderConfig config;
  config.mesh_dir = testing::ycb_dir();
  const scenes::ObjectCatalog objects = config::load_catalog(config);
  ASSERT_EQ(objects.objects.size(), 22u);
  constexpr int kSeeds = 5;
  const config::RobotSettings panda;
  config::RobotSettings wide;
  wide.hand_opening = 0.14;  // a hand like a 2F-140
  for (const scenes::ObjectSpec& o : objects.objects) {
    std::string why;
    // The round and the multi-part coarse meshes with their set validated in physics, as run and
    // benchmark plan them (of the pear's sampled grasps, one in five drops it; the 665 g hammer,
    // 33 cm long, is held by 13 of its 216 sampled grasps).
    if (o.name == "ycb_pear" || o.name == "ycb_tennis_ball" || o.name == "ycb_strawberry" ||
        o.name == "ycb_medium_clamp" || o.name == "ycb_hammer")
      loop::use_validated_grasps(o, panda);
    if (o.name.find("master_chef_can") != std::string::npos ||
        o.name.find("chips_can") != std::string::npos) {
      // 10.2 and 7.9 cm across: no grasp fits the Panda hand's widest grasp, 7 cm; a wider hand
      // takes them.
      EXPECT_EQ(grasp(objects, o, panda, 1, why), 0) << o.name;
      EXPECT_NE(why.find("no grasp fits"), std::string::npos) << o.name << ":" << why;
      why.clear();
      EXPECT_GE(grasp(objects, o, wide, kSeeds, why), kSeeds)
          << o.name << " in a 0.14 m hand:" << why;
    } else if (o.name == "ycb_strawberry") {
      // 18 g and round: 20 / 20 from the true and the offset pose in the grasp bench
      // (docs/grasps.md), but 19 / 20 from the offset pose before the no-slip pass, so one drop in
      // five seeds is allowed; before the pads' contact priority it was 0 of 20.
      EXPECT_GE(grasp(objects, o, panda, kSeeds, why), kSeeds - 1) << o.name << ":" << why;
    } else {
      EXPECT_GE(grasp(objects, o, panda, kSeeds, why), kSeeds) << o.name << ":" << why;
    }
  }
}

// robot.grasps: with validation on, the planner's first candidate for a mesh is one that held in
// physics (and its set is written to the cache folder); with it off, or for an object with a grasp
// file, the planner keeps what it had. Needs no YCB mesh: a 5 cm cube written as an OBJ.
TEST_F(CatalogGraspTest, ValidatedGraspsLeadThePlanUnlessTurnedOff) {
  testing::TempDir dir;
  scenes::ObjectSpec cube;
  cube.name = "cube5";
  cube.shape = scenes::ShapeKind::mesh;
  cube.visual_mesh = cube.collision_mesh = dir.file("cube5.obj");
  testing::write_obj(cube.visual_mesh, core::geometry::make_box(Eigen::Vector3d::Constant(0.05)));
  cube.mass = 0.1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.025);
  const Eigen::Vector3d base(-0.5, 0.0, 0.0);
  const auto best_robustness = [&](const config::RobotSettings& settings) {
    const robot::GraspPlan plan = robot::plan_grasps(cube, T, base, config::grasp_config(settings));
    EXPECT_FALSE(plan.candidates.empty());
    return plan.candidates.empty() ? -1.0 : plan.candidates.front().grasp.robustness;
  };
  config::RobotSettings off;
  off.validate_grasps = false;
  off.grasp_cache_dir = dir.file("off");
  loop::use_validated_grasps(cube, off);
  EXPECT_EQ(best_robustness(off), 0.0) << "validation off: the sampled grasps as they are";
  EXPECT_FALSE(std::filesystem::exists(dir.file("off")));

  // An object with a grasp file keeps its file's grasps: nothing is validated for it.
  scenes::ObjectSpec annotated = cube;
  annotated.grasps.push_back({Eigen::Isometry3d::Identity(), 0.05, 1.0});
  config::RobotSettings on;
  on.grasp_cache_dir = dir.file("sets");
  loop::use_validated_grasps(annotated, on);
  EXPECT_FALSE(std::filesystem::exists(dir.file("sets")));

  loop::use_validated_grasps(cube, on);
  EXPECT_GT(best_robustness(on), 0.0) << "validation on: a grasp that held comes first";
  ASSERT_TRUE(std::filesystem::is_directory(dir.file("sets")));
  EXPECT_FALSE(std::filesystem::is_empty(dir.file("sets")));
}

}  // namespace
}  // namespace posetriage::experiments
