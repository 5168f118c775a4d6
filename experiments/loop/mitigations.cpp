#include "experiments/loop/mitigations.hpp"

#include "core/error.hpp"
#include "core/learning/reconstructor.hpp"
#include "core/mitigation/bo_icp.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/mitigation/reconstruction.hpp"
#include "core/mitigation/robust_icp.hpp"

namespace posetriage::experiments::loop {

std::unique_ptr<core::mitigation::Mitigation> make_mitigation(
    core::ErrorCase error_case, const config::MitigationConfig& config,
    const MitigationContext& context) {
  switch (error_case) {
    case core::ErrorCase::noise: {
      if (config.noise == config::NoiseMitigation::robust_icp)
        return std::make_unique<core::mitigation::RobustIcp>(config.robust_icp, context.views);
      auto network = std::make_shared<const core::learning::Reconstructor>(
          core::learning::Reconstructor::load(config.reconstruction_model, nullptr));
      return std::make_unique<core::mitigation::Reconstruction>(network, config.reconstruction);
    }
    case core::ErrorCase::bad_init:
      return std::make_unique<core::mitigation::BoIcp>(config.bo_icp);
    case core::ErrorCase::occlusion:
      if (context.views == nullptr) {
        throw core::InputError("--case",
                               "occlusion needs a new view: next-best-view moves a robot's wrist "
                               "camera, and this run has none");
      }
      return std::make_unique<core::mitigation::NextBestView>(*context.views,
                                                              config.next_best_view.mitigation);
    default:
      break;
  }
  throw core::InputError("--case", "no mitigation here for " + core::to_string(error_case));
}

bool takes_views(core::ErrorCase error_case, const config::MitigationConfig& config) {
  switch (error_case) {
    case core::ErrorCase::occlusion:
      return true;
    case core::ErrorCase::noise:
      return config.noise == config::NoiseMitigation::robust_icp && config.robust_icp.views > 0;
    default:
      return false;
  }
}

std::unique_ptr<robot::RobotViewSource> wrist_views(robot::Robot& robot,
                                                    const config::MitigationConfig& config,
                                                    const sim::DepthSensorConfig& sensor,
                                                    std::uint64_t seed) {
  robot::RobotViewSourceConfig camera = config.next_best_view.camera;
  camera.sensor = sensor;
  camera.seed = seed;
  return std::make_unique<robot::RobotViewSource>(robot, camera);
}

}  // namespace posetriage::experiments::loop
