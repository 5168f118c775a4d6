#pragma once

#include <chrono>

namespace posetriage::core {

/// Milliseconds on the steady clock since `start`.
inline double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace posetriage::core
