// A plugin's own configuration table, checked by the host through
// resolve_plugin with a PluginRegistry: unknown key, wrong type, out of range,
// each "file:line: slot.config.key: ...", and the defaults filled in.
// Fixture plugin disturbance "configurable": gain_n NUMBER 1.5 in [0, 10],
// repeats INTEGER 3 in [1, 5], enabled BOOLEAN true, mode STRING "calm".
#include <gtest/gtest.h>

#include "recoil/core/vec_env.hpp"
#include "recoil/pipeline/rollout.hpp"
#include "test_support.hpp"

namespace {

using recoil::Diagnostics;

std::vector<std::string> config_errors(const std::string& config_lines, std::vector<std::string> overrides = {}) {
  const recoil::Scenario s = recoil::parse_scenario(
      "[disturbance]\nplugin = \"configurable\"\n[disturbance.config]\n" + config_lines, "p.toml", overrides);
  auto registry = recoil::test::registry();
  Diagnostics d;
  const recoil::ResolvedPlugin r = recoil::resolve_plugin(s, registry, RECOIL_KIND_DISTURBANCE, d);
  EXPECT_NE(r.library, nullptr);
  return d.messages();
}

TEST(PluginConfig, ValidConfigurationResolvesWithDefaults) {
  const recoil::Scenario s = recoil::parse_scenario(
      "[disturbance]\nplugin = \"configurable\"\n[disturbance.config]\nrepeats = 5\nmode = \"storm\"\n", "p.toml");
  auto registry = recoil::test::registry();
  Diagnostics d;
  const recoil::ResolvedPlugin r = recoil::resolve_plugin(s, registry, RECOIL_KIND_DISTURBANCE, d);
  ASSERT_TRUE(d.empty()) << recoil::test::joined(d.messages());
  ASSERT_EQ(r.config.numbers.size(), 4u);
  EXPECT_DOUBLE_EQ(r.config.numbers[0], 1.5);  // gain_n default
  EXPECT_DOUBLE_EQ(r.config.numbers[1], 5.0);  // repeats given
  EXPECT_DOUBLE_EQ(r.config.numbers[2], 1.0);  // enabled default true
  EXPECT_EQ(r.config.texts[3], "storm");
  EXPECT_DOUBLE_EQ(r.config.resolved["gain_n"].value_or(0.0), 1.5);
  EXPECT_EQ(r.config.resolved["repeats"].value_or(int64_t{0}), 5);
  EXPECT_EQ(r.config.resolved["enabled"].value_or(false), true);
  EXPECT_EQ(r.config.resolved["mode"].value_or(std::string()), "storm");
  const recoil_config view = r.config.view();
  EXPECT_EQ(view.count, 4u);
  EXPECT_EQ(view.texts[0], nullptr);
  EXPECT_STREQ(view.texts[3], "storm");
}

TEST(PluginConfig, UnknownKeyNamesFileLineSlotAndSuggests) {
  EXPECT_SOME_MESSAGE(config_errors("gian_n = 2.0\n"), "p.toml:4: disturbance.config.gian_n: unknown key",
                      "did you mean 'gain_n'");
}

TEST(PluginConfig, WrongTypeNamesFileLineAndKey) {
  EXPECT_SOME_MESSAGE(config_errors("gain_n = \"big\"\n"), "p.toml:4: disturbance.config.gain_n:",
                      "expected a number, got a string");
  EXPECT_SOME_MESSAGE(config_errors("repeats = 2.5\n"), "p.toml:4: disturbance.config.repeats:",
                      "expected an integer");
  EXPECT_SOME_MESSAGE(config_errors("enabled = 1\n"), "p.toml:4: disturbance.config.enabled:",
                      "expected true or false");
  EXPECT_SOME_MESSAGE(config_errors("mode = 3\n"), "p.toml:4: disturbance.config.mode:", "expected a string");
}

TEST(PluginConfig, OutOfRangeNamesFileLineKeyAndRange) {
  EXPECT_SOME_MESSAGE(config_errors("gain_n = 11.0\n"), "p.toml:4: disturbance.config.gain_n:",
                      "must be in [0, 10]", "got 11");
  EXPECT_SOME_MESSAGE(config_errors("repeats = 0\n"), "p.toml:4: disturbance.config.repeats:", "must be in [1, 5]");
  EXPECT_SOME_MESSAGE(config_errors("gain_n = -inf\n"), "p.toml:4: disturbance.config.gain_n:");
}

TEST(PluginConfig, SetOverridesOfPluginKeysAreCheckedToo) {
  EXPECT_SOME_MESSAGE(config_errors("", {"disturbance.config.gain_n=42"}), "--set: disturbance.config.gain_n:",
                      "must be in [0, 10]");
  EXPECT_SOME_MESSAGE(config_errors("", {"disturbance.config.gainn=1"}), "--set: disturbance.config.gainn: unknown key",
                      "did you mean 'gain_n'");
}

TEST(PluginConfig, MissingPluginNamesTheSlotAndTheSearchPath) {
  const recoil::Scenario s = recoil::parse_scenario("[policy]\nplugin = \"nope\"\n", "p.toml");
  auto registry = recoil::test::registry();
  Diagnostics d;
  recoil::resolve_plugin(s, registry, RECOIL_KIND_POLICY, d);
  EXPECT_SOME_MESSAGE(d.messages(), "p.toml:2: policy.plugin:", "no policy plugin named 'nope'", "policy_nope.so",
                      recoil::test::fixture_plugin_dir());
}

TEST(PluginConfig, RelativePluginPathIsResolvedFromTheScenarioFolder) {
  // A scenario in the fixture plugin folder naming "./disturbance_configurable.so".
  const std::string file = recoil::test::fixture_plugin_dir() + "/s.toml";
  const recoil::Scenario s =
      recoil::parse_scenario("[disturbance]\nplugin = \"./disturbance_configurable.so\"\n", file);
  recoil::PluginRegistry registry(std::vector<std::string>{});
  Diagnostics d;
  const recoil::ResolvedPlugin r = recoil::resolve_plugin(s, registry, RECOIL_KIND_DISTURBANCE, d);
  ASSERT_TRUE(d.empty()) << recoil::test::joined(d.messages());
  EXPECT_STREQ(r.library->descriptor().name, "configurable");
}

TEST(PluginConfig, ResolvedScenarioOfAnEnvironmentHoldsEveryPluginDefault) {
  const recoil::Scenario s = recoil::parse_scenario(
      "[scenario]\nenvs = 1\nthreads = 1\n[disturbance]\nplugin = \"configurable\"\n[disturbance.config]\ngain_n = 2.0\n"
      "[trigger]\nplugin = \"pulse\"\n[controller]\nplugin = \"hover_hold\"\n[policy]\nplugin = \"zero\"\n",
      "p.toml");
  auto registry = recoil::test::registry();
  recoil::VecEnv env(s, registry);
  const toml::table r = recoil::resolved_scenario(env);
  EXPECT_DOUBLE_EQ(r["disturbance"]["config"]["gain_n"].value_or(0.0), 2.0);
  EXPECT_EQ(r["disturbance"]["config"]["repeats"].value_or(int64_t{0}), 3);
  EXPECT_EQ(r["disturbance"]["config"]["mode"].value_or(std::string()), "calm");
  EXPECT_DOUBLE_EQ(r["trigger"]["config"]["level"].value_or(0.0), 1.0);  // pulse's default
  EXPECT_EQ(r["controller"]["config"]["hold_yaw"].value_or(true), false);
  EXPECT_DOUBLE_EQ(r["airframe"]["mass_kg"].value_or(0.0), 3.1);
}

}  // namespace
