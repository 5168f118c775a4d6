// Physics-validated grasp sets: deterministic, cached on disk, and an object no grasp fits
// reports so without the arm moving.

#include "robot/mujoco/grasp_validation.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "sim/scene_generator.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::robot {
namespace {

// A box of `size` as an OBJ mesh object (its collision file is its visual file).
scenes::ObjectSpec box_mesh(const testing::TempDir& dir, const std::string& name,
                            const Eigen::Vector3d& size, double mass) {
  scenes::ObjectSpec o;
  o.name = name;
  o.shape = scenes::ShapeKind::mesh;
  o.visual_mesh = o.collision_mesh = dir.file(name + ".obj");
  testing::write_obj(o.visual_mesh, core::geometry::make_box(size));
  o.mass = mass;
  return o;
}

// A cube of edge `edge`.
scenes::ObjectSpec cube_mesh(const testing::TempDir& dir, const std::string& name, double edge,
                             double mass) {
  return box_mesh(dir, name, Eigen::Vector3d::Constant(edge), mass);
}

// A small validation: two candidates, one offset trial each.
mujoco::GraspValidationConfig quick() {
  mujoco::GraspValidationConfig c;
  c.candidates = 2;
  c.enough = 1;
  c.offset_trials = 1;
  c.settle = 0.3;
  return c;
}

void expect_same(const std::vector<Grasp>& a, const std::vector<Grasp>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].T_object_tcp.isApprox(b[i].T_object_tcp, 1e-12)) << i;
    EXPECT_EQ(a[i].robustness, b[i].robustness) << i;
    EXPECT_EQ(a[i].width, b[i].width) << i;
  }
}

void expect_same(const mujoco::GraspSet& a, const mujoco::GraspSet& b) {
  expect_same(a.grasps, b.grasps);
  expect_same(a.untested, b.untested);
}

class GraspValidationTest : public testing::MujocoTest {};

TEST_F(GraspValidationTest, SetIsDeterministicAndCached) {
  testing::TempDir dir;
  const scenes::ObjectSpec cube = cube_mesh(dir, "cube5", 0.05, 0.1);
  const GraspConfig grasping;
  const mujoco::SimRobotConfig robot;
  const mujoco::GraspSet memory = mujoco::validated_grasps(cube, grasping, robot, quick());
  ASSERT_FALSE(memory.grasps.empty()) << "no grasp of a 5 cm cube held in physics";
  EXPECT_GT(memory.grasps.front().robustness, 0.0);
  EXPECT_FALSE(memory.loaded);
  EXPECT_GT(memory.executed, 0);

  mujoco::GraspValidationConfig cached = quick();
  cached.cache_dir = dir.file("cache");
  const mujoco::GraspSet written = mujoco::validated_grasps(cube, grasping, robot, cached);
  EXPECT_FALSE(written.loaded);
  ASSERT_TRUE(std::filesystem::is_regular_file(written.file)) << written.file;
  expect_same(memory, written);  // computed twice: the same set

  const mujoco::GraspSet loaded = mujoco::validated_grasps(cube, grasping, robot, cached);
  EXPECT_TRUE(loaded.loaded);
  EXPECT_EQ(loaded.executed, 0);
  EXPECT_EQ(loaded.file, written.file);
  expect_same(written, loaded);

  // Another hand is another key: not served from the first set's file.
  GraspConfig narrow = grasping;
  narrow.max_opening = 0.07;
  mujoco::GraspValidationConfig none = cached;
  none.candidates = 0;  // nothing executed: only the key is looked at
  const mujoco::GraspSet other = mujoco::validated_grasps(cube, narrow, robot, none);
  EXPECT_FALSE(other.loaded);
  EXPECT_NE(other.file, written.file);
}

// A 3 x 5 x 6 cm box rests on any of its six faces. Every drop's resting pose is validated, so
// the set holds grasps from above for each of them; the sampled grasps no trial executed stay
// behind them (robustness 0), and none that failed is among them.
TEST_F(GraspValidationTest, EveryRestingPoseHasGraspsFromAbove) {
  testing::TempDir dir;
  const scenes::ObjectSpec box = box_mesh(dir, "box356", Eigen::Vector3d(0.03, 0.05, 0.06), 0.08);
  const GraspConfig grasping;
  const mujoco::SimRobotConfig robot;
  const mujoco::GraspSet set = mujoco::validated_grasps(box, grasping, robot, quick());
  EXPECT_EQ(set.rests, 6) << "a box has six faces to rest on";
  ASSERT_FALSE(set.grasps.empty());
  for (const Grasp& g : set.grasps) EXPECT_GT(g.robustness, 0.0);
  for (const Grasp& g : set.untested) EXPECT_EQ(g.robustness, 0.0);
  const std::vector<Grasp> all = mujoco::planner_grasps(set);
  ASSERT_EQ(all.size(), set.grasps.size() + set.untested.size());
  EXPECT_LE(static_cast<int>(all.size()), set.candidates + static_cast<int>(set.grasps.size()));
  // Lying on each face (turned about x and y): the best planned grasp is validated.
  const Eigen::Vector3d base = robot.mount.T_world_base.translation();
  for (int a = 0; a < 2; ++a) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(a);
    for (const double angle : {0.0, M_PI / 2, -M_PI / 2, M_PI}) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      T.translation().z() = 0.5 * (T.linear() * Eigen::Vector3d(0.03, 0.05, 0.06)).cwiseAbs().z();
      const GraspPlan plan = plan_grasps(box, all, T, base, grasping);
      ASSERT_FALSE(plan.candidates.empty()) << angle;
      EXPECT_GT(plan.candidates.front().grasp.robustness, 0.0)
          << "turned " << angle << " about " << axis.transpose();
    }
  }
  // The cache keeps both lists.
  mujoco::GraspValidationConfig cached = quick();
  cached.cache_dir = dir.file("cache");
  mujoco::validated_grasps(box, grasping, robot, cached);
  const mujoco::GraspSet loaded = mujoco::validated_grasps(box, grasping, robot, cached);
  ASSERT_TRUE(loaded.loaded);
  expect_same(set, loaded);
}

TEST_F(GraspValidationTest, NoGraspFitsWithoutMoving) {
  testing::TempDir dir;
  const scenes::ObjectSpec wide = cube_mesh(dir, "cube12", 0.12, 0.2);
  scenes::ObjectCatalog catalog{{wide}};
  sim::SceneGeneratorConfig scene;
  scene.target = wide.name;
  mujoco::SimRobot robot(sim::generate_scene(catalog, scene, 3, 0));
  const kinematics::JointVector before = robot.state().q;
  const GraspResult r = mujoco::execute_grasp(robot, wide, 1, robot.world().T_world_object(1));
  EXPECT_EQ(r.outcome, GraspOutcome::no_grasp);
  EXPECT_EQ(to_string(r.outcome), "no grasp fits");
  EXPECT_NE(r.message.find("cube12"), std::string::npos) << r.message;
  EXPECT_TRUE(robot.state().q.isApprox(before, 1e-9)) << "the arm moved";
  const mujoco::GraspSet set =
      mujoco::validated_grasps(wide, GraspConfig{}, mujoco::SimRobotConfig{}, quick());
  EXPECT_TRUE(set.grasps.empty());
  EXPECT_EQ(set.candidates, 0);
}

}  // namespace
}  // namespace posetriage::robot
