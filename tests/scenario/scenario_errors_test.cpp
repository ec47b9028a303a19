// parse_scenario / load_scenario: every bad input gives a one-line message
// "file:line: key: what is wrong", checked by substring.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>

#include "recoil/core/scenario.hpp"
#include "test_support.hpp"

namespace {

using recoil::test::parse_errors;

TEST(ScenarioErrors, EmptyDocumentGivesTheDefaults) {
  const recoil::Scenario s = recoil::parse_scenario("", "empty.toml");
  EXPECT_DOUBLE_EQ(s.airframe.mass_kg, 3.1);
  EXPECT_DOUBLE_EQ(s.timing.policy_dt_s, 0.01);
  EXPECT_EQ(s.timing.episode_steps, 1000u);
  EXPECT_EQ(s.disturbances.at(0).name_or_path, "recoil_impulse");
  EXPECT_EQ(s.trigger.name_or_path, "pulse");
  EXPECT_EQ(s.controller.name_or_path, "rate_pid");
  EXPECT_EQ(s.policy.name_or_path, "position_hold");
  EXPECT_EQ(s.observation_size(), 19u);
}

TEST(ScenarioErrors, AFileThatIsNotARegularNonEmptyScenarioIsRefused) {
  recoil::test::ScratchDir dir("files");
  auto load_error = [](const std::string& path) {
    const auto m = recoil::test::scenario_errors([&] { recoil::load_scenario(path); });
    return m.empty() ? std::string() : m[0];
  };
  EXPECT_EQ(load_error(dir.str()), dir.str() + ": is a folder, not a scenario file");
  EXPECT_EQ(load_error("/dev/null"), "/dev/null: is a device, pipe or socket, not a scenario file (a regular file)");
  // /dev/zero never ends: it must be refused before reading, not read until memory runs out.
  EXPECT_EQ(load_error("/dev/zero"), "/dev/zero: is a device, pipe or socket, not a scenario file (a regular file)");
  // A pipe with no writer would block the open for ever: refused without opening it.
  ASSERT_EQ(::mkfifo((dir / "pipe.toml").c_str(), 0600), 0);
  EXPECT_EQ(load_error(dir / "pipe.toml"), dir / "pipe.toml" + ": is a device, pipe or socket, not a scenario file (a regular file)");
  recoil::test::write_file(dir / "empty.toml", "");
  EXPECT_EQ(load_error(dir / "empty.toml"), dir / "empty.toml" + ": empty scenario file");
  recoil::test::write_file(dir / "blank.toml", "\n  \n");
  EXPECT_EQ(load_error(dir / "blank.toml"), dir / "blank.toml" + ": empty scenario file");
  recoil::test::write_file(dir / "huge.toml", "# " + std::string(2 << 20, 'x') + "\n");
  EXPECT_SOME_MESSAGE(std::vector<std::string>{load_error(dir / "huge.toml")}, "too large for a scenario file",
                      "at most 1048576");
  EXPECT_EQ(load_error(dir / "absent.toml"), dir / "absent.toml" + ": cannot open scenario file: no such file");
  // A comment-only file is a scenario of defaults on purpose: it is not empty.
  recoil::test::write_file(dir / "comment.toml", "# the defaults\n");
  EXPECT_EQ(recoil::load_scenario(dir / "comment.toml").timing.episode_steps, 1000u);
}

TEST(ScenarioErrors, AScenarioNameIsOneLineOfAtMost256Bytes) {
  // 200 000 characters were accepted and echoed in full in every title.
  const std::vector<std::string> long_name = parse_errors("[scenario]\nname = \"" + std::string(200000, 'x') + "\"\n");
  ASSERT_EQ(long_name.size(), 1u);
  EXPECT_EQ(long_name[0], "t.toml:2: scenario.name: 200000 bytes long; at most 256");
  EXPECT_EQ(recoil::parse_scenario("[scenario]\nname = \"" + std::string(256, 'x') + "\"\n", "t.toml").name.size(), 256u);
  EXPECT_EQ(parse_errors("[scenario]\nname = \"" + std::string(257, 'x') + "\"\n").at(0),
            "t.toml:2: scenario.name: 257 bytes long; at most 256");
  EXPECT_EQ(parse_errors("[scenario]\nname = \"two\\nlines\"\n").at(0),
            "t.toml:2: scenario.name: holds a control character (code 10); a name is one line of text");
  // UTF-8 is text: "Rückstoß" (10 bytes) is fine.
  EXPECT_EQ(recoil::parse_scenario("[scenario]\nname = \"Rückstoß\"\n", "t.toml").name, "Rückstoß");
}

TEST(ScenarioErrors, AShotWindowPastTheEpisodeEndIsAWarning) {
  // 2 s episodes; fire in [3, 4] s: no episode ever has a shot.
  const recoil::Scenario none = recoil::parse_scenario(
      "[timing]\nepisode_steps = 200\n[shot]\nfire_time_min_s = 3.0\nfire_time_max_s = 4.0\n", "t.toml");
  ASSERT_EQ(none.warnings.size(), 1u);
  EXPECT_SOME_MESSAGE(none.warnings, "t.toml:4: shot.fire_time_min_s: the earliest shot lands at 3.45 s",
                      "after the episode ends at 2 s", "no episode has a shot");
  // Fire in [1, 1.8] s: the late ones land after 2 s.
  const recoil::Scenario some = recoil::parse_scenario(
      "[timing]\nepisode_steps = 200\n[shot]\nfire_time_min_s = 1.0\nfire_time_max_s = 1.8\n", "t.toml");
  EXPECT_SOME_MESSAGE(some.warnings, "t.toml:5: shot.fire_time_max_s: shots can land up to 2.35 s", "some episodes have no shot");
  // No shot wanted, or every shot inside the episode: no warning.
  EXPECT_TRUE(recoil::parse_scenario("[timing]\nepisode_steps = 200\n[shot]\nenabled = false\n", "t.toml").warnings.empty());
  EXPECT_TRUE(recoil::parse_scenario("", "t.toml").warnings.empty());
}

TEST(ScenarioErrors, APluginSearchPathFolderThatDoesNotExistIsAnError) {
  const auto m = parse_errors("[plugins]\nsearch_path = [\"no_such_folder\"]\n", "/tmp/t.toml");
  EXPECT_SOME_MESSAGE(m, "/tmp/t.toml:2: plugins.search_path: no folder /tmp/no_such_folder");
  EXPECT_TRUE(recoil::parse_scenario("[plugins]\nsearch_path = [\"/tmp\"]\n", "t.toml").plugin_search_path.size() == 1);
}

TEST(ScenarioErrors, MalformedTomlNamesFileLineAndSaysMalformedToml) {
  const auto m = parse_errors("[scenario]\nname = \"x\"\nseed = = 3\n", "bad.toml");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_SOME_MESSAGE(m, "bad.toml:3:", "malformed TOML");
}

TEST(ScenarioErrors, UnclosedTableHeaderIsMalformedToml) {
  const auto m = parse_errors("[airframe\nmass_kg = 3\n", "bad.toml");
  EXPECT_SOME_MESSAGE(m, "bad.toml:1:", "malformed TOML");
}

TEST(ScenarioErrors, UnknownKeySuggestsTheClosestKnownKey) {
  const auto m = parse_errors("[airframe]\nmas_kg = 3.1\n");
  EXPECT_SOME_MESSAGE(m, "t.toml:2: airframe.mas_kg: unknown key", "did you mean 'mass_kg'");
}

TEST(ScenarioErrors, UnknownKeyFarFromAnyKnownKeyHasNoSuggestion) {
  const auto m = parse_errors("[timing]\nzzzzzzzzzz = 1\n");
  EXPECT_SOME_MESSAGE(m, "t.toml:2: timing.zzzzzzzzzz: unknown key");
  EXPECT_FALSE(recoil::test::any_contains(m, {"did you mean"})) << recoil::test::joined(m);
}

TEST(ScenarioErrors, UnknownSectionIsAnError) {
  const auto m = parse_errors("[airfame]\nmass_kg = 3.1\n");
  EXPECT_SOME_MESSAGE(m, "t.toml:1: airfame: unknown key", "did you mean 'airframe'");
}

TEST(ScenarioErrors, WrongTypeNamesTheExpectedAndTheGivenType) {
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmass_kg = \"heavy\"\n"), "t.toml:2: airframe.mass_kg:",
                      "expected a number, got a string");
  EXPECT_SOME_MESSAGE(parse_errors("[scenario]\nenvs = 2.5\n"), "t.toml:2: scenario.envs:",
                      "expected an integer, got a number");
  EXPECT_SOME_MESSAGE(parse_errors("[shot]\nenabled = 1\n"), "t.toml:2: shot.enabled:", "expected true or false");
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\ninertia_kg_m2 = [1, 2]\n"), "t.toml:2: airframe.inertia_kg_m2:",
                      "expected an array of 3 numbers");
  EXPECT_SOME_MESSAGE(parse_errors("airframe = 3\n"), "t.toml:1: airframe:", "expected a table");
}

TEST(ScenarioErrors, NegativeMassIsOutOfRange) {
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmass_kg = -3.1\n"), "t.toml:2: airframe.mass_kg:", "must be > 0",
                      "got -3.1");
}

TEST(ScenarioErrors, NonPositivePolicyDtIsOutOfRange) {
  for (const char* value : {"0.0", "-0.01", "0"}) {
    const auto m = parse_errors(std::string("[timing]\npolicy_dt_s = ") + value + "\n");
    EXPECT_SOME_MESSAGE(m, "t.toml:2: timing.policy_dt_s:", "got");
  }
}

TEST(ScenarioErrors, RangeWithExclusiveMinimumSaysSoInTheMessage) {
  // policy_dt_s = 0 is refused, so the message must not claim [0, 1] is allowed.
  const auto m = parse_errors("[timing]\npolicy_dt_s = 0.0\n");
  EXPECT_FALSE(recoil::test::any_contains(m, {"[0, 1]"})) << recoil::test::joined(m);
  EXPECT_SOME_MESSAGE(m, "(0, 1]");
}

TEST(ScenarioErrors, MoreRotorSpeedThanPhysicalIsOutOfRange) {
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmax_rotor_speed_rad_s = 1e5\n"),
                      "t.toml:2: airframe.max_rotor_speed_rad_s:", "got 100000");
}

TEST(ScenarioErrors, NonFiniteValuesAreOutOfRange) {
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmass_kg = nan\n"), "t.toml:2: airframe.mass_kg:", "got nan");
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmass_kg = inf\n"), "t.toml:2: airframe.mass_kg:");
}

TEST(ScenarioErrors, RotorsThatCannotLiftTheAirframeAreRefused) {
  // 4 × 2.5e-5 × 300² = 9 N < 30.4 N weight.
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmax_rotor_speed_rad_s = 300.0\n"),
                      "t.toml:2: airframe.max_rotor_speed_rad_s:", "cannot lift");
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nmass_kg = 7.0\n"), "airframe.max_rotor_speed_rad_s", "cannot lift");
}

TEST(ScenarioErrors, InconsistentShotTimingIsRefused) {
  EXPECT_SOME_MESSAGE(parse_errors("[shot]\nfire_time_min_s = 5.0\nfire_time_max_s = 4.0\n"),
                      "t.toml:3: shot.fire_time_max_s:", "fire_time_min_s");
  EXPECT_SOME_MESSAGE(parse_errors("[shot]\nlead_time_s = 0.1\njitter_s = 0.2\n"), "t.toml:3: shot.jitter_s:");
}

TEST(ScenarioErrors, AnAimDirectionThatIsZeroOrVerticalIsRefused) {
  EXPECT_SOME_MESSAGE(parse_errors("[aim]\ndirection = [0.0, 0.0, 0.0]\n"), "t.toml:2: aim.direction:", "zero vector");
  EXPECT_SOME_MESSAGE(parse_errors("[aim]\ndirection = [0.0, 0.0, -2.0]\n"), "t.toml:2: aim.direction:", "vertical");
  EXPECT_SOME_MESSAGE(parse_errors("[aim]\ndirection = [1.0, nan, 0.0]\n"), "t.toml:2: aim.direction:", "got nan");
  EXPECT_SOME_MESSAGE(parse_errors("[aim]\ndirection = [1.0, 0.0]\n"), "t.toml:2: aim.direction:", "3 numbers");
}

TEST(ScenarioErrors, ANonPositiveAimTargetDistanceIsRefused) {
  for (const char* value : {"0.0", "-10.0", "inf"})
    EXPECT_SOME_MESSAGE(parse_errors(std::string("\n[aim]\ntarget_distance_m = ") + value + "\n"),
                        "t.toml:3: aim.target_distance_m:", "got");
}

TEST(ScenarioErrors, BadAimRewardValuesAreRefused) {
  EXPECT_SOME_MESSAGE(parse_errors("[reward]\naim_weight = -1.0\n"), "t.toml:2: reward.aim_weight:", "got -1");
  EXPECT_SOME_MESSAGE(parse_errors("[reward]\naim_scale_rad = 0.0\n"), "t.toml:2: reward.aim_scale_rad:", "got 0");
  EXPECT_SOME_MESSAGE(parse_errors("[reward]\naim_scale_rad = 4.0\n"), "t.toml:2: reward.aim_scale_rad:", "got 4");
  EXPECT_SOME_MESSAGE(parse_errors("[reward]\naim_window_s = -0.01\n"), "t.toml:2: reward.aim_window_s:", "got -0.01");
  EXPECT_SOME_MESSAGE(parse_errors("[reward]\naim_exponent = 0.1\n"), "t.toml:2: reward.aim_exponent:", "got 0.1");
  EXPECT_SOME_MESSAGE(parse_errors("[reward]\naim_exponent = 9.0\n"), "t.toml:2: reward.aim_exponent:", "got 9");
}

TEST(ScenarioErrors, TheAimDirectionIsNormalisedAndDefaultsToWorldX) {
  const recoil::Scenario defaults = recoil::parse_scenario("", "t.toml");
  EXPECT_EQ(defaults.aim.direction, (std::array<double, 3>{1, 0, 0}));
  EXPECT_EQ(defaults.aim.target_distance_m, 10.0);
  EXPECT_EQ(defaults.reward.aim_weight, 0.0);
  const recoil::Scenario s = recoil::parse_scenario("[aim]\ndirection = [3.0, 0.0, 4.0]\n", "t.toml");
  EXPECT_DOUBLE_EQ(s.aim.direction[0], 0.6);
  EXPECT_DOUBLE_EQ(s.aim.direction[2], 0.8);
}

TEST(ScenarioErrors, MissingPluginNameIsRefused) {
  EXPECT_SOME_MESSAGE(parse_errors("[policy]\nplugin = \"\"\n"), "t.toml:2: policy.plugin:", "must name a plugin");
  EXPECT_SOME_MESSAGE(parse_errors("[trigger]\nplugin = 3\n"), "t.toml:2: trigger.plugin:", "expected a string");
  EXPECT_SOME_MESSAGE(parse_errors("[controller]\nplugin = \"rate_pid\"\nconfig = 5\n"), "t.toml:3: controller.config:",
                      "expected a table");
  EXPECT_SOME_MESSAGE(parse_errors("[controller]\nplugn = \"rate_pid\"\n"), "t.toml:2: controller.plugn: unknown key",
                      "did you mean 'plugin'");
}

TEST(ScenarioErrors, EveryProblemIsReportedAtOnceOnePerLine) {
  const auto m = parse_errors("[airframe]\nmass_kg = -1\nmas_kg = 2\n[timing]\npolicy_dt_s = 0\n");
  EXPECT_GE(m.size(), 3u);
  for (const auto& line : m) EXPECT_EQ(line.find('\n'), std::string::npos) << line;
  EXPECT_SOME_MESSAGE(m, "t.toml:2: airframe.mass_kg");
  EXPECT_SOME_MESSAGE(m, "t.toml:3: airframe.mas_kg");
  EXPECT_SOME_MESSAGE(m, "t.toml:5: timing.policy_dt_s");
}

TEST(ScenarioErrors, LoadScenarioNamesTheFileAndLine) {
  const std::string file = recoil::test::fixture_scenario("misspelt_key.toml");
  const auto m = recoil::test::scenario_errors([&] { recoil::load_scenario(file); });
  EXPECT_SOME_MESSAGE(m, file + ":5: airframe.mas_kg: unknown key", "did you mean 'mass_kg'");
  const std::string malformed = recoil::test::fixture_scenario("malformed.toml");
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(malformed); }), malformed + ":4:",
                      "malformed TOML");
}

TEST(ScenarioErrors, LoadScenarioOfAMissingFileSaysSo) {
  const auto m = recoil::test::scenario_errors([] { recoil::load_scenario("/nonexistent/dir/none.toml"); });
  EXPECT_SOME_MESSAGE(m, "/nonexistent/dir/none.toml", "cannot open");
}

TEST(ScenarioErrors, TheShippedScenarioLoads) {
  const recoil::Scenario s = recoil::load_scenario(recoil::test::source_path("scenarios/hover_one_shot.toml"));
  EXPECT_EQ(s.name, "hover_one_shot");
  EXPECT_EQ(s.disturbances.at(0).name_or_path, "recoil_impulse");
  EXPECT_EQ(s.policy.name_or_path, "position_hold");
}

TEST(ScenarioErrors, SectionsOwnedByOtherCommandsAreKeptOpaque) {
  const recoil::Scenario s = recoil::parse_scenario("[train]\nanything = 1\n[eval]\nepisodes = 8\n", "t.toml");
  EXPECT_TRUE(s.document.contains("train"));
  EXPECT_EQ(s.resolved["eval"]["episodes"].value<int64_t>(), 8);
}

}  // namespace
