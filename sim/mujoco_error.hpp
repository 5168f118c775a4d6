#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace posetriage::sim {

/// A MuJoCo error or warning, with what posetriage was doing when it happened.
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Installs MuJoCo's error and warning hooks (once per process; later calls do nothing). Both
/// throw MujocoError carrying MuJoCo's message and the innermost MujocoScope's context.
void install_mujoco_hooks();

/// MuJoCo warnings raised in this process so far (tests check that none happened).
std::size_t mujoco_warning_count();

/// Names what the current thread is doing with MuJoCo ("loading scene for 'cracker_box'"), so
/// that a MuJoCo error raised meanwhile says so. Scopes nest; the innermost one is reported.
class MujocoScope {
 public:
  explicit MujocoScope(std::string context);
  ~MujocoScope();
  MujocoScope(const MujocoScope&) = delete;
  MujocoScope& operator=(const MujocoScope&) = delete;

  /// The current thread's context chain, outermost first ("a: b"); empty outside any scope.
  static std::string current();
};

}  // namespace posetriage::sim
