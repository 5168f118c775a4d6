#include "experiments/loop/methods.hpp"

#include <algorithm>
#include <chrono>
#include <map>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/pipeline/features.hpp"
#include "core/pipeline/learned_stages.hpp"
#include "core/registration/global_registration.hpp"
#include "experiments/loop/mitigations.hpp"
#include "robot/view_source.hpp"

namespace posetriage::experiments::loop {

namespace pl = core::pipeline;
namespace mit = core::mitigation;

/// The global-registration baseline per object, its model features computed once.
class GlobalRegistrations {
 public:
  explicit GlobalRegistrations(core::registration::GlobalRegistrationConfig config)
      : config_(std::move(config)) {}

  pl::TriageResult run(const pl::Observation& obs, const scenes::ObjectSpec& object,
                       std::uint64_t seed) {
    auto& g = by_object_[object.name];
    if (!g) {
      // Dense enough for every voxel of the surface to hold several points, with face normals.
      const core::geometry::PointCloud model =
          core::geometry::sample_surface(scenes::surface_mesh(object), 8000, 1);
      g = std::make_unique<core::registration::GlobalRegistration>(model.points, model.normals,
                                                                   config_);
    }
    const core::registration::GlobalRegistrationResult r =
        g->register_scene(obs.scene, static_cast<std::uint32_t>(seed));
    pl::TriageResult out;
    out.decision = r.found ? pl::Decision::grasp : pl::Decision::give_up;
    out.reason = r.found ? "FPFH + RANSAC, inlier fraction " + std::to_string(r.inlier_fraction) +
                               (r.refined ? ", refined by ICP" : "")
                         : std::string(core::registration::to_string(r.status)) + ": " + r.message;
    out.T_scene_model = r.T_scene_model;
    out.T_icp = r.T_scene_model;
    out.ms.registration = r.features_ms + r.ransac_ms;
    out.ms.estimate = r.refine_ms;
    out.ms.total = r.time_ms;
    return out;
  }

 private:
  core::registration::GlobalRegistrationConfig config_;
  std::map<std::string, std::unique_ptr<core::registration::GlobalRegistration>> by_object_;
};

namespace {

// The view source with the time its moves and captures take (simulated physics and rendering,
// or a real arm's motion), which is the robot's, not the loop's computation.
class TimedViews : public mit::ViewSource {
 public:
  explicit TimedViews(mit::ViewSource& views) : views_(views) {}
  Eigen::Isometry3d current_view() override { return views_.current_view(); }
  mit::ViewAttempt capture_from(const Eigen::Isometry3d& T_world_cam) override {
    const auto start = std::chrono::steady_clock::now();
    mit::ViewAttempt a = views_.capture_from(T_world_cam);
    ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return a;
  }
  double ms = 0.0;

 private:
  mit::ViewSource& views_;
};

}  // namespace

LoopMethods::LoopMethods(const config::BenchmarkConfig& config,
                         const std::vector<config::Method>& methods,
                         const config::SceneConfig& scene_config)
    : config_(config), scene_config_(scene_config) {
  mitigation_config_ = config::load_mitigation_config(config.mitigation_config);
  pipeline_ = config.pipeline;
  pipeline_.icp = scene_config.registration.icp;
  pipeline_.metrics = scene_config.registration.metrics;
  pipeline_.budget = mitigation_config_.budget;
  const auto uses = [&](config::Method m) {
    return std::find(methods.begin(), methods.end(), m) != methods.end();
  };
  if (uses(config::Method::global_registration))
    global_ = std::make_unique<GlobalRegistrations>(config.global_registration);
  if (uses(config::Method::posetriage) || uses(config::Method::oracle)) {
    detector_ = std::make_unique<pl::LearnedDetector>(config.detector, config.detector_threshold);
  }
  if (uses(config::Method::posetriage))
    attributor_ = std::make_unique<pl::LearnedAttributor>(config.attributor);
  if (uses(config::Method::posetriage) || uses(config::Method::oracle) ||
      uses(config::Method::always_mitigate)) {
    reconstruction_ = make_mitigation(core::ErrorCase::noise, mitigation_config_);
    bo_icp_ = make_mitigation(core::ErrorCase::bad_init, mitigation_config_);
  }
}

LoopMethods::~LoopMethods() = default;

std::string LoopMethods::detector_description() const {
  if (!detector_) return "not used";
  const auto& m = detector_->meta();
  return m.architecture.name + " (" + config_.detector + "), threshold " +
         std::to_string(detector_->threshold()) + ", trained by revision " + m.created_by +
         " on data " + m.data_hash;
}

std::string LoopMethods::attributor_description() const {
  if (!attributor_) return "not used";
  const auto& m = attributor_->meta();
  return m.architecture.name + " (" + config_.attributor + ", input " + m.input +
         "), trained by revision " + m.created_by + " on data " + m.data_hash;
}

pl::TriageResult LoopMethods::run(config::Method method, const pl::Observation& obs,
                                  MethodScene& scene) {
  if (method == config::Method::hypothesis) {
    // The start itself: what grasping without any estimation would do.
    pl::TriageResult r;
    r.decision = pl::Decision::grasp;
    r.reason = "the initial hypothesis, no estimation";
    r.T_scene_model = obs.T_scene_model_init;
    r.T_icp = obs.T_scene_model_init;
    return r;
  }
  if (method == config::Method::icp) {
    pl::TriageResult r = pl::mitigate_all(obs, pl::Mitigations{}, pipeline_);
    r.reason = "plain ICP from the hypothesis";
    return r;
  }
  if ((method == config::Method::global_registration && !global_) ||
      (method == config::Method::posetriage && !attributor_) ||
      ((method == config::Method::posetriage || method == config::Method::oracle) && !detector_) ||
      (method != config::Method::global_registration && !bo_icp_) ||
      (method == config::Method::global_registration && scene.object == nullptr)) {
    throw std::logic_error("LoopMethods: " + to_string(method) + " was not set up");
  }
  if (method == config::Method::global_registration)
    return global_->run(obs, *scene.object, scene.seed);
  // A fresh next-best-view on a fresh view source: its noise draws from the scene's seed, so
  // every method that moves the camera sees the same wrist captures.
  std::unique_ptr<robot::RobotViewSource> robot_views;
  std::unique_ptr<TimedViews> views;
  std::unique_ptr<mit::Mitigation> nbv;
  if (scene.robot != nullptr) {
    robot_views = wrist_views(*scene.robot, mitigation_config_, scene_config_.render.sample.sensor,
                              scene.seed);
    views = std::make_unique<TimedViews>(*robot_views);
    nbv = make_mitigation(core::ErrorCase::occlusion, mitigation_config_, {views.get()});
  }
  // A noise mitigation that takes views of its own needs this scene's camera too.
  std::unique_ptr<mit::Mitigation> noise_with_views;
  if (views && takes_views(core::ErrorCase::noise, mitigation_config_)) {
    noise_with_views = make_mitigation(core::ErrorCase::noise, mitigation_config_, {views.get()});
  }
  const pl::Mitigations mitigations{
      nullptr, noise_with_views ? noise_with_views.get() : reconstruction_.get(), bo_icp_.get(),
      nbv.get()};
  pl::TriageResult r;
  if (method == config::Method::always_mitigate) {
    r = pl::mitigate_all(obs, mitigations, pipeline_);
  } else {
    const pl::OracleAttributor oracle(scene.truth);
    const pl::ErrorAttributor& attributor = method == config::Method::oracle
                                                ? static_cast<const pl::ErrorAttributor&>(oracle)
                                                : *attributor_;
    r = pl::TriagePipeline(*detector_, attributor, mitigations, pipeline_).run(obs);
  }
  r.ms.robot = views ? views->ms : 0.0;
  scene.moved_robot = scene.moved_robot ||
                      std::any_of(r.trace.begin(), r.trace.end(), [](const pl::StageRecord& t) {
                        return t.stage == pl::Stage::mitigate && t.views > 0;
                      });
  return r;
}

}  // namespace posetriage::experiments::loop
