// The world (docs/scenarios.md, "The world"): a protocol file that names a
// world flies that world's airframe and cannon, --world replaces it, a world
// key in such a protocol and a protocol key in a world file are errors at
// their file:line; and --set values arrive as typed patches, parsed once.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/scenario.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using recoil::test::ScratchDir;

const char* kHeavyWorld =
    "[airframe]\nmass_kg = 4.2\ninertia_kg_m2 = [0.05, 0.05, 0.08]\nrotors = \"hex_x\"\n"
    "arm_length_m = 0.35\nmax_rotor_speed_rad_s = 700.0\n"
    "[shot]\nlead_time_s = 0.4\n"
    "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\n"
    "peak_force_min_n = -1470.0\npeak_force_max_n = -1330.0\nduration_s = 0.012\n";
const char* kLightWorld = "[airframe]\nmass_kg = 1.8\n[timing]\npolicy_dt_s = 0.02\n";
const char* kProtocol = "world = \"worlds/heavy.toml\"\n[scenario]\nseed = 3\n[timing]\nepisode_steps = 200\n"
                        "[shot]\nfire_time_min_s = 0.5\nfire_time_max_s = 1.0\njitter_s = 0.05\n";

std::string toml_text(const toml::table& table) {
  std::ostringstream text;
  text << table;
  return text.str();
}

std::string write(const fs::path& path, const std::string& text) {
  return recoil::test::write_file_in_new_folders(path, text);
}

TEST(World, AProtocolFileNamingAWorldFliesThatWorldsAirframeAndCannon) {
  ScratchDir dir("world");
  write(dir.path() / "worlds" / "heavy.toml", kHeavyWorld);
  const std::string protocol = write(dir.path() / "protocol.toml", kProtocol);
  const recoil::Scenario s = recoil::load_scenario(protocol);
  EXPECT_DOUBLE_EQ(s.airframe.mass_kg, 4.2);
  EXPECT_EQ(s.airframe.rotor_count(), 6u);
  EXPECT_DOUBLE_EQ(s.airframe.inertia_kg_m2[2], 0.08);
  EXPECT_DOUBLE_EQ(s.shot.lead_time_s, 0.4);
  EXPECT_DOUBLE_EQ(s.disturbances.at(0).config["duration_s"].value_or(0.0), 0.012);
  EXPECT_EQ(s.timing.episode_steps, 200u);  // the protocol's
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.world_file, (dir.path() / "worlds" / "heavy.toml").lexically_normal().string());
  // The resolved scenario holds the world's values: it stands alone, as a scenario without a world.
  EXPECT_DOUBLE_EQ(s.resolved["airframe"]["mass_kg"].value_or(0.0), 4.2);
  EXPECT_FALSE(s.resolved.contains("world"));
  EXPECT_DOUBLE_EQ(recoil::parse_scenario(toml_text(s.resolved), "resolved.toml").airframe.mass_kg, 4.2);
}

TEST(World, WorldOptionReplacesTheScenariosWorldAndSetStillAppliesOnTop) {
  ScratchDir dir("world");
  write(dir.path() / "worlds" / "heavy.toml", kHeavyWorld);
  const std::string light = write(dir.path() / "light.toml", kLightWorld);
  const std::string protocol = write(dir.path() / "protocol.toml", kProtocol);
  // --world FILE is the override world="<absolute FILE>"; its place among the --set does not matter.
  const recoil::Scenario s =
      recoil::load_scenario(protocol, {"airframe.mass_kg=2.0", recoil::world_override(light)});
  EXPECT_DOUBLE_EQ(s.airframe.mass_kg, 2.0);          // --set on top of the world
  EXPECT_EQ(s.airframe.rotor_count(), 4u);            // the light world states no rotors: the default quad_x
  EXPECT_DOUBLE_EQ(s.timing.policy_dt_s, 0.02);       // the light world's
  EXPECT_DOUBLE_EQ(s.shot.lead_time_s, 0.5);          // not the heavy world's 0.4: the default
  EXPECT_EQ(s.timing.episode_steps, 200u);            // the protocol stays
  EXPECT_EQ(s.world_file, fs::absolute(light).lexically_normal().string());
  // A scenario that holds its world itself: --world replaces the file's own world keys.
  const recoil::Scenario inline_world =
      recoil::parse_scenario("[airframe]\nmass_kg = 9.0\n[timing]\nepisode_steps = 50\n", "inline.toml",
                             {recoil::world_override(light)});
  EXPECT_DOUBLE_EQ(inline_world.airframe.mass_kg, 1.8);
  EXPECT_EQ(inline_world.timing.episode_steps, 50u);
}

TEST(World, AWorldKeyInAProtocolThatNamesAWorldIsAnErrorNamingBothFiles) {
  ScratchDir dir("world");
  write(dir.path() / "worlds" / "heavy.toml", kHeavyWorld);
  const std::string protocol =
      write(dir.path() / "protocol.toml", std::string(kProtocol) + "[airframe]\nmass_kg = 3.1\n[observation]\nhistory_steps = 2\n");
  const auto messages = recoil::test::scenario_errors([&] { recoil::load_scenario(protocol); });
  EXPECT_SOME_MESSAGE(messages, protocol + ":10: airframe: a world key, but the scenario flies the world",
                      "heavy.toml", protocol + ":1");
  EXPECT_SOME_MESSAGE(messages, "observation.history_steps: a world key");
  // --set may change a world key: an override, not the protocol file.
  EXPECT_DOUBLE_EQ(recoil::load_scenario(write(dir.path() / "ok.toml", kProtocol), {"airframe.mass_kg=5.0"}).airframe.mass_kg,
                   5.0);
}

TEST(World, AProtocolKeyInAWorldFileIsAnErrorAtItsLine) {
  ScratchDir dir("world");
  write(dir.path() / "worlds" / "heavy.toml", std::string(kHeavyWorld) + "[timing]\nepisode_steps = 10\n[initial]\nposition_m = [1.0, 0.0, 0.0]\n");
  const std::string protocol = write(dir.path() / "protocol.toml", "world = \"worlds/heavy.toml\"\n");
  const std::string world = (dir.path() / "worlds" / "heavy.toml").lexically_normal().string();
  const auto messages = recoil::test::scenario_errors([&] { recoil::load_scenario(protocol); });
  EXPECT_SOME_MESSAGE(messages, world + ":16: timing.episode_steps: not a world key");
  EXPECT_SOME_MESSAGE(messages, world + ":", "initial: not a world key");
  // A missing world file names the line that names it.
  const std::string missing = write(dir.path() / "missing.toml", "world = \"no_such_world.toml\"\n");
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(missing); }), missing + ":1: world:",
                      "no_such_world.toml");
}

TEST(World, AWorldFilesValueIsNamedAtItsOwnFileAndLine) {
  ScratchDir dir("world");
  write(dir.path() / "worlds" / "heavy.toml", "[airframe]\nmass_kg = -4.2\n");
  const std::string protocol = write(dir.path() / "protocol.toml", "world = \"worlds/heavy.toml\"\n");
  const std::string world = (dir.path() / "worlds" / "heavy.toml").lexically_normal().string();
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(protocol); }),
                      world + ":2: airframe.mass_kg:");
}

TEST(World, SwappingTheWorldsCannonDropsTheWorldFilesConfigOfTheOldPlugin) {
  ScratchDir dir("world");
  write(dir.path() / "worlds" / "heavy.toml", kHeavyWorld);
  const std::string protocol = write(dir.path() / "protocol.toml", kProtocol);
  const recoil::Scenario s = recoil::load_scenario(protocol, {"disturbance.plugin=none"});
  EXPECT_EQ(s.disturbances.at(0).name_or_path, "none");
  EXPECT_TRUE(s.disturbances.at(0).config.empty());
}

TEST(World, ThePaperProtocolStatesItsAirframeThroughItsWorld) {
  const recoil::Scenario s = recoil::load_scenario(recoil::test::source_path("scenarios/paper.toml"));
  EXPECT_NE(s.world_file.find("worlds/paper_quadrotor.toml"), std::string::npos);
  EXPECT_DOUBLE_EQ(s.airframe.mass_kg, 3.1);
  EXPECT_EQ(s.airframe.rotor_layout, "quad_x");
  EXPECT_DOUBLE_EQ(s.disturbances.at(0).config["peak_force_min_n"].value_or(0.0), -1050.0);
}

TEST(ScenarioPatch, SetValuesArriveTypedFromOneParse) {
  const recoil::ScenarioPatch integer = recoil::parse_scenario_patch("timing.episode_steps=20");
  EXPECT_TRUE(integer.value().is_integer());  // an integer stays an integer
  EXPECT_EQ(integer.value().value<int64_t>(), 20);
  const recoil::ScenarioPatch number = recoil::parse_scenario_patch("action.max_body_rate_rad_s=6.0");
  EXPECT_TRUE(number.value().is_floating_point());
  EXPECT_EQ(number.key, "action.max_body_rate_rad_s");
  EXPECT_EQ(number.given, "action.max_body_rate_rad_s=6.0");
  // Not TOML: taken as a string, as --set always has.
  const recoil::ScenarioPatch word = recoil::parse_scenario_patch("trigger.plugin=countdown");
  EXPECT_EQ(word.value().value<std::string>(), "countdown");
  EXPECT_TRUE(recoil::parse_scenario_patch("airframe.inertia_kg_m2=[0.05, 0.05, 0.08]").value().is_array());
  // Refused: no '=', a line break.
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([] { recoil::parse_scenario_patch("no_value"); }),
                      "--set no_value: expected key=value");
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([] { recoil::parse_scenario_patch("a.b=1\nc=2"); }),
                      "the value has a line break");
  // A patch applied to the scenario: the typed value, no text in between.
  const recoil::Scenario s = recoil::parse_scenario_with_patches("", "t.toml", {integer, number});
  EXPECT_EQ(s.timing.episode_steps, 20u);
  EXPECT_DOUBLE_EQ(s.action.max_body_rate_rad_s, 6.0);
  EXPECT_TRUE(s.resolved["timing"]["episode_steps"].is_integer());
  // An integer where a whole number is read stays one; a float there is refused, as before.
  EXPECT_SOME_MESSAGE(recoil::test::parse_errors("", "t.toml", {"timing.episode_steps=20.5"}), "timing.episode_steps");
}

TEST(ScenarioPatch, AWorldOfAResolvedScenarioFliesAnotherProtocol) {
  const recoil::Scenario heavy = recoil::parse_scenario(kHeavyWorld, "heavy.toml");
  const recoil::Scenario protocol =
      recoil::parse_scenario_with_patches("[airframe]\nmass_kg = 3.1\n[timing]\nepisode_steps = 77\n", "protocol.toml",
                                          {recoil::world_patch(heavy, "the world of heavy.toml")});
  EXPECT_DOUBLE_EQ(protocol.airframe.mass_kg, 4.2);
  EXPECT_EQ(protocol.airframe.rotor_count(), 6u);
  EXPECT_DOUBLE_EQ(protocol.shot.lead_time_s, 0.4);
  EXPECT_DOUBLE_EQ(protocol.disturbances.at(0).config["duration_s"].value_or(0.0), 0.012);  // the cannon's config too
  EXPECT_EQ(protocol.timing.episode_steps, 77u);
  EXPECT_EQ(protocol.world_file, "the world of heavy.toml");
}

}  // namespace
