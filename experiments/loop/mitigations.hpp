#pragma once

// The mitigation registry: the one place that says which mitigation an error case gets and how
// it is built from the mitigation config (structural noise -> the learned reconstruction, a bad
// initial hypothesis -> BO-ICP, occlusion -> next-best-view with the wrist camera).

#include <cstdint>
#include <memory>

#include "core/error_case.hpp"
#include "core/mitigation/mitigation.hpp"
#include "experiments/config/mitigation_config.hpp"
#include "robot/interfaces.hpp"
#include "robot/view_source.hpp"

namespace posetriage::experiments::loop {

/// What a mitigation may need besides its config: the views next-best-view moves the wrist
/// camera to. Absent (a recorded frame, no robot), occlusion has no mitigation.
struct MitigationContext {
  core::mitigation::ViewSource* views = nullptr;
};

/// The mitigation made for `error_case` as `config` sets it up. Throws core::InputError for a
/// case without one (none; occlusion without views) or a model file that does not load.
std::unique_ptr<core::mitigation::Mitigation> make_mitigation(
    core::ErrorCase error_case, const config::MitigationConfig& config,
    const MitigationContext& context = {});

/// Whether the mitigation make_mitigation builds for `error_case` takes views of its own (and so
/// needs a MitigationContext with views): next-best-view, and robust_icp with `views` > 0.
bool takes_views(core::ErrorCase error_case, const config::MitigationConfig& config);

/// The wrist-camera views of `robot` as next-best-view moves them: the config's camera moves,
/// and for a simulated camera the scene's depth sensor model with its noise drawn from `seed`.
std::unique_ptr<robot::RobotViewSource> wrist_views(robot::Robot& robot,
                                                    const config::MitigationConfig& config,
                                                    const sim::DepthSensorConfig& sensor,
                                                    std::uint64_t seed);

}  // namespace posetriage::experiments::loop
