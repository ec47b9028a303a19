// Every message names where its value came from: the scenario file's line
// (also after the scenario was copied, which drops toml++'s lines), the
// [[disturbance]] entry by index, or the option that gave it. Integers are
// range-checked whatever their size, a [[disturbance]] entry must name its
// plugin, and swapping a slot's plugin drops the file's config of the old one.
// Fixture plugin disturbance "configurable": gain_n NUMBER 1.5 in [0, 10],
// repeats INTEGER 3 in [1, 5], enabled BOOLEAN true, mode STRING "calm".
#include <gtest/gtest.h>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::Diagnostics;
using recoil::parse_scenario;
using recoil::test::parse_errors;

// The plugin errors of every disturbance entry, as VecEnv and validate see them.
std::vector<std::string> disturbance_errors(const recoil::Scenario& s) {
  auto registry = recoil::test::registry();
  Diagnostics d;
  for (const auto& choice : s.disturbances) recoil::resolve_plugin(s, registry, choice, RECOIL_KIND_DISTURBANCE, d);
  return d.messages();
}

TEST(IntegerRanges, AnIntegerBeyondWhatADoubleHoldsIsCheckedLikeAnyOther) {
  // 2^63 - 1 is no double: toml++ would not give it as one, and it passed unchecked.
  EXPECT_SOME_MESSAGE(parse_errors("[action]\nlatency_steps = [0, 9223372036854775807]\n"),
                      "t.toml:2: action.latency_steps: must be in [0, 1000], got 9.22337e+18");
  EXPECT_SOME_MESSAGE(parse_errors("", "t.toml", {"action.latency_steps=[0, 9223372036854775807]"}),
                      "--set: action.latency_steps: must be in [0, 1000]");
  EXPECT_SOME_MESSAGE(parse_errors("[action]\nlatency_steps = [0, 1e9]\n"), "must be in [0, 1000], got 1e+09");
  EXPECT_SOME_MESSAGE(parse_errors("[scenario]\nenvs = 9223372036854775807\n"),
                      "t.toml:2: scenario.envs: must be in [1, 1048576], got 9223372036854775807");
  EXPECT_SOME_MESSAGE(parse_errors("[timing]\nepisode_steps = -9223372036854775808\n"),
                      "t.toml:2: timing.episode_steps: must be in [1, 10000000], got -9223372036854775808");
  EXPECT_SOME_MESSAGE(parse_errors("[initial]\nposition_m = [0, 0, -9223372036854775807]\n"),
                      "t.toml:2: initial.position_m: must be >= 0, got -9.22337e+18");
  // In range, the same integers still read.
  EXPECT_EQ(parse_scenario("[action]\nlatency_steps = [0, 3]\n", "t.toml").action.latency_max_steps, 3u);
}

TEST(IntegerRanges, APluginsIntegerKeyIsCheckedWhateverItsSize) {
  const recoil::Scenario s = parse_scenario(
      "[disturbance]\nplugin = \"configurable\"\n[disturbance.config]\nrepeats = 9223372036854775807\n", "p.toml");
  EXPECT_SOME_MESSAGE(disturbance_errors(s), "p.toml:4: disturbance.config.repeats: must be in [1, 5], got 9223372036854775807");
}

TEST(DisturbanceEntries, AnEntryWithoutPluginIsRefusedAtItsLine) {
  EXPECT_SOME_MESSAGE(parse_errors("[[disturbance]]\nplugin = \"none\"\n[[disturbance]]\n[disturbance.config]\nfx = 1\n"),
                      "t.toml:3: disturbance.1: a [[disturbance]] entry names its plugin");
  // A single [disturbance] table keeps its documented default.
  EXPECT_EQ(parse_scenario("[disturbance]\n", "t.toml").disturbances.at(0).name_or_path, "recoil_impulse");
}

TEST(ValueOrigins, AFileConfigErrorKeepsItsLineWhenTheScenarioIsCopied) {
  const recoil::Scenario read = parse_scenario(
      "[scenario]\nname = \"x\"\n[disturbance]\nplugin = \"configurable\"\n[disturbance.config]\ngian_n = 2\n", "p.toml");
  const recoil::Scenario copy = read;  // as VecEnv and the commands do: toml++ copies drop lines
  EXPECT_SOME_MESSAGE(disturbance_errors(copy), "p.toml:6: disturbance.config.gian_n: unknown key");
  for (const auto& m : disturbance_errors(copy)) EXPECT_EQ(m.find("--set"), std::string::npos) << m;
}

TEST(ValueOrigins, StackedEntriesAreNamedByIndexFromTheFileAndFromSet) {
  const std::string two =
      "[[disturbance]]\nplugin = \"configurable\"\n[disturbance.config]\nfyy = 1\n"
      "[[disturbance]]\nplugin = \"configurable\"\n[disturbance.config]\nfyy = 2\n";
  const auto errors = disturbance_errors(parse_scenario(two, "p.toml"));
  EXPECT_SOME_MESSAGE(errors, "p.toml:4: disturbance.0.config.fyy: unknown key");
  EXPECT_SOME_MESSAGE(errors, "p.toml:8: disturbance.1.config.fyy: unknown key");
  // A single [disturbance] table named by index becomes entry 0.
  const recoil::Scenario one = parse_scenario("[disturbance]\nplugin = \"configurable\"\n", "p.toml",
                                              {"disturbance.0.config.gain_n=1e5"});
  EXPECT_SOME_MESSAGE(disturbance_errors(one), "--set: disturbance.0.config.gain_n: must be in [0, 10], got 100000");
  const recoil::Scenario plain = parse_scenario("[disturbance]\nplugin = \"configurable\"\n", "p.toml",
                                                {"disturbance.config.gain_n=1e5"});
  EXPECT_SOME_MESSAGE(disturbance_errors(plain), "--set: disturbance.config.gain_n: must be in [0, 10]");
}

TEST(ValueOrigins, AStackedEntryWhosePluginRefusesItsSettingsIsNamed) {
  const recoil::Scenario s = parse_scenario(
      "[[disturbance]]\nplugin = \"none\"\n[[disturbance]]\nplugin = \"recoil_impulse\"\n[disturbance.config]\n"
      "peak_force_min_n = -900.0\npeak_force_max_n = -1100.0\n",
      "p.toml");
  auto registry = recoil::test::registry();
  EXPECT_CONTAINS(recoil::test::plugin_error([&] { recoil::VecEnv env(s, registry); }),
                  "disturbance.1: disturbance plugin 'recoil_impulse'");
}

TEST(PluginSwap, SettingAnotherPluginDropsTheFilesConfigOfTheOldOne) {
  const std::string file = "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\nduration_s = 0.02\n";
  const recoil::Scenario none = parse_scenario(file, "p.toml", {"disturbance.plugin=none"});
  EXPECT_EQ(none.disturbances.at(0).name_or_path, "none");
  EXPECT_TRUE(none.disturbances.at(0).config.empty());
  EXPECT_TRUE(disturbance_errors(none).empty()) << recoil::test::joined(disturbance_errors(none));
  // The new plugin's keys given on the command line stay, in either order.
  for (const auto& overrides : {std::vector<std::string>{"disturbance.plugin=configurable", "disturbance.config.gain_n=2"},
                                std::vector<std::string>{"disturbance.config.gain_n=2", "disturbance.plugin=configurable"}}) {
    const recoil::Scenario swapped = parse_scenario(file, "p.toml", overrides);
    EXPECT_EQ(swapped.disturbances.at(0).config.size(), 1u);
    EXPECT_DOUBLE_EQ(swapped.disturbances.at(0).config["gain_n"].value_or(0.0), 2.0);
    EXPECT_TRUE(disturbance_errors(swapped).empty()) << recoil::test::joined(disturbance_errors(swapped));
  }
  // The same plugin again keeps the file's config; so does naming the default the file left out.
  EXPECT_EQ(parse_scenario(file, "p.toml", {"disturbance.plugin=recoil_impulse"}).disturbances.at(0).config.size(), 1u);
  EXPECT_EQ(parse_scenario("[disturbance.config]\nduration_s = 0.02\n", "p.toml", {"disturbance.plugin=recoil_impulse"})
                .disturbances.at(0).config.size(), 1u);
  // An entry of a list, and another slot.
  const recoil::Scenario entry = parse_scenario(
      "[[disturbance]]\nplugin = \"none\"\n[[disturbance]]\nplugin = \"recoil_impulse\"\n[disturbance.config]\nduration_s = 0.02\n",
      "p.toml", {"disturbance.1.plugin=none"});
  EXPECT_TRUE(entry.disturbances.at(1).config.empty());
  const recoil::Scenario trigger = parse_scenario("[trigger]\nplugin = \"pulse\"\n[trigger.config]\nlevel = 0.5\n", "p.toml",
                                                  {"trigger.plugin=none"});
  EXPECT_TRUE(trigger.trigger.config.empty());
}

TEST(ValueOrigins, AValueAnotherOptionGaveIsNamedByThatOption) {
  toml::table document = toml::parse(std::string_view("[disturbance]\nplugin = \"configurable\"\n"), std::string_view("p.toml"));
  Diagnostics d;
  recoil::set_document_key(document, "disturbance.config.gian_n", toml::value<double>(1.0), d, "--policy-set hold");
  ASSERT_TRUE(d.empty());
  const recoil::Scenario s = recoil::read_scenario_document(std::move(document), "p.toml");
  EXPECT_SOME_MESSAGE(disturbance_errors(s), "--policy-set hold: disturbance.config.gian_n: unknown key");
  EXPECT_SOME_MESSAGE(parse_errors("", "t.toml", {"observation.history_stepz=1"}),
                      "--set: observation.history_stepz: unknown key");
}

}  // namespace
