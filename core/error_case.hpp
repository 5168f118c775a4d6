#pragma once

#include <optional>
#include <string>

namespace posetriage::core {

/// Why a pose estimate fails, with the fixed labels on disk (DESIGN "Conventions"). The
/// generator injects them, the attributor predicts them, the mitigations are made for them.
enum class ErrorCase { none = 0, noise = 1, bad_init = 2, occlusion = 3 };

std::string to_string(ErrorCase error_case);
/// Parses "none", "noise", "bad_init" or "occlusion"; nullopt otherwise.
std::optional<ErrorCase> error_case_from_string(const std::string& text);

}  // namespace posetriage::core
