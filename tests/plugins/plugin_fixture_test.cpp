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

namespace {

std::string fixture_plugin(const std::string& file) { return std::string(RECOIL_TEST_FIXTURE_PLUGIN_DIR) + "/" + file; }

// The probe reports in action[0] what it was handed: 0.5 every shot pointer,
// -0.5 none (tests/fixtures/plugins/policy_fact_probe.cpp).
float probe_reading(PluginFixture& fx) {
  fx.create();
  fx.reset_all();
  fx.step(fx.setup().policy_dt_s);
  return fx.action[0];
}

}  // namespace

TEST(PluginFixture, HandsEachKindOnlyItsOwnFieldsWithNullElsewhereAsTheHostDoes) {
  PluginFixture plain(fixture_plugin("policy_fact_probe.so"), 2);
  EXPECT_EQ(probe_reading(plain), -0.5f);  // a policy without RECOIL_FLAG_PRIVILEGED gets no shot time or fact
  PluginFixture privileged(fixture_plugin("policy_privileged_probe.so"), 2);
  EXPECT_EQ(probe_reading(privileged), 0.5f);
  PluginFixture every(fixture_plugin("policy_fact_probe.so"), 2);
  every.hand_every_field = true;  // the opt-out
  EXPECT_EQ(probe_reading(every), 0.5f);

  PluginFixture trigger(recoil::test::plugin_library("trigger", "pulse"), 1);
  const recoil_batch view = trigger.batch(0, 1, 0.01);
  EXPECT_NE(view.fire_time_s, nullptr);
  EXPECT_NE(view.trigger, nullptr);
  EXPECT_EQ(view.shot_time_s, nullptr);
  EXPECT_EQ(view.action, nullptr);
  EXPECT_EQ(view.force_body_n, nullptr);
  PluginFixture controller(recoil::test::plugin_library("controller", "rate_pid"), 1);
  const recoil_batch c = controller.batch(0, 1, 0.01);
  EXPECT_NE(c.rotor_speed_cmd_rad_s, nullptr);
  EXPECT_EQ(c.fire_time_s, nullptr);
  EXPECT_EQ(c.expected_shot_time_s, nullptr);
  EXPECT_EQ(c.shot_time_s, nullptr);
  EXPECT_EQ(c.shot_impulse_body_n_s, nullptr);
  EXPECT_EQ(c.trigger, nullptr);
  PluginFixture disturbance(recoil::test::plugin_library("disturbance", "none"), 1);
  const recoil_batch d = disturbance.batch(0, 1, 0.01);
  EXPECT_NE(d.shot_time_s, nullptr);
  EXPECT_NE(d.shot_impulse_body_n_s, nullptr);
  EXPECT_EQ(d.fire_time_s, nullptr);
  EXPECT_EQ(d.trigger, nullptr);
  EXPECT_EQ(d.state, nullptr);  // disturbance "none" keeps no state: NULL, as the host passes
}

TEST(PluginFixture, RefusesAnAbi1PluginNamingTheMigrationGuideAsTheHostDoes) {
  const std::string message = error_of([] { PluginFixture fx(fixture_plugin("disturbance_abi_v1.so"), 1); });
  EXPECT_NE(message.find("built for plugin ABI 1"), std::string::npos) << message;
  EXPECT_NE(message.find("docs/plugins.md, section \"Migrating from ABI 1 to ABI 2\""), std::string::npos) << message;
}
