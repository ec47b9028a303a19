// Trigger plugins: each shape's value at chosen times before, at, inside and
// after the warning window [fire, expected shot).
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "plugin_paths.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::testing::PluginFixture;

constexpr double kFire_s = 2.0;
constexpr double kLead_s = 0.5;
constexpr double kExpectedShot_s = kFire_s + kLead_s;

struct Sample {
  double time_s;
  double expected;  // o_t as a multiple of level
};

// Evaluates the trigger at each sample time (one environment per sample,
// all in one batch) and checks o_t = level * expected.
void expect_trigger_values(const std::string& name, double level, const std::vector<Sample>& samples) {
  PluginFixture fx(recoil::test::plugin_library("trigger", name), static_cast<uint32_t>(samples.size()));
  if (name != "none") fx.set("level", level);
  fx.create();
  fx.reset_all();
  for (size_t env = 0; env < samples.size(); ++env) {
    fx.time_s[env] = samples[env].time_s;
    fx.fire_time_s[env] = kFire_s;
    fx.expected_shot_time_s[env] = kExpectedShot_s;
  }
  fx.step(fx.setup().policy_dt_s);
  for (size_t env = 0; env < samples.size(); ++env)
    EXPECT_NEAR(fx.trigger[env], level * samples[env].expected, 1e-12)
        << name << " at time_s = " << samples[env].time_s;
}

TEST(PulseTrigger, IsLevelInsideTheWindowAndZeroOutside) {
  expect_trigger_values("pulse", 0.7,
                        {{0.0, 0.0},
                         {kFire_s - 0.01, 0.0},
                         {kFire_s, 1.0},
                         {kFire_s + 0.25, 1.0},
                         {kExpectedShot_s - 1e-9, 1.0},
                         {kExpectedShot_s, 0.0},
                         {kExpectedShot_s + 0.01, 0.0},
                         {10.0, 0.0}});
}

TEST(CountdownTrigger, FallsLinearlyFromLevelAtFireToZeroAtTheExpectedShot) {
  expect_trigger_values("countdown", 1.0,
                        {{kFire_s - 0.01, 0.0},
                         {kFire_s, 1.0},
                         {kFire_s + 0.1, 0.8},
                         {kFire_s + 0.25, 0.5},
                         {kFire_s + 0.4, 0.2},
                         {kExpectedShot_s - 0.01, 0.02},
                         {kExpectedShot_s, 0.0},
                         {kExpectedShot_s + 0.3, 0.0}});
}

TEST(CountupTrigger, RisesLinearlyFromZeroAtFireTowardsLevel) {
  expect_trigger_values("countup", 2.0,
                        {{kFire_s - 0.01, 0.0},
                         {kFire_s, 0.0},
                         {kFire_s + 0.1, 0.2},
                         {kFire_s + 0.25, 0.5},
                         {kExpectedShot_s - 0.01, 0.98},
                         {kExpectedShot_s, 0.0},
                         {kExpectedShot_s + 0.3, 0.0}});
}

TEST(NoTrigger, IsAlwaysZero) {
  expect_trigger_values("none", 1.0, {{0.0, 0.0}, {kFire_s, 0.0}, {kFire_s + 0.25, 0.0}, {kExpectedShot_s, 0.0}});
}

TEST(Triggers, StayOffWhenFireIsNeverPressed) {
  for (const char* name : {"pulse", "countdown", "countup", "none"}) {
    PluginFixture fx(recoil::test::plugin_library("trigger", name), 3);
    fx.create();
    fx.reset_all();  // fixture default: fire and expected shot at +inf
    fx.time_s = {0.0, 1.0, 1e6};
    fx.step(0.01);
    for (double value : fx.trigger) EXPECT_EQ(value, 0.0) << name;
  }
}

TEST(Triggers, LevelOutsideItsRangeFailsCreateNamingTheKey) {
  PluginFixture fx(recoil::test::plugin_library("trigger", "pulse"), 1);
  fx.set("level", -1.0);
  EXPECT_THROW(
      {
        try {
          fx.create();
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("'level'"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
