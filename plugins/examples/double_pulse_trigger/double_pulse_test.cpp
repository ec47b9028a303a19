// The plugin author's test: the SDK fixture loads the .so and drives it with
// host-like buffers, no simulator involved.
#include <gtest/gtest.h>

#include <recoil/testing/plugin_fixture.hpp>

TEST(DoublePulse, BeepsAtFireAndJustBeforeTheExpectedShot) {
  recoil::testing::PluginFixture fx(PLUGIN_FILE, 1);
  fx.set("beep_s", 0.05);
  fx.create();
  fx.reset_all();
  fx.fire_time_s[0] = 1.0;
  fx.expected_shot_time_s[0] = 1.5;
  const double times[] = {0.99, 1.0, 1.04, 1.06, 1.3, 1.46, 1.49, 1.5};
  const double expected[] = {0, 1, 1, 0, 0, 1, 1, 0};
  for (size_t k = 0; k < std::size(times); ++k) {
    fx.time_s[0] = times[k];
    fx.step(0.01);
    EXPECT_EQ(fx.trigger[0], expected[k]) << "t = " << times[k];
  }
}

TEST(DoublePulse, RefusesBeepsLongerThanHalfTheLeadTime) {
  recoil::testing::PluginFixture fx(PLUGIN_FILE, 1);
  fx.set("beep_s", 0.3);
  EXPECT_THROW(fx.create(), std::runtime_error);
}

TEST(DoublePulse, IsBuiltForPluginAbi2) {
  recoil::testing::PluginFixture fx(PLUGIN_FILE, 1);
  EXPECT_EQ(fx.plugin().abi_version, 2u);
  EXPECT_EQ(fx.plugin().struct_size, sizeof(recoil_plugin));
}
