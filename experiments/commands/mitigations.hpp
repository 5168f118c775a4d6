#pragma once

#include <memory>

#include "core/error_case.hpp"
#include "core/mitigation/mitigation.hpp"
#include "experiments/config/mitigation_config.hpp"

namespace posetriage::experiments {

/// The mitigation made for `error_case` as `config` sets it up (the explicit registry: noise ->
/// reconstruction, bad_init -> BO-ICP). Throws core::InputError for a case without one here or
/// a model file that does not load.
std::unique_ptr<core::mitigation::Mitigation> make_mitigation(core::ErrorCase error_case,
                                                              const MitigationConfig& config);

}  // namespace posetriage::experiments
