#include "experiments/loop/mitigations.hpp"

#include <gtest/gtest.h>

namespace posetriage::experiments::loop {
namespace {

TEST(MitigationRegistry, SaysWhichMitigationsTakeViewsOfTheirOwn) {
  config::MitigationConfig config;
  config.noise = config::NoiseMitigation::robust_icp;
  config.robust_icp.views = 3;
  EXPECT_TRUE(takes_views(core::ErrorCase::occlusion, config));
  EXPECT_TRUE(takes_views(core::ErrorCase::noise, config));
  EXPECT_FALSE(takes_views(core::ErrorCase::bad_init, config));
  EXPECT_FALSE(takes_views(core::ErrorCase::none, config));
  config.robust_icp.views = 0;  // the one-view search
  EXPECT_FALSE(takes_views(core::ErrorCase::noise, config));
  EXPECT_TRUE(takes_views(core::ErrorCase::occlusion, config));
  config.robust_icp.views = 3;
  config.noise = config::NoiseMitigation::reconstruction;
  EXPECT_FALSE(takes_views(core::ErrorCase::noise, config));
}

}  // namespace
}  // namespace posetriage::experiments::loop
