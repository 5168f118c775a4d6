#include "robot/mujoco/sim_backend.hpp"

#include <limits>

#include "core/error.hpp"
#include "core/geometry/camera.hpp"
#include "robot/grasp.hpp"

namespace posetriage::robot::mujoco {

Frame sample_frame(const sim::Sample& s) {
  Frame f;
  f.depth = s.depth;
  f.rgb = s.clean.rgb;
  f.segmentation = s.clean.object_id;
  f.K = s.clean.camera;
  f.T_world_cam = s.T_world_cam;
  // The organised cloud only where the points left their pixels' rays (the noise case's shifted
  // patches); otherwise the depth image says it all, as a depth camera's frame does.
  if (core::geometry::back_project(s.depth, s.clean.camera).points == s.scene.points) return f;
  // The k-th scene point belongs to the k-th pixel with depth (row-major, as back-projected).
  f.xyz.assign(3 * s.depth.depth.size(), std::numeric_limits<float>::quiet_NaN());
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.depth.depth.size() && k < s.scene.size(); ++i) {
    if (!(s.depth.depth[i] > 0.0f)) continue;
    for (int c = 0; c < 3; ++c) f.xyz[3 * i + c] = static_cast<float>(s.scene.points[k][c]);
    ++k;
  }
  return f;
}

SceneInfo sample_scene_info(const sim::Sample& s) {
  SceneInfo info;
  info.object = s.spec.objects.front().object.name;
  info.object_id = 1;
  info.region_centre = s.crop.centre;
  info.region_radius = s.crop.radius;
  info.region_z_min = s.crop.z_min;
  info.region_z_max = s.crop.z_max;
  info.T_world_object_init = s.T_world_cam * s.T_cam_object_init;
  info.has_truth = true;
  info.T_world_object_truth = s.T_world_cam * s.T_cam_object;
  return info;
}

SceneInfo SimRobotView::prepare(const SceneRequest&) {
  throw UnsupportedError(
      "this simulated robot was built for a given scene; it cannot prepare another");
}

GraspResult execute_grasp(SimRobot& robot, const scenes::ObjectSpec& object, int object_id,
                          const Eigen::Isometry3d& T_world_object, const GraspConfig& config) {
  SimRobotView view(robot);
  return robot::execute_grasp(static_cast<Robot&>(view), object, object_id, T_world_object, config);
}

class SimBackend::SceneCamera : public Sensor {
 public:
  explicit SceneCamera(const sim::Sample& sample) : frame_(sample_frame(sample)) {}
  Frame capture() override { return frame_; }

 private:
  Frame frame_;
};

SimBackend::SimBackend(scenes::ObjectCatalog catalog, sim::SampleConfig sample_config,
                       SimRobotConfig robot_config, double settle)
    : catalog_(std::move(catalog)),
      sample_config_(std::move(sample_config)),
      robot_config_(std::move(robot_config)),
      settle_(settle) {}

SimBackend::~SimBackend() = default;

SceneInfo SimBackend::prepare(const SceneRequest& request) {
  const std::optional<sim::ErrorCase> error_case = sim::error_case_from_string(request.error_case);
  if (!error_case) {
    throw core::InputError("scene request", "unknown error case '" + request.error_case +
                                                "' (none, noise, bad_init or occlusion)");
  }
  sim::SampleConfig config = sample_config_;
  if (!request.object.empty()) {
    catalog_.find(request.object);  // throws InputError naming the object if unknown
    config.scene.target = request.object;
  }
  return adopt(sim::make_sample(catalog_, config, *error_case, request.seed, 0));
}

SceneInfo SimBackend::adopt(sim::Sample sample) {
  // The new scene replaces the old one only once it is complete.
  // The arm's scene keeps the boards (they have no contacts): the wrist camera must see them too.
  scenes::SceneSpec spec = settled_scene(sample);
  spec.occluders = sample.spec.occluders;
  auto robot = std::make_unique<SimRobot>(std::move(spec), robot_config_, settle_);
  // A reflective target is reflective to the wrist camera too.
  if (!sample.reflective.empty()) robot->set_reflective(1, sample.reflective);
  auto camera = std::make_unique<SceneCamera>(sample);
  sample_ = std::move(sample);
  robot_ = std::move(robot);
  scene_camera_ = std::move(camera);
  return sample_scene_info(*sample_);
}

namespace {
constexpr const char* kNoScene = "sim backend: no scene is prepared yet (prepare one first)";
}

const sim::Sample& SimBackend::sample() const {
  if (!sample_) throw std::runtime_error(kNoScene);
  return *sample_;
}

const SimRobot& SimBackend::robot() const {
  if (!robot_) throw std::runtime_error(kNoScene);
  return *robot_;
}

SimRobot& SimBackend::sim_robot() {
  if (!robot_) throw std::runtime_error(kNoScene);
  return *robot_;
}

Sensor& SimBackend::wrist_camera() { return sim_robot(); }
Sensor* SimBackend::scene_camera() {
  sim_robot();
  return scene_camera_.get();
}
Arm& SimBackend::arm() { return sim_robot(); }
Gripper& SimBackend::gripper() { return sim_robot(); }
const Truth* SimBackend::truth() const { return &truth_; }

}  // namespace posetriage::robot::mujoco
