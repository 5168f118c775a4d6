// Physics-validated grasp sets: deterministic, cached on disk, and an object no grasp fits
// reports so without the arm moving.

#include "robot/mujoco/grasp_validation.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "robot/mujoco/sim_robot.hpp"
#include "sim/scene_generator.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::robot {
namespace {

// A cube of edge `edge` as an OBJ mesh object (its collision file is its visual file).
scenes::ObjectSpec cube_mesh(const testing::TempDir& dir, const std::string& name, double edge,
                             double mass) {
  const core::TriangleMesh mesh = core::make_box(Eigen::Vector3d::Constant(edge));
  std::ostringstream os;
  for (const auto& v : mesh.vertices) os << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : mesh.triangles)
    os << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  scenes::ObjectSpec o;
  o.name = name;
  o.shape = scenes::ShapeKind::mesh;
  o.visual_mesh = o.collision_mesh = dir.file(name + ".obj");
  testing::write_text(o.visual_mesh, os.str());
  o.mass = mass;
  return o;
}

// A small validation: two candidates, one offset trial each.
GraspValidationConfig quick() {
  GraspValidationConfig c;
  c.candidates = 2;
  c.enough = 1;
  c.offset_trials = 1;
  c.settle = 0.3;
  return c;
}

void expect_same(const GraspSet& a, const GraspSet& b) {
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    EXPECT_TRUE(a.grasps[i].T_object_tcp.isApprox(b.grasps[i].T_object_tcp, 1e-12)) << i;
    EXPECT_EQ(a.grasps[i].robustness, b.grasps[i].robustness) << i;
    EXPECT_EQ(a.grasps[i].width, b.grasps[i].width) << i;
  }
}

class GraspValidationTest : public testing::MujocoTest {};

TEST_F(GraspValidationTest, SetIsDeterministicAndCached) {
  testing::TempDir dir;
  const scenes::ObjectSpec cube = cube_mesh(dir, "cube5", 0.05, 0.1);
  const GraspConfig grasping;
  const SimRobotConfig robot;
  const GraspSet memory = validated_grasps(cube, grasping, robot, quick());
  ASSERT_FALSE(memory.grasps.empty()) << "no grasp of a 5 cm cube held in physics";
  EXPECT_GT(memory.grasps.front().robustness, 0.0);
  EXPECT_FALSE(memory.loaded);
  EXPECT_GT(memory.executed, 0);

  GraspValidationConfig cached = quick();
  cached.cache_dir = dir.file("cache");
  const GraspSet written = validated_grasps(cube, grasping, robot, cached);
  EXPECT_FALSE(written.loaded);
  ASSERT_TRUE(std::filesystem::is_regular_file(written.file)) << written.file;
  expect_same(memory, written);  // computed twice: the same set

  const GraspSet loaded = validated_grasps(cube, grasping, robot, cached);
  EXPECT_TRUE(loaded.loaded);
  EXPECT_EQ(loaded.executed, 0);
  EXPECT_EQ(loaded.file, written.file);
  expect_same(written, loaded);

  // Another hand is another key: not served from the first set's file.
  GraspConfig narrow = grasping;
  narrow.max_opening = 0.07;
  GraspValidationConfig none = cached;
  none.candidates = 0;  // nothing executed: only the key is looked at
  const GraspSet other = validated_grasps(cube, narrow, robot, none);
  EXPECT_FALSE(other.loaded);
  EXPECT_NE(other.file, written.file);
}

TEST_F(GraspValidationTest, NoGraspFitsWithoutMoving) {
  testing::TempDir dir;
  const scenes::ObjectSpec wide = cube_mesh(dir, "cube12", 0.12, 0.2);
  scenes::ObjectCatalog catalog{{wide}};
  sim::SceneGeneratorConfig scene;
  scene.target = wide.name;
  SimRobot robot(sim::generate_scene(catalog, scene, 3, 0));
  const JointVector before = robot.state().q;
  const GraspResult r = execute_grasp(robot, wide, 1, robot.world().T_world_object(1));
  EXPECT_EQ(r.outcome, GraspOutcome::no_grasp);
  EXPECT_EQ(to_string(r.outcome), "no grasp fits");
  EXPECT_NE(r.message.find("cube12"), std::string::npos) << r.message;
  EXPECT_TRUE(robot.state().q.isApprox(before, 1e-9)) << "the arm moved";
  const GraspSet set = validated_grasps(wide, GraspConfig{}, SimRobotConfig{}, quick());
  EXPECT_TRUE(set.grasps.empty());
  EXPECT_EQ(set.candidates, 0);
}

}  // namespace
}  // namespace posetriage::robot
