#include "experiments/config/robot_config.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <utility>

#include "experiments/config/pose_file.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

void read_point(YamlReader& r, const std::string& key, Eigen::Vector3d& p) {
  if (!r.has(key)) return;
  const YAML::Node list = r.take(key);
  if (!list.IsSequence() || list.size() != 3)
    r.fail(key, "must be a list of three numbers [x, y, z] (m, world)");
  for (int k = 0; k < 3; ++k) p[k] = r.convert<double>(list[k], key);
  if (!p.allFinite()) r.fail(key, "must be finite");
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

template <std::size_t N>
void read_names(YamlReader& r, const std::string& key, std::array<std::string, N>& names) {
  if (!r.has(key)) return;
  const YAML::Node list = r.take(key);
  if (!list.IsSequence() || list.size() != N)
    r.fail(key, "must be a list of " + std::to_string(N) + " names");
  for (std::size_t k = 0; k < N; ++k) names[k] = r.convert<std::string>(list[k], key);
}

void read_joints(YamlReader& r, const std::string& key, robot::kinematics::JointVector& q) {
  if (!r.has(key)) return;
  const YAML::Node list = r.take(key);
  if (!list.IsSequence() || list.size() != 7) r.fail(key, "must be a list of 7 numbers");
  for (int k = 0; k < 7; ++k) q[k] = r.convert<double>(list[k], key);
  if (!q.allFinite()) r.fail(key, "must be finite");
}

void read_arm(YamlReader r, robot::mujoco::ExternalArm& a) {
  r.read("mjcf", a.mjcf)
      .read("tcp_site", a.tcp_site)
      .read("wrist_camera", a.wrist_camera)
      .read("base_body", a.base_body)
      .read("max_opening", a.max_opening);
  read_names(r, "joints", a.joints);
  read_names(r, "servos", a.servos);
  read_names(r, "fingers", a.fingers);
  read_names(r, "finger_motors", a.finger_motors);
  read_names(r, "pads", a.pads);
  read_joints(r, "ready", a.ready);
  read_joints(r, "max_speed", a.max_speed);
  if (!(a.max_speed.array() > 0.0).all()) r.fail("max_speed", "must be positive (rad/s)");
  if (!(std::isfinite(a.max_opening) && a.max_opening >= 0.02))
    r.fail("max_opening", "must be a width of at least 0.02 (m): the widest grasp is 1 cm less");
  r.finish();
}

}  // namespace

void read_robot_section(YamlReader r, RobotSettings& s) {
  YamlReader safety = r.section("safety");
  Eigen::Vector3d lo = s.safety.workspace.min(), hi = s.safety.workspace.max();
  read_point(safety, "workspace_min", lo);
  read_point(safety, "workspace_max", hi);
  if (!(lo.array() < hi.array()).all())
    safety.fail("workspace_max", "must exceed workspace_min on every axis");
  s.safety.workspace = Eigen::AlignedBox3d(lo, hi);
  safety.read("max_linear_speed", s.safety.max_linear_speed)
      .read("max_angular_speed", s.safety.max_angular_speed)
      .read("max_grip_force", s.safety.max_grip_force);
  // The Panda's hard bounds (robot::HardLimits): a config can only tighten them.
  if (const auto problem = robot::check_safety_limits(s.safety))
    safety.fail(problem->key, problem->message);
  safety.finish();
  read_arm(r.section("arm"), s.arm);
  YamlReader hand = r.section("hand");
  hand.read("max_opening", s.hand_opening);
  // The palm is 0.2 m long and the widest grasp 1 cm less than the opening.
  if (!(std::isfinite(s.hand_opening) && s.hand_opening >= 0.02 && s.hand_opening <= 0.16))
    hand.fail("max_opening", "must be a width from 0.02 to 0.16 (m)");
  hand.finish();
  YamlReader remote = r.section("remote");
  remote.read("endpoint", s.remote.endpoint)
      .read("timeout", s.remote.timeout)
      .read("motion_timeout", s.remote.motion_timeout);
  if (s.remote.endpoint.empty())
    remote.fail("endpoint", "must name the robot server, e.g. tcp://HOST:5555");
  const std::string bad_endpoint = robot::endpoint_problem(s.remote.endpoint, false);
  if (!bad_endpoint.empty()) remote.fail("endpoint", bad_endpoint);
  for (const auto& [key, value] :
       {std::pair<const char*, double>{"timeout", s.remote.timeout},
        std::pair<const char*, double>{"motion_timeout", s.remote.motion_timeout}}) {
    if (!(positive(value) && value <= robot::kMaxTimeout)) {
      std::ostringstream text;
      text << "must be a time in (0, " << robot::kMaxTimeout << "] s, got " << value;
      remote.fail(key, text.str());
    }
  }
  remote.finish();
  if (r.has("task")) {
    // The task of a real robot's pick: which object, where it stands, where ICP starts.
    YamlReader t = r.section("task");
    robot::SceneInfo task;
    t.read("object", task.object)
        .read("object_id", task.object_id)
        .read("region_radius", task.region_radius);
    if (task.object.empty()) t.fail("object", "name the catalog object to pick");
    Eigen::Vector3d centre(0.0, 0.0, 0.0);
    if (!t.has("region_centre"))
      t.fail("region_centre", "give the region's centre [x, y, z] (m, world; z is ignored)");
    read_point(t, "region_centre", centre);
    task.region_centre = centre.head<2>();
    Eigen::Vector3d z(0.0, 0.0, 0.0);
    if (!t.has("region_z")) t.fail("region_z", "give [z_min, z_max, 0] (m, world) of the region");
    read_point(t, "region_z", z);
    task.region_z_min = z.x();
    task.region_z_max = z.y();
    if (!positive(task.region_radius)) t.fail("region_radius", "must be a positive radius (m)");
    if (!(task.region_z_min < task.region_z_max)) t.fail("region_z", "z_min must be below z_max");
    YamlReader h = t.section("hypothesis");
    task.T_world_object_init = read_pose(h);
    h.finish();
    task.has_truth = false;
    t.finish();
    s.task = task;
  }
  if (r.has("grasps")) {
    YamlReader g = r.section("grasps");
    g.read("validate", s.validate_grasps).read("cache_dir", s.grasp_cache_dir);
    g.finish();
  }
  r.finish();
  s.remote.safety = s.safety;
}

robot::mujoco::SimRobotConfig sim_robot_config(const RobotSettings& settings) {
  robot::mujoco::SimRobotConfig config;
  config.safety = settings.safety;
  config.external = settings.arm;
  config.mount.max_opening = settings.hand_opening;
  return config;
}

robot::GraspConfig grasp_config(const RobotSettings& settings) {
  robot::GraspConfig config;
  config.max_opening = settings.arm.mjcf.empty() ? settings.hand_opening : settings.arm.max_opening;
  return config;
}

robot::mujoco::GraspValidationConfig grasp_validation_config(const RobotSettings& settings) {
  robot::mujoco::GraspValidationConfig config;
  config.cache_dir = settings.grasp_cache_dir;
  return config;
}

std::string to_yaml(const RobotSettings& s) {
  std::ostringstream os;
  os.precision(10);
  const auto point = [&](const Eigen::Vector3d& p) {
    return "[" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
           std::to_string(p.z()) + "]";
  };
  os << "robot:\n  safety:\n    workspace_min: " << point(s.safety.workspace.min())
     << "\n    workspace_max: " << point(s.safety.workspace.max())
     << "\n    max_linear_speed: " << s.safety.max_linear_speed
     << "\n    max_angular_speed: " << s.safety.max_angular_speed
     << "\n    max_grip_force: " << s.safety.max_grip_force
     << "\n  remote:\n    endpoint: " << s.remote.endpoint << "\n    timeout: " << s.remote.timeout
     << "\n    motion_timeout: " << s.remote.motion_timeout
     << "\n  hand:\n    max_opening: " << s.hand_opening << "\n";
  // Only when set: the defaults leave the text (and the hash of configs written before) as is.
  if (!s.validate_grasps || !s.grasp_cache_dir.empty()) {
    os << "  grasps:\n    validate: " << (s.validate_grasps ? "true" : "false")
       << "\n    cache_dir: \"" << s.grasp_cache_dir << "\"\n";
  }
  if (s.task) {
    const robot::SceneInfo& t = *s.task;
    const Eigen::Matrix4d M = t.T_world_object_init.matrix();
    os << "  task:\n    object: " << t.object << "\n    object_id: " << t.object_id
       << "\n    region_centre: [" << t.region_centre.x() << ", " << t.region_centre.y()
       << ", 0]\n    region_radius: " << t.region_radius << "\n    region_z: [" << t.region_z_min
       << ", " << t.region_z_max << ", 0]\n    hypothesis:\n      matrix: [";
    for (int k = 0; k < 16; ++k) os << (k ? ", " : "") << M(k / 4, k % 4);
    os << "]\n";
  }
  if (!s.arm.mjcf.empty()) {
    const robot::mujoco::ExternalArm& a = s.arm;
    const auto list = [&](const auto& items) {
      std::string text = "[";
      for (std::size_t k = 0; k < items.size(); ++k) text += (k ? ", " : "") + items[k];
      return text + "]";
    };
    const auto joints = [&](const robot::kinematics::JointVector& q) {
      std::ostringstream t;
      t.precision(10);
      t << "[";
      for (int k = 0; k < 7; ++k) t << (k ? ", " : "") << q[k];
      return t.str() + "]";
    };
    os << "  arm:\n    mjcf: " << a.mjcf << "\n    joints: " << list(a.joints)
       << "\n    servos: " << list(a.servos) << "\n    fingers: " << list(a.fingers)
       << "\n    finger_motors: " << list(a.finger_motors) << "\n    pads: " << list(a.pads)
       << "\n    tcp_site: " << a.tcp_site << "\n    wrist_camera: " << a.wrist_camera
       << "\n    base_body: " << a.base_body << "\n    ready: " << joints(a.ready)
       << "\n    max_speed: " << joints(a.max_speed) << "\n    max_opening: " << a.max_opening
       << "\n";
  }
  return os.str();
}

}  // namespace posetriage::experiments::config
