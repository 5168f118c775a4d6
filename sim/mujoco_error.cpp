#include "sim/mujoco_error.hpp"

#include <mujoco/mujoco.h>

#include <atomic>
#include <mutex>
#include <vector>

namespace posetriage::sim {

namespace {

thread_local std::vector<std::string> scopes;
std::atomic<std::size_t> warnings{0};

[[noreturn]] void raise(const char* kind, const char* message) {
  const std::string context = MujocoScope::current();
  throw MujocoError(std::string("MuJoCo ") + kind + (context.empty() ? "" : " while " + context) +
                    ": " + message);
}

// MuJoCo calls these from C; exceptions unwind through its frames on this platform (tested in
// tests/sim/mujoco_error_test.cpp), which stops the failing call instead of exit().
void on_error(const char* message) { raise("error", message); }
void on_warning(const char* message) {
  ++warnings;
  raise("warning", message);
}

}  // namespace

void install_mujoco_hooks() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = &on_error;
    mju_user_warning = &on_warning;
  });
}

std::size_t mujoco_warning_count() { return warnings.load(); }

MujocoScope::MujocoScope(std::string context) { scopes.push_back(std::move(context)); }

MujocoScope::~MujocoScope() { scopes.pop_back(); }

std::string MujocoScope::current() {
  std::string chain;
  for (const auto& s : scopes) chain += (chain.empty() ? "" : ": ") + s;
  return chain;
}

}  // namespace posetriage::sim
