// robot.task: the pick a real robot is given in the config, and pick_task's choice between it and
// a scene the backend builds; robot.hand: the opening the built-in hand and the grasp planner
// share.

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/loop/pick.hpp"
#include "experiments/loop/robot_setup.hpp"

namespace posetriage::experiments::config {
namespace {

constexpr const char* kTask =
    "robot:\n  task:\n    object: sugar_box\n    object_id: 3\n    region_centre: [0.1, -0.05, 0]\n"
    "    region_radius: 0.12\n    region_z: [0.0, 0.3, 0]\n    hypothesis:\n      translation: "
    "[0.1, -0.05, 0.09]\n"
    "      rotation_xyzw: [0, 0, 0.7071067811865476, 0.7071067811865476]\n";

TEST(RobotTask, ReadsTheTaskAndRoundTripsIt) {
  const SceneConfig c = parse_scene_config(kTask, "run.yaml");
  ASSERT_TRUE(c.robot.task.has_value());
  const robot::SceneInfo& t = *c.robot.task;
  EXPECT_EQ(t.object, "sugar_box");
  EXPECT_EQ(t.object_id, 3);
  EXPECT_TRUE(t.region_centre.isApprox(Eigen::Vector2d(0.1, -0.05)));
  EXPECT_DOUBLE_EQ(t.region_radius, 0.12);
  EXPECT_DOUBLE_EQ(t.region_z_min, 0.0);
  EXPECT_DOUBLE_EQ(t.region_z_max, 0.3);
  EXPECT_FALSE(t.has_truth);
  EXPECT_TRUE(t.T_world_object_init.translation().isApprox(Eigen::Vector3d(0.1, -0.05, 0.09)));
  EXPECT_NEAR(t.T_world_object_init.linear()(1, 0), 1.0, 1e-12);  // a quarter turn about z
  // The effective config as text parses back to the same task.
  const SceneConfig again = parse_scene_config(to_yaml(c), "effective");
  ASSERT_TRUE(again.robot.task.has_value());
  EXPECT_TRUE(again.robot.task->T_world_object_init.isApprox(t.T_world_object_init, 1e-9));
  EXPECT_EQ(config_hash(again), config_hash(c));
  EXPECT_FALSE(parse_scene_config("", "empty").robot.task.has_value());
}

TEST(RobotTask, BadTasksNameTheirKey) {
  const std::string head = "robot:\n  task:\n";
  const std::string region =
      "    region_centre: [0, 0, 0]\n    region_radius: 0.1\n    region_z: [0, 0.3, 0]\n";
  const std::string pose =
      "    hypothesis:\n      matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0.05, 0,0,0,1]\n";
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {head + region + pose, "robot.task.object"},
           {head + "    object: sugar_box\n" + pose +
                "    region_radius: 0.1\n    region_z: [0, 0.3, 0]\n",
            "robot.task.region_centre"},
           {head +
                "    object: sugar_box\n    region_centre: [0, 0, 0]\n    region_radius: 0\n    "
                "region_z: [0, 0.3, 0]\n" +
                pose,
            "robot.task.region_radius"},
           {head +
                "    object: sugar_box\n    region_centre: [0, 0, 0]\n    region_radius: 0.1\n    "
                "region_z: [0.3, 0, 0]\n" +
                pose,
            "robot.task.region_z"},
           {head + "    object: sugar_box\n" + region +
                "    hypothesis:\n      matrix: [1,0,0,0, 0,2,0,0, 0,0,1,0, 0,0,0,1]\n",
            "robot.task.hypothesis.matrix"},
           {head + "    object: sugar_box\n" + region, "robot.task.hypothesis"},
           {head + "    object: sugar_box\n" + region + pose + "    colour: red\n",
            "robot.task.colour"}}) {
    try {
      parse_scene_config(yaml, "run.yaml");
      ADD_FAILURE() << yaml << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << yaml << "\n" << e.what();
    }
  }
}

TEST(RobotHand, TheOpeningReachesTheSimulatedHandAndThePlannerAndRoundTrips) {
  const SceneConfig panda = parse_scene_config("", "empty");
  EXPECT_DOUBLE_EQ(grasp_config(panda.robot).max_opening, 0.08);
  const SceneConfig c = parse_scene_config("robot:\n  hand:\n    max_opening: 0.14\n", "run.yaml");
  EXPECT_DOUBLE_EQ(c.robot.hand_opening, 0.14);
  EXPECT_DOUBLE_EQ(sim_robot_config(c.robot).mount.max_opening, 0.14);
  EXPECT_DOUBLE_EQ(grasp_config(c.robot).max_opening, 0.14);
  const SceneConfig again = parse_scene_config(to_yaml(c), "effective");
  EXPECT_DOUBLE_EQ(again.robot.hand_opening, 0.14);
  EXPECT_EQ(config_hash(again), config_hash(c));
  EXPECT_NE(config_hash(panda), config_hash(c));
  // An external arm's own opening is the planner's.
  RobotSettings external = c.robot;
  external.arm.mjcf = "arm.xml";
  external.arm.max_opening = 0.085;
  EXPECT_DOUBLE_EQ(grasp_config(external).max_opening, 0.085);
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"robot:\n  hand:\n    max_opening: 0.2\n", "robot.hand.max_opening"},
           {"robot:\n  hand:\n    max_opening: 0.01\n", "robot.hand.max_opening"},
           {"robot:\n  hand:\n    max_opening: wide\n", "robot.hand.max_opening"},
           {"robot:\n  hand:\n    fingers: 3\n", "robot.hand.fingers"},
           {"robot:\n  arm:\n    max_opening: 0.015\n", "robot.arm.max_opening"}}) {
    try {
      parse_scene_config(yaml, "run.yaml");
      ADD_FAILURE() << yaml << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << yaml << "\n" << e.what();
    }
  }
}

// robot.grasps: read, kept out of the text (and the hash) at its defaults, round-tripped when set,
// and a bad key named.
TEST(RobotGrasps, ValidationSettingsAreReadAndRoundTrip) {
  const SceneConfig defaults = parse_scene_config("", "empty");
  EXPECT_TRUE(defaults.robot.validate_grasps);
  EXPECT_TRUE(defaults.robot.grasp_cache_dir.empty());
  EXPECT_EQ(to_yaml(defaults).find("grasps:"), std::string::npos);
  const SceneConfig c = parse_scene_config(
      "robot:\n  grasps:\n    validate: false\n    cache_dir: build/grasp_sets\n", "run.yaml");
  EXPECT_FALSE(c.robot.validate_grasps);
  EXPECT_EQ(c.robot.grasp_cache_dir, "build/grasp_sets");
  EXPECT_EQ(grasp_validation_config(c.robot).cache_dir, "build/grasp_sets");
  const SceneConfig again = parse_scene_config(to_yaml(c), "effective");
  EXPECT_FALSE(again.robot.validate_grasps);
  EXPECT_EQ(again.robot.grasp_cache_dir, "build/grasp_sets");
  EXPECT_EQ(config_hash(again), config_hash(c));
  EXPECT_NE(config_hash(defaults), config_hash(c));
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"robot:\n  grasps:\n    validate: maybe\n", "robot.grasps.validate"},
           {"robot:\n  grasps:\n    cache: x\n", "robot.grasps.cache"}}) {
    try {
      parse_scene_config(yaml, "run.yaml");
      ADD_FAILURE() << yaml << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << yaml << "\n" << e.what();
    }
  }
}

// A robot that cannot build scenes (as a real one behind the robot server), or one that can.
class FakeRobot : public robot::Robot {
 public:
  explicit FakeRobot(bool builds) : builds_(builds) {}
  robot::SceneInfo prepare(const robot::SceneRequest& request) override {
    if (!builds_)
      throw robot::UnsupportedError("robot server: prepare is not offered by this robot");
    robot::SceneInfo info;
    info.object = request.object.empty() ? "cracker_box" : request.object;
    info.has_truth = true;
    return info;
  }
  robot::Sensor& wrist_camera() override { throw std::logic_error("not used"); }
  robot::Sensor* scene_camera() override { return nullptr; }
  robot::Arm& arm() override { throw std::logic_error("not used"); }
  robot::Gripper& gripper() override { throw std::logic_error("not used"); }
  const robot::Truth* truth() const override { return nullptr; }

 private:
  bool builds_;
};

TEST(RobotTask, PickTaskTakesTheConfigsTaskOnlyWhereTheBackendCannotBuildScenes) {
  const SceneConfig with_task = parse_scene_config(kTask, "run.yaml");
  FakeRobot real(false), simulated(true);
  const robot::SceneInfo from_config = loop::pick_task(real, {"", "none", 1}, with_task.robot);
  EXPECT_EQ(from_config.object, "sugar_box");
  EXPECT_FALSE(from_config.has_truth);
  EXPECT_DOUBLE_EQ(from_config.region_radius, 0.12);
  EXPECT_EQ(loop::pick_task(real, {"foam_brick", "none", 1}, with_task.robot).object,
            "foam_brick");  // --object wins
  const robot::SceneInfo built = loop::pick_task(simulated, {"", "none", 1}, with_task.robot);
  EXPECT_EQ(built.object, "cracker_box");
  EXPECT_TRUE(built.has_truth);
  try {
    loop::pick_task(real, {"", "none", 1}, SceneConfig{}.robot);
    ADD_FAILURE() << "a robot without scenes and a config without a task was accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), "robot.task");
    EXPECT_NE(std::string(e.what()).find("prepare is not offered"), std::string::npos) << e.what();
  }
}

TEST(TablePlane, GivesEachCameraFramePointItsHeightAboveTheWorldFloor) {
  for (int k = 0; k < 6; ++k) {
    Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
    T_world_cam.linear() =
        Eigen::AngleAxisd(0.4 + 0.5 * k, Eigen::Vector3d(0.3, -1.0, 0.2 * k).normalized())
            .toRotationMatrix();
    T_world_cam.translation() = Eigen::Vector3d(0.1 * k, -0.2, 0.5 + 0.05 * k);
    const core::mitigation::SupportPlane plane = loop::table_plane(T_world_cam);
    EXPECT_NEAR(plane.normal.norm(), 1.0, 1e-12);
    for (const Eigen::Vector3d& world :
         {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.2, -0.1, 0.0),
          Eigen::Vector3d(0.05, 0.3, 0.12), Eigen::Vector3d(-0.3, 0.0, -0.02)}) {
      const Eigen::Vector3d p = T_world_cam.inverse() * world;
      EXPECT_NEAR(plane.normal.dot(p) + plane.offset, world.z(), 1e-12) << k;
    }
  }
}

}  // namespace
}  // namespace posetriage::experiments::config
