#include "experiments/commands/mitigations.hpp"

#include "core/error.hpp"
#include "core/learning/reconstructor.hpp"
#include "core/mitigation/bo_icp.hpp"
#include "core/mitigation/reconstruction.hpp"

namespace posetriage::experiments {

std::unique_ptr<core::mitigation::Mitigation> make_mitigation(core::ErrorCase error_case,
                                                              const MitigationConfig& config) {
  switch (error_case) {
    case core::ErrorCase::noise: {
      auto network = std::make_shared<const core::learning::Reconstructor>(
          core::learning::Reconstructor::load(config.reconstruction_model, nullptr));
      return std::make_unique<core::mitigation::Reconstruction>(network, config.reconstruction);
    }
    case core::ErrorCase::bad_init:
      return std::make_unique<core::mitigation::BoIcp>(config.bo_icp);
    default:
      break;
  }
  throw core::InputError("--case", "no mitigation here for " + core::to_string(error_case));
}

}  // namespace posetriage::experiments
