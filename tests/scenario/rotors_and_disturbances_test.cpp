// airframe.rotors (named layouts and explicit lists, every refusal with
// file:line) and the disturbance list ([disturbance] as a list of one,
// [[disturbance]] entries, --set addressing them).
#include <gtest/gtest.h>

#include <cmath>

#include "recoil/core/scenario.hpp"
#include "test_support.hpp"

namespace {

using recoil::parse_scenario;
using recoil::test::parse_errors;

TEST(AirframeRotors, DefaultIsQuadXAtTheArmLength) {
  const recoil::Scenario s = parse_scenario("[airframe]\narm_length_m = 0.3\n", "t.toml");
  EXPECT_EQ(s.airframe.rotor_layout, "quad_x");
  ASSERT_EQ(s.airframe.rotor_count(), 4u);
  const double a = 0.3 * std::sqrt(0.5);
  const double want[12] = {a, a, 0, -a, a, 0, -a, -a, 0, a, -a, 0};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(s.airframe.rotor_position_m[i], want[i]) << i;
  EXPECT_EQ(s.airframe.rotor_spin, (std::vector<double>{1, -1, 1, -1}));
  EXPECT_EQ(*s.resolved["airframe"]["rotors"].value<std::string>(), "quad_x");
}

TEST(AirframeRotors, NamedLayoutsHaveTheirRotorCounts) {
  EXPECT_EQ(parse_scenario("[airframe]\nrotors = \"quad_plus\"\n", "t.toml").airframe.rotor_count(), 4u);
  const recoil::Scenario hex = parse_scenario("[airframe]\nrotors = \"hex_x\"\n", "t.toml");
  ASSERT_EQ(hex.airframe.rotor_count(), 6u);
  // Rotor 1 at 30° (front left), spins alternate.
  EXPECT_NEAR(hex.airframe.rotor_position_m[0], 0.28 * std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(hex.airframe.rotor_position_m[1], 0.14, 1e-15);
  EXPECT_EQ(hex.airframe.rotor_spin, (std::vector<double>{1, -1, 1, -1, 1, -1}));
}

TEST(AirframeRotors, AnExplicitListGivesPositionsSpinsAndTheArmLength) {
  const recoil::Scenario s = parse_scenario(
      "[airframe]\nrotors = [\n"
      "  { position_m = [0.3, 0.0, 0.01], spin = 1 },\n"
      "  { position_m = [0.0, 0.2, 0.0], spin = -1 },\n"
      "  { position_m = [-0.3, 0.0, 0.0], spin = 1 },\n"
      "  { position_m = [0.0, -0.2, 0.0], spin = -1 },\n"
      "]\n",
      "t.toml");
  EXPECT_EQ(s.airframe.rotor_layout, "list");
  ASSERT_EQ(s.airframe.rotor_count(), 4u);
  EXPECT_EQ(s.airframe.rotor_position_m[2], 0.01);
  EXPECT_EQ(s.airframe.arm_length_m, 0.3);  // the largest |(x, y)|
  const toml::array* resolved = s.resolved["airframe"]["rotors"].as_array();
  ASSERT_NE(resolved, nullptr);
  EXPECT_EQ(resolved->size(), 4u);
}

TEST(AirframeRotors, BadRotorsAreRefusedWithFileAndLine) {
  const std::string quad3 =
      "[airframe]\nrotors = [\n  { position_m = [0.2, 0.2, 0], spin = 1 },\n  { position_m = [-0.2, 0.2, 0], spin = -1 },\n"
      "  { position_m = [0, -0.2, 0], spin = 1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(quad3), "t.toml:2: airframe.rotors:", "3 rotors; an airframe has 4 to 8");
  std::string nine = "[airframe]\nrotors = [\n";
  for (int i = 0; i < 9; ++i)
    nine += "  { position_m = [" + std::to_string(0.2 * std::cos(i * 0.7)) + ", " + std::to_string(0.2 * std::sin(i * 0.7)) +
            ", 0], spin = " + (i % 2 ? "-1" : "1") + " },\n";
  nine += "]\n";
  EXPECT_SOME_MESSAGE(parse_errors(nine), "t.toml:2: airframe.rotors:", "9 rotors");
  const std::string bad_spin =
      "[airframe]\nrotors = [\n  { position_m = [0.2, 0.2, 0], spin = 1 },\n  { position_m = [-0.2, 0.2, 0], spin = -1 },\n"
      "  { position_m = [-0.2, -0.2, 0], spin = 0.5 },\n  { position_m = [0.2, -0.2, 0], spin = -1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(bad_spin), "t.toml:5: airframe.rotors[2].spin:", "must be 1 or -1");
  const std::string on_a_line =
      "[airframe]\nrotors = [\n  { position_m = [0.2, 0, 0], spin = 1 },\n  { position_m = [0.1, 0, 0], spin = -1 },\n"
      "  { position_m = [-0.1, 0, 0], spin = 1 },\n  { position_m = [-0.2, 0, 0], spin = -1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(on_a_line), "t.toml:2: airframe.rotors:", "degenerate", "singular");
  const std::string same_spin =
      "[airframe]\nrotors = [\n  { position_m = [0.2, 0.2, 0], spin = 1 },\n  { position_m = [-0.2, 0.2, 0], spin = 1 },\n"
      "  { position_m = [-0.2, -0.2, 0], spin = 1 },\n  { position_m = [0.2, -0.2, 0], spin = 1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(same_spin), "t.toml:2: airframe.rotors:", "singular");
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nrotors = \"quad-x\"\n"), "t.toml:2: airframe.rotors:",
                      "\"quad-x\" is not a rotor layout", "did you mean \"quad_x\"?");
  const std::string misspelt =
      "[airframe]\nrotors = [\n  { position_m = [0.2, 0.2, 0], spn = 1 },\n  { position_m = [-0.2, 0.2, 0], spin = -1 },\n"
      "  { position_m = [-0.2, -0.2, 0], spin = 1 },\n  { position_m = [0.2, -0.2, 0], spin = -1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(misspelt), "t.toml:3: airframe.rotors[0].spn: unknown key", "did you mean 'spin'");
  EXPECT_SOME_MESSAGE(parse_errors(misspelt), "t.toml:3: airframe.rotors[0]: spin = 1 or -1 is missing");
  EXPECT_SOME_MESSAGE(parse_errors("[airframe]\nrotors = 4\n"), "t.toml:2: airframe.rotors:", "expected a layout name");
  // A list with an arm length it contradicts.
  const std::string arm =
      "[airframe]\narm_length_m = 0.5\nrotors = [\n  { position_m = [0.2, 0.2, 0], spin = 1 },\n"
      "  { position_m = [-0.2, 0.2, 0], spin = -1 },\n  { position_m = [-0.2, -0.2, 0], spin = 1 },\n"
      "  { position_m = [0.2, -0.2, 0], spin = -1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(arm), "t.toml:2: airframe.arm_length_m:", "leave arm_length_m out");
}

TEST(AirframeRotors, RotorsThatCannotHoverAreRefused) {
  // The centre of mass outside the rotors: rotor 1 would have to pull down.
  const std::string off =
      "[airframe]\nrotors = [\n  { position_m = [0.6, 0.2, 0], spin = 1 },\n  { position_m = [0.2, 0.2, 0], spin = -1 },\n"
      "  { position_m = [0.2, -0.2, 0], spin = 1 },\n  { position_m = [0.6, -0.2, 0], spin = -1 },\n]\n";
  EXPECT_SOME_MESSAGE(parse_errors(off), "t.toml:2: airframe.rotors:", "pull down to hover");
}

const char* kTwo =
    "[[disturbance]]\nplugin = \"constant_force\"\n[disturbance.config]\nforce_y_n = 2.0\n"
    "[[disturbance]]\nplugin = \"recoil_impulse\"\n[disturbance.config]\nduration_s = 0.02\n";

TEST(Disturbances, OneTableIsAListOfOne) {
  const recoil::Scenario s = parse_scenario("[disturbance]\nplugin = \"none\"\n", "t.toml");
  ASSERT_EQ(s.disturbances.size(), 1u);
  EXPECT_EQ(s.disturbances[0].name_or_path, "none");
  EXPECT_EQ(s.disturbance_names(), "none");
  const recoil::Scenario d = parse_scenario("", "t.toml");
  ASSERT_EQ(d.disturbances.size(), 1u);
  EXPECT_EQ(d.disturbances[0].name_or_path, "recoil_impulse");
}

TEST(Disturbances, ArrayEntriesKeepTheirOrderAndConfig) {
  const recoil::Scenario s = parse_scenario(kTwo, "t.toml");
  ASSERT_EQ(s.disturbances.size(), 2u);
  EXPECT_EQ(s.disturbances[0].name_or_path, "constant_force");
  EXPECT_EQ(s.disturbances[1].name_or_path, "recoil_impulse");
  EXPECT_DOUBLE_EQ(s.disturbances[0].config["force_y_n"].value_or(0.0), 2.0);
  EXPECT_DOUBLE_EQ(s.disturbances[1].config["duration_s"].value_or(0.0), 0.02);
  EXPECT_EQ(s.disturbance_names(), "constant_force+recoil_impulse");
  EXPECT_EQ(s.disturbances[1].location, "t.toml:6: disturbance.1.plugin");
  EXPECT_SOME_MESSAGE(parse_errors("[[disturbance]]\nplugin = \"none\"\nplugn = 1\n"),
                      "t.toml:3: disturbance.0.plugn: unknown key");
}

TEST(Disturbances, OverridesAddressTheOnlyEntryOrOneByIndex) {
  // [[disturbance]] with one entry: as if it were [disturbance].
  const recoil::Scenario one = parse_scenario("[[disturbance]]\nplugin = \"recoil_impulse\"\n", "t.toml",
                                              {"disturbance.plugin=none"});
  EXPECT_EQ(one.disturbances.at(0).name_or_path, "none");
  const recoil::Scenario two = parse_scenario(kTwo, "t.toml", {"disturbance.1.config.duration_s=0.03", "disturbance.0.plugin=none"});
  EXPECT_DOUBLE_EQ(two.disturbances[1].config["duration_s"].value_or(0.0), 0.03);
  EXPECT_EQ(two.disturbances[0].name_or_path, "none");
  EXPECT_SOME_MESSAGE(parse_errors(kTwo, "t.toml", {"disturbance.config.duration_s=0.03"}),
                      "--set disturbance.config.duration_s: 'disturbance' has 2 entries; name one by index",
                      "disturbance.<0..1>.config.duration_s");
  EXPECT_SOME_MESSAGE(parse_errors(kTwo, "t.toml", {"disturbance.3.plugin=none"}),
                      "'disturbance' has 2 entries (0 to 1; 2 adds one)");
}

TEST(Disturbances, AnOverrideOnePastTheLastEntryAddsOne) {
  // To a list, and to a single [disturbance] table, which becomes a list of two.
  const recoil::Scenario three = parse_scenario(kTwo, "t.toml", {"disturbance.2.plugin=constant_force",
                                                                 "disturbance.2.config.force_z_n=1.5"});
  ASSERT_EQ(three.disturbances.size(), 3u);
  EXPECT_EQ(three.disturbance_names(), "constant_force+recoil_impulse+constant_force");
  EXPECT_DOUBLE_EQ(three.disturbances[2].config["force_z_n"].value_or(0.0), 1.5);
  const recoil::Scenario two = parse_scenario("[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\nduration_s = 0.02\n",
                                              "t.toml", {"disturbance.1.plugin=none"});
  ASSERT_EQ(two.disturbances.size(), 2u);
  EXPECT_EQ(two.disturbance_names(), "recoil_impulse+none");
  EXPECT_DOUBLE_EQ(two.disturbances[0].config["duration_s"].value_or(0.0), 0.02);
  // Only as the next entry: a gap is an error.
  EXPECT_SOME_MESSAGE(parse_errors("[disturbance]\nplugin = \"none\"\n", "t.toml", {"disturbance.2.plugin=none"}),
                      "'disturbance' has 1 entries (0 to 0; 1 adds one)");
}

}  // namespace
