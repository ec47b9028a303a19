// A protocol's changes to its world (docs/scenarios.md): world_set lines
// belong to the world flown; [cannon] widens the world's own shot by scales
// and [[added_disturbance]] adds entries after it, both left out of the world
// the protocol flies in (world_of); the thrust scaling per unit of weight;
// action.latency_steps belongs to the protocol.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "recoil/core/resolved_scenario.hpp"
#include "recoil/core/scenario.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using recoil::test::ScratchDir;

// 1400 N ± 5 % for 12 ms on a 4.2 kg hex: the numbers below are worked from these.
const char* kHeavyWorld =
    "[airframe]\nmass_kg = 4.2\nrotors = \"hex_x\"\narm_length_m = 0.35\nmax_rotor_speed_rad_s = 700.0\n"
    "[action]\nmax_collective_thrust_n = 30.0\nmax_body_rate_rad_s = 3.0\n"
    "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\n"
    "peak_force_min_n = -1470.0\npeak_force_max_n = -1330.0\nduration_s = 0.012\n";

const char* kWideningProtocol =
    "world = \"worlds/heavy.toml\"\n"
    "world_set = [\"action.max_body_rate_rad_s=6.0\", \"action.max_collective_thrust_per_weight=1.0\"]\n"
    "[action]\nlatency_steps = [0, 2]\n"
    "[cannon]\nforce_scale = [0.65, 1.4]\nduration_scale = [1.0, 2.5]\n"
    "[cannon.config]\nshots_max = 3\n"
    "[[added_disturbance]]\nplugin = \"wind\"\n[added_disturbance.config]\nspeed_max_m_s = 7.0\n";

std::string write(const fs::path& path, const std::string& text) {
  return recoil::test::write_file_in_new_folders(path, text);
}

struct Written {
  ScratchDir dir{"protocol-world"};
  std::string protocol;
  explicit Written(const std::string& text) {
    write(dir.path() / "worlds" / "heavy.toml", kHeavyWorld);
    protocol = write(dir.path() / "protocol.toml", text);
  }
};

double config_number(const recoil::PluginChoice& choice, const char* key) { return choice.config[key].value_or(-1.0); }

TEST(ProtocolWorldChanges, CannonScalesWidenTheWorldsOwnShotAboutTheMiddleOfItsRange) {
  Written files(kWideningProtocol);
  const recoil::Scenario s = recoil::load_scenario(files.protocol);
  ASSERT_EQ(s.disturbances.size(), 2u);
  // The middle of −1470 … −1330 N is −1400 N: 0.65 × −1400 = −910 N, 1.4 × −1400 = −1960 N.
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_min_n"), -1960.0, 1e-9);
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_max_n"), -910.0, 1e-9);
  // 12 ms × [1.0, 2.5]: 12 ms drawn up to 30 ms.
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_s"), 0.012, 1e-12);
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_max_s"), 0.030, 1e-12);
  EXPECT_EQ(s.disturbances[0].config["shots_max"].value_or(0), 3);
  EXPECT_EQ(s.disturbances[1].name_or_path, "wind");
  EXPECT_DOUBLE_EQ(config_number(s.disturbances[1], "speed_max_m_s"), 7.0);
}

TEST(ProtocolWorldChanges, WorldSetAndTheThrustPerWeightBelongToTheWorldFlown) {
  Written files(kWideningProtocol);
  const recoil::Scenario s = recoil::load_scenario(files.protocol);
  EXPECT_DOUBLE_EQ(s.action.max_body_rate_rad_s, 6.0);
  EXPECT_NEAR(s.action.max_collective_thrust_n, 4.2 * 9.81, 1e-9);  // once the weight, not the world's 30 N
  EXPECT_DOUBLE_EQ(s.action.latency_max_steps, 2u);
  // The resolved scenario gives the thrust in newtons only, and reads back as it flew.
  EXPECT_FALSE(s.resolved["action"].as_table()->contains("max_collective_thrust_per_weight"));
  std::ostringstream resolved;
  resolved << recoil::resolved_with_plugin_configs(s);
  const recoil::Scenario again = recoil::parse_scenario(resolved.str(), "resolved.toml");
  EXPECT_NEAR(again.action.max_collective_thrust_n, 4.2 * 9.81, 1e-9);
  EXPECT_EQ(again.disturbances.size(), 2u);
  EXPECT_NEAR(config_number(again.disturbances[0], "peak_force_min_n"), -1960.0, 1e-9);
}

TEST(ProtocolWorldChanges, TheWorldOfAWideningProtocolIsTheWorldsOwnCannonWithItsWorldSet) {
  Written files(kWideningProtocol);
  const recoil::Scenario s = recoil::load_scenario(files.protocol, {"airframe.mass_kg=5.0"});
  const toml::table world = recoil::world_of(s);
  // One [disturbance] table, as the world file gives it: no wind, the protocol added that.
  const toml::table* cannon = world["disturbance"].as_table();
  ASSERT_TRUE(cannon);
  EXPECT_EQ((*cannon)["plugin"].value_or(std::string()), "recoil_impulse");
  EXPECT_DOUBLE_EQ((*cannon)["config"]["peak_force_min_n"].value_or(0.0), -1470.0);
  EXPECT_FALSE((*cannon)["config"].as_table()->contains("duration_max_s"));
  EXPECT_DOUBLE_EQ(world["action"]["max_body_rate_rad_s"].value_or(0.0), 6.0);  // world_set is the world's
  EXPECT_DOUBLE_EQ(world["airframe"]["mass_kg"].value_or(0.0), 5.0);            // and so is a --set of a world key
  EXPECT_FALSE(world["action"].as_table()->contains("latency_steps"));          // a protocol's fault
  // Another protocol flown in that world gets the world's cannon, not the widened one.
  const recoil::Scenario other = recoil::parse_scenario_with_patches("[timing]\nepisode_steps = 50\n", "other.toml",
                                                                     {recoil::world_patch(s, "the training's world")});
  ASSERT_EQ(other.disturbances.size(), 1u);
  EXPECT_DOUBLE_EQ(config_number(other.disturbances[0], "peak_force_max_n"), -1330.0);
  EXPECT_DOUBLE_EQ(other.action.latency_max_steps, 0u);
}

TEST(ProtocolWorldChanges, ASetOfTheWorldsCannonIsWidenedToo) {
  Written files(kWideningProtocol);
  // −1200 … −1000 N: the middle −1100 N, widened to −1540 … −715 N.
  const recoil::Scenario s = recoil::load_scenario(
      files.protocol, {"disturbance.0.config.peak_force_min_n=-1200.0", "disturbance.0.config.peak_force_max_n=-1000.0"});
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_min_n"), -1540.0, 1e-9);
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_max_n"), -715.0, 1e-9);
}

TEST(ProtocolWorldChanges, ACannonScaleSetOnAProtocolWithoutOneScalesTheWorldsCannon) {
  Written files("world = \"worlds/heavy.toml\"\n");
  const recoil::Scenario s = recoil::load_scenario(files.protocol, {"cannon.duration_scale=2.0"});
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_s"), 0.024, 1e-12);  // twice the world's 12 ms
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_min_n"), -1470.0, 1e-12);
}

// The heavy hex's thrust reserve: 6 rotors × 2.5e-5 × 700² = 73.5 N less its
// weight 4.2 × 9.81 = 41.202 N: 32.298 N. Widened, its largest shot is
// 1960 N for 30 ms, 58.8 N s: 1.82 s of the whole reserve.
TEST(ProtocolWorldChanges, MaxRecoveryLowersTheLongestDurationAndTheLargestForceAlike) {
  Written files(kWideningProtocol);
  const recoil::Scenario s = recoil::load_scenario(files.protocol, {"cannon.max_recovery_s=1.2"});
  // 1.2 s × 32.298 N = 38.7576 N s of 58.8 N s: both ends × √(38.7576 / 58.8) = 0.81188,
  // 30 ms → 24.356 ms and 1960 N → 1591.3 N (their product the 38.7576 N s).
  const double factor = std::sqrt(1.2 * 32.298 / 58.8);
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_max_s"), 0.030 * factor, 1e-9);
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_min_n"), -1960.0 * factor, 1e-6);
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_max_n"), -910.0, 1e-9);
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_s"), 0.012, 1e-12);
  EXPECT_NEAR(-config_number(s.disturbances[0], "peak_force_min_n") * config_number(s.disturbances[0], "duration_max_s"),
              1.2 * 32.298, 1e-6);
}

TEST(ProtocolWorldChanges, MaxRecoveryAboveTheLargestShotChangesNothing) {
  Written files(kWideningProtocol);
  const recoil::Scenario s = recoil::load_scenario(files.protocol, {"cannon.max_recovery_s=1.9"});
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_max_s"), 0.030, 1e-12);
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_min_n"), -1960.0, 1e-9);
}

TEST(ProtocolWorldChanges, MaxRecoveryBelowTheShortestShotLowersTheLargestForce) {
  Written files(kWideningProtocol);
  // 0.2 s × 32.298 N = 6.4596 N s: √(6.4596 / 58.8) × 30 ms = 9.9 ms is below the
  // shortest 12 ms, so the duration is the shortest alone and the force at most
  // 6.4596 / 0.012 = 538.3 N; −910 N is clamped too.
  const recoil::Scenario s = recoil::load_scenario(files.protocol, {"cannon.max_recovery_s=0.2"});
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_min_n"), -0.2 * 32.298 / 0.012, 1e-6);
  EXPECT_NEAR(config_number(s.disturbances[0], "peak_force_max_n"), -0.2 * 32.298 / 0.012, 1e-6);
  EXPECT_FALSE(s.disturbances[0].config.contains("duration_max_s"));
  EXPECT_NEAR(config_number(s.disturbances[0], "duration_s"), 0.012, 1e-12);
}

TEST(ProtocolWorldChanges, MaxRecoveryMustBePositive) {
  Written files(kWideningProtocol);
  EXPECT_SOME_MESSAGE(
      recoil::test::scenario_errors([&] { recoil::load_scenario(files.protocol, {"cannon.max_recovery_s=0"}); }),
      "cannon.max_recovery_s: expected a number of seconds > 0");
}

TEST(ProtocolWorldChanges, MistakesAreNamedAtTheirLine) {
  {
    Written files("world = \"worlds/heavy.toml\"\nworld_set = [\"reward.aim_weight=2\"]\n");
    EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(files.protocol); }),
                        "protocol.toml:2", "reward.aim_weight is not a world key");
  }
  {
    Written files("world = \"worlds/heavy.toml\"\n[cannon]\nforce_scale = [1.4, 0.65]\n");
    EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(files.protocol); }),
                        "protocol.toml:3", "cannon.force_scale", "the smaller first");
  }
  {
    Written files("world = \"worlds/heavy.toml\"\n[cannon]\nforse_scale = 1.2\n");
    EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(files.protocol); }),
                        "cannon.forse_scale", "not a key of [cannon]");
  }
  // A cannon without a force range to scale (the wind as entry 0).
  EXPECT_SOME_MESSAGE(recoil::test::parse_errors("[disturbance]\nplugin = \"wind\"\n[cannon]\nforce_scale = 1.2\n"),
                      "cannon.force_scale", "sets no peak_force_min_n");
  // The thrust scaling given twice.
  EXPECT_SOME_MESSAGE(
      recoil::test::parse_errors("[action]\nmax_collective_thrust_n = 20.0\nmax_collective_thrust_per_weight = 1.0\n"),
      "give the thrust scaling once");
  // The world file may not hold the protocol's latency.
  {
    ScratchDir dir("protocol-world");
    write(dir.path() / "worlds" / "late.toml", "[action]\nlatency_steps = [1, 1]\n");
    const std::string protocol = write(dir.path() / "p.toml", "world = \"worlds/late.toml\"\n");
    EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { recoil::load_scenario(protocol); }), "late.toml:2",
                        "action.latency_steps", "a protocol key");
  }
}

TEST(ProtocolWorldChanges, SettingTheThrustOneWayDropsTheOther) {
  Written files(kWideningProtocol);
  const recoil::Scenario s = recoil::load_scenario(files.protocol, {"action.max_collective_thrust_n=25.0"});
  EXPECT_DOUBLE_EQ(s.action.max_collective_thrust_n, 25.0);
  const recoil::Scenario per_weight = recoil::parse_scenario(
      "[airframe]\nmass_kg = 2.0\ngravity_m_s2 = 10.0\n[action]\nmax_collective_thrust_n = 30.0\n", "t.toml",
      {"action.max_collective_thrust_per_weight=0.5"});
  EXPECT_DOUBLE_EQ(per_weight.action.max_collective_thrust_n, 10.0);  // 0.5 × 2 kg × 10 m/s²
}

}  // namespace
