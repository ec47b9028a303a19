// The test fixture does what the host does: refuses bad libraries and bad
// configuration with messages that say what is wrong. Also checks every
// first-party plugin loads with the kind and name its file name promises.
#include "recoil/testing/plugin_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "plugin_paths.hpp"

namespace {

using recoil::testing::PluginFixture;

std::string error_of(auto&& action) {
  try {
    action();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(PluginFixture, EveryFirstPartyPluginLoadsWithItsKindAndName) {
  struct Expected {
    const char* kind_folder;
    const char* name;
    recoil_plugin_kind kind;
  };
  for (const Expected& e :
       {Expected{"disturbance", "none", RECOIL_KIND_DISTURBANCE},
        Expected{"disturbance", "recoil_impulse", RECOIL_KIND_DISTURBANCE},
        Expected{"trigger", "none", RECOIL_KIND_TRIGGER}, Expected{"trigger", "pulse", RECOIL_KIND_TRIGGER},
        Expected{"trigger", "countdown", RECOIL_KIND_TRIGGER}, Expected{"trigger", "countup", RECOIL_KIND_TRIGGER},
        Expected{"controller", "rate_pid", RECOIL_KIND_CONTROLLER},
        Expected{"policy", "position_hold", RECOIL_KIND_POLICY}}) {
    PluginFixture fx(recoil::test::plugin_library(e.kind_folder, e.name), 3);
    EXPECT_EQ(fx.plugin().kind, e.kind);
    EXPECT_STREQ(fx.plugin().name, e.name);
    for (uint32_t i = 0; i < fx.plugin().config_key_count; ++i) {
      const recoil_config_key& key = fx.plugin().config_keys[i];
      EXPECT_TRUE(key.doc && key.doc[0]) << e.name << "." << key.name << " has no doc line";
      if (key.type != RECOIL_VALUE_STRING) {
        EXPECT_LE(key.min_value, key.default_number) << e.name << "." << key.name;
        EXPECT_GE(key.max_value, key.default_number) << e.name << "." << key.name;
      }
    }
    fx.create();  // the defaults are a valid configuration
    fx.reset_all();
    fx.step(0.01);  // and every output of the kind gets written (the fixture poisons them with NaN)
    for (double v : fx.force_body_n) EXPECT_FALSE(std::isnan(v)) << e.name;
    for (double v : fx.trigger) EXPECT_FALSE(std::isnan(v)) << e.name;
    for (double v : fx.rotor_speed_cmd_rad_s) EXPECT_FALSE(std::isnan(v)) << e.name;
    for (float v : fx.action) EXPECT_FALSE(std::isnan(v)) << e.name;
  }
}

TEST(PluginFixture, MissingLibraryIsReportedWithItsPath) {
  const std::string message = error_of([] { PluginFixture fx(RECOIL_PLUGIN_DIR "/trigger_nonexistent.so", 1); });
  EXPECT_NE(message.find("trigger_nonexistent.so"), std::string::npos) << message;
}

TEST(PluginFixture, UnknownKeyIsRejectedNamingItAndTheDeclaredKeys) {
  PluginFixture fx(recoil::test::plugin_library("trigger", "pulse"), 1);
  fx.set("levle", 1.0);
  const std::string message = error_of([&] { fx.create(); });
  EXPECT_NE(message.find("'levle'"), std::string::npos) << message;
  EXPECT_NE(message.find("level"), std::string::npos) << message;
}

TEST(PluginFixture, MistypedAndOutOfRangeValuesAreRejectedNamingTheKey) {
  PluginFixture text_for_number(recoil::test::plugin_library("trigger", "pulse"), 1);
  text_for_number.set_text("level", "high");
  EXPECT_NE(error_of([&] { text_for_number.create(); }).find("'level'"), std::string::npos);

  PluginFixture number_for_text(recoil::test::plugin_library("disturbance", "recoil_impulse"), 1);
  number_for_text.set("profile", 1.0);
  EXPECT_NE(error_of([&] { number_for_text.create(); }).find("'profile'"), std::string::npos);

  PluginFixture out_of_range(recoil::test::plugin_library("controller", "rate_pid"), 1);
  out_of_range.set("integral_limit_rad", -1.0);
  EXPECT_NE(error_of([&] { out_of_range.create(); }).find("'integral_limit_rad'"), std::string::npos);
}

TEST(PluginFixture, StepBeforeCreateIsAProgrammingError) {
  PluginFixture fx(recoil::test::plugin_library("trigger", "pulse"), 1);
  EXPECT_THROW(fx.step(0.01), std::logic_error);
}

TEST(PluginFixture, ConfigurationCanBeChangedAndTheInstanceRecreated) {
  PluginFixture fx(recoil::test::plugin_library("trigger", "pulse"), 1);
  fx.create();
  fx.time_s[0] = 0.1;
  fx.fire_time_s[0] = 0.0;
  fx.expected_shot_time_s[0] = 0.5;
  fx.step(0.01);
  EXPECT_EQ(fx.trigger[0], 1.0);
  fx.set("level", 0.25);
  fx.create();
  fx.step(0.01);
  EXPECT_EQ(fx.trigger[0], 0.25);
}

TEST(PluginFixture, ErrorsFromStepCarryThePluginMessage) {
  PluginFixture fx(recoil::test::plugin_library("controller", "rate_pid"), 1);
  fx.create();
  fx.reset_all();
  const std::string message = error_of([&] { fx.step(0.0); });
  EXPECT_NE(message.find("rate_pid"), std::string::npos) << message;
  EXPECT_NE(message.find("dt_s"), std::string::npos) << message;
}

}  // namespace
