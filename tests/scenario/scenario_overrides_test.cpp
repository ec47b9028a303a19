// --set key=value overrides and the resolved table.
#include <gtest/gtest.h>

#include "recoil/core/scenario.hpp"
#include "test_support.hpp"

namespace {

using recoil::parse_scenario;
using recoil::test::parse_errors;

const char* kFile = "[airframe]\nmass_kg = 3.1\n[scenario]\nname = \"file\"\n";

TEST(ScenarioOverrides, SetReplacesAFileValueParsedAsToml) {
  const recoil::Scenario s = parse_scenario(kFile, "t.toml", {"airframe.mass_kg=2.5", "timing.episode_steps=20"});
  EXPECT_DOUBLE_EQ(s.airframe.mass_kg, 2.5);
  EXPECT_EQ(s.timing.episode_steps, 20u);
  EXPECT_DOUBLE_EQ(s.resolved["airframe"]["mass_kg"].value_or(0.0), 2.5);
}

TEST(ScenarioOverrides, SetTakesArraysBooleansAndQuotedStrings) {
  const recoil::Scenario s = parse_scenario(
      kFile, "t.toml", {"airframe.inertia_kg_m2=[0.05, 0.05, 0.08]", "shot.enabled=false", "scenario.name=\"quoted\""});
  EXPECT_DOUBLE_EQ(s.airframe.inertia_kg_m2[2], 0.08);
  EXPECT_FALSE(s.shot.enabled);
  EXPECT_EQ(s.name, "quoted");
}

TEST(ScenarioOverrides, BareWordIsTakenAsAString) {
  const recoil::Scenario s = parse_scenario(kFile, "t.toml", {"scenario.name=hello", "trigger.plugin=countdown"});
  EXPECT_EQ(s.name, "hello");
  EXPECT_EQ(s.trigger.name_or_path, "countdown");
}

TEST(ScenarioOverrides, BareWordsThatAreTomlValuesAreNotStrings) {
  // nan, inf, true, 12 are TOML values: a plugin with such a name needs quotes.
  EXPECT_SOME_MESSAGE(parse_errors("", "t.toml", {"policy.plugin=nan"}), "--set: policy.plugin:",
                      "expected a string, got a number");
  EXPECT_EQ(parse_scenario("", "t.toml", {"policy.plugin=\"nan\""}).policy.name_or_path, "nan");
}

TEST(ScenarioOverrides, SetCreatesMissingTables) {
  const recoil::Scenario s =
      parse_scenario("", "t.toml", {"timing.physics_substeps=4", "disturbance.config.duration_s=0.02"});
  EXPECT_EQ(s.timing.physics_substeps, 4u);
  EXPECT_DOUBLE_EQ(s.disturbances.at(0).config["duration_s"].value_or(0.0), 0.02);
}

TEST(ScenarioOverrides, BadSetValueIsReportedAtLocationDashDashSet) {
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe.mass_kg=-1"}), "--set: airframe.mass_kg:",
                      "must be > 0");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe.mass_kg=heavy"}), "--set: airframe.mass_kg:",
                      "expected a number, got a string");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe.mas_kg=3"}), "--set: airframe.mas_kg: unknown key",
                      "did you mean 'mass_kg'");
}

TEST(ScenarioOverrides, MalformedAssignmentsAreRefused) {
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe.mass_kg"}), "--set", "expected key=value");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"=3"}), "--set", "expected key=value");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe..mass_kg=3"}), "--set", "empty key");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe.mass_kg.x=3"}), "--set", "'mass_kg' is not a table");
}

TEST(ScenarioOverrides, SetSetsOneKeyNotAWholeTable) {
  // scenario={envs=2} would replace the whole [scenario] table (name, seed, ... back to defaults).
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"scenario={envs=2}"}), "--set scenario: the value is a table",
                      "scenario.<key>=value");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"scenario=2"}), "--set scenario: 'scenario' is a table");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"disturbance.config={duration_s=0.02}"}),
                      "--set disturbance.config: the value is a table");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"airframe.inertia_kg_m2=[{a=1}]"}), "the value is a table");
  // One scalar or array key is fine.
  EXPECT_EQ(parse_scenario(kFile, "t.toml", {"scenario.envs=2"}).name, "file");
}

TEST(ScenarioOverrides, AValueWithALineBreakIsRefusedNotHalfApplied) {
  // "2\nscenario.seed=5" would set envs = 2 and hide the second line in the document.
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"scenario.envs=2\nscenario.seed=5"}),
                      "--set scenario.envs: the value has a line break");
  EXPECT_SOME_MESSAGE(parse_errors(kFile, "t.toml", {"scenario.name=a\rb"}), "line break");
}

TEST(ScenarioOverrides, ErrorsInTheFileKeepTheirFileLineWhenAnotherKeyIsSet) {
  const auto m = parse_errors("[airframe]\nmass_kg = 3.1\narm_length_m = -1\n", "t.toml", {"airframe.mass_kg=2"});
  EXPECT_SOME_MESSAGE(m, "t.toml:3: airframe.arm_length_m:");
}

TEST(ScenarioOverrides, ResolvedTableContainsEveryDefault) {
  const recoil::Scenario s = parse_scenario("[airframe]\nmass_kg = 2.0\n", "t.toml");
  const toml::table& r = s.resolved;
  EXPECT_DOUBLE_EQ(r["airframe"]["mass_kg"].value_or(0.0), 2.0);  // given
  EXPECT_DOUBLE_EQ(r["airframe"]["thrust_coefficient"].value_or(0.0), 2.5e-5);  // defaults
  EXPECT_DOUBLE_EQ(r["airframe"]["max_rotor_speed_rad_s"].value_or(0.0), 800.0);
  EXPECT_DOUBLE_EQ(r["airframe"]["gravity_m_s2"].value_or(0.0), 9.81);
  EXPECT_TRUE(r["airframe"]["inertia_kg_m2"].is_array());
  EXPECT_DOUBLE_EQ(r["timing"]["policy_dt_s"].value_or(0.0), 0.01);
  EXPECT_EQ(r["timing"]["episode_steps"].value_or(int64_t{0}), 1000);
  EXPECT_DOUBLE_EQ(r["shot"]["lead_time_s"].value_or(0.0), 0.5);
  EXPECT_DOUBLE_EQ(r["reward"]["max_error_m"].value_or(0.0), 3.0);
  EXPECT_EQ(r["scenario"]["seed"].value_or(int64_t{0}), 1);
  EXPECT_EQ(r["disturbance"]["plugin"].value_or(std::string()), "recoil_impulse");
  EXPECT_EQ(r["policy"]["plugin"].value_or(std::string()), "position_hold");
  // It reads back as a scenario with the same values.
  std::ostringstream text;
  text << r;
  const recoil::Scenario again = parse_scenario(text.str(), "resolved.toml");
  EXPECT_DOUBLE_EQ(again.airframe.mass_kg, 2.0);
  EXPECT_EQ(again.timing.episode_steps, 1000u);
}

}  // namespace
