#pragma once

#include <gtest/gtest.h>

#include "sim/mujoco_error.hpp"

namespace posetriage::testing {

/// Fixture for simulation tests: fails the test if MuJoCo raised any warning while it ran, even
/// one that the code under test caught.
class MujocoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::install_mujoco_hooks();
    warnings_at_start_ = sim::mujoco_warning_count();
  }
  void TearDown() override {
    EXPECT_EQ(sim::mujoco_warning_count(), warnings_at_start_ + expected_warnings_)
        << "MuJoCo raised a warning during this test";
  }
  /// For tests that provoke warnings on purpose.
  void expect_warnings(std::size_t count) { expected_warnings_ = count; }

 private:
  std::size_t warnings_at_start_ = 0;
  std::size_t expected_warnings_ = 0;
};

}  // namespace posetriage::testing
