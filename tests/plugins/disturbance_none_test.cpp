// disturbance "none": zero force and torque, whatever the shot schedule says.
#include <gtest/gtest.h>

#include "plugin_paths.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

TEST(NoDisturbance, WritesZeroForceAndTorqueEvenDuringAShot) {
  recoil::testing::PluginFixture fx(recoil::test::plugin_library("disturbance", "none"), 3);
  fx.create();
  fx.reset_all();
  fx.shot_time_s = {0.0, 0.5, 1.0};
  fx.time_s = {0.0, 0.5, 1.0};
  fx.step(0.01);
  for (double f : fx.force_body_n) EXPECT_EQ(f, 0.0);
  for (double t : fx.torque_body_nm) EXPECT_EQ(t, 0.0);
}

}  // namespace
