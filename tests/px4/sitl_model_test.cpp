// `recoil sitl`'s sensor messages and motor model against hand computations,
// and the [sitl] table's errors.
#include <gtest/gtest.h>

#include <cmath>

#include "recoil/core/diagnostics.hpp"
#include "recoil/px4/sitl.hpp"

namespace px4 = recoil::px4;

namespace {

px4::SitlState level_hover() {
  px4::SitlState s;
  s.time_s = 0.25;
  s.attitude_wxyz = {1, 0, 0, 0};
  return s;
}

}  // namespace

TEST(SitlSensors, AtHoverTheAccelerometerReadsMinusGAlongFrdZAndTheGyroTheRateFlipped) {
  px4::SitlState s = level_hover();
  s.body_rate_rad_s = {0.1, 0.2, 0.3};
  px4::SensorNoise noise(1);
  const auto m = px4::hil_sensor(s, {}, 9.81, noise);
  EXPECT_EQ(m.get("time_usec"), 1250000);  // 1 s offset + 0.25 s
  EXPECT_NEAR(m.get("xacc"), 0, 1e-12);
  EXPECT_NEAR(m.get("zacc"), -9.81, 1e-12);  // specific force up = −z in FRD
  EXPECT_EQ(m.get("xgyro"), 0.1);
  EXPECT_EQ(m.get("ygyro"), -0.2);
  EXPECT_EQ(m.get("zgyro"), -0.3);
  // Level, nose north: the body reads the NED field as it is.
  EXPECT_NEAR(m.get("xmag"), 0.21523, 1e-12);
  EXPECT_NEAR(m.get("ymag"), 0.00771, 1e-12);
  EXPECT_NEAR(m.get("zmag"), 0.42741, 1e-12);
  // The standard atmosphere at 488 m: 1013.25 (1 − 2.25577e-5 · 488)^5.25588 hPa.
  EXPECT_NEAR(m.get("abs_pressure"), 1013.25 * std::pow(1 - 2.25577e-5 * 488, 5.25588), 1e-9);
  EXPECT_NEAR(m.get("abs_pressure"), 955.98, 0.01);  // by hand: 1013.25 · 0.988992^5.25588
  EXPECT_EQ(m.get("pressure_alt"), 488);
}

TEST(SitlSensors, AYawOfNinetyDegreesLeftTurnsNorthIntoTheBodysLeftAndTheQuaternionIntoNedFrd) {
  // Nose west (a +90° turn about recoil's up axis): north is on the body's right in FRD.
  px4::SitlState s = level_hover();
  s.attitude_wxyz = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
  px4::SensorNoise noise(1);
  px4::SitlConfig config;
  config.magnetic_field_ned_gauss = {0.2, 0, 0};
  const auto m = px4::hil_sensor(s, config, 9.81, noise);
  EXPECT_NEAR(m.get("xmag"), 0, 1e-12);
  EXPECT_NEAR(m.get("ymag"), 0.2, 1e-12);
  const auto q = px4::hil_state_quaternion(s, config, 9.81);
  EXPECT_NEAR(q.get("attitude_quaternion", 3), -std::sqrt(0.5), 1e-7);  // yaw −90° in NED: west
}

TEST(SitlSensors, GpsProjectsOneKilometreNorthToOneKilometreOfLatitude) {
  px4::SitlState s = level_hover();
  s.position_m = {1000, 0, 10};
  s.velocity_m_s = {0, -2, 0};  // 2 m/s east
  const auto g = px4::hil_gps(s, {});
  EXPECT_NEAR(g.get("lat"), (47.397742 + 1000 / 6378137.0 * 180 / M_PI) * 1e7, 0.5);
  EXPECT_EQ(g.get("alt"), 498000);
  EXPECT_EQ(g.get("ve"), 200);
  EXPECT_EQ(g.get("vel"), 200);
  EXPECT_EQ(g.get("cog"), 9000);  // course east
  EXPECT_EQ(g.get("fix_type"), 3);
}

TEST(SitlMotors, OutputsMapLinearlyBetweenIdleAndMaxAndDisarmedOrNanStops) {
  EXPECT_EQ(px4::motor_speed_rad_s(0.0, true, 100, 800), 100);
  EXPECT_EQ(px4::motor_speed_rad_s(0.5, true, 100, 800), 450);
  EXPECT_EQ(px4::motor_speed_rad_s(1.5, true, 100, 800), 800);
  EXPECT_EQ(px4::motor_speed_rad_s(-1.0, true, 100, 800), 100);
  EXPECT_EQ(px4::motor_speed_rad_s(0.5, false, 100, 800), 0);
  EXPECT_EQ(px4::motor_speed_rad_s(std::nan(""), true, 100, 800), 0);
}

TEST(SitlConfig, DefaultsFollowTheScenarioAndAWrongChannelListNamesFileLineAndKey) {
  const auto plain = recoil::parse_scenario("[observation]\nbody_rate_noise_rad_s = 0.01\n", "s.toml");
  const px4::SitlConfig c = px4::read_sitl_config(plain);
  EXPECT_EQ(c.gyro_noise_rad_s, 0.01);
  EXPECT_EQ(c.motor_max_rad_s, 800);
  EXPECT_EQ(c.motor_channels, (std::vector<uint32_t>{3, 2, 4, 1}));
  const auto bad = recoil::parse_scenario("[sitl]\nmotor_channels = [1, 2, 3]\n", "s.toml");
  try {
    px4::read_sitl_config(bad);
    FAIL() << "accepted three channels for four rotors";
  } catch (const recoil::ScenarioError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    EXPECT_NE(e.messages()[0].find("s.toml:2: sitl.motor_channels: expected 4 integers"), std::string::npos)
        << e.messages()[0];
  }
  const auto misspelt = recoil::parse_scenario("[sitl]\nmotor_max_rad = 700\n", "s.toml");
  EXPECT_THROW(px4::read_sitl_config(misspelt), recoil::ScenarioError);
}

TEST(SitlConfig, TwoRotorsOnOneOutputChannelAreRefusedNamingBoth) {
  const auto shared = recoil::parse_scenario("[sitl]\nmotor_channels = [1, 2, 2, 4]\n", "s.toml");
  try {
    px4::read_sitl_config(shared);
    FAIL() << "accepted rotors 2 and 3 on one channel";
  } catch (const recoil::ScenarioError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    EXPECT_NE(e.messages()[0].find("s.toml:2: sitl.motor_channels: rotors 2 and 3 both read output channel 2"),
              std::string::npos)
        << e.messages()[0];
  }
  const auto permuted = recoil::parse_scenario("[sitl]\nmotor_channels = [4, 3, 2, 1]\n", "s.toml");
  EXPECT_EQ(px4::read_sitl_config(permuted).motor_channels, (std::vector<uint32_t>{4, 3, 2, 1}));
}

TEST(SitlScenario, SubStepsBecomeStepsOfTheSameEpisodeLengthAndTheHistoryKeepsThePolicyStep) {
  auto s = recoil::parse_scenario("[timing]\npolicy_dt_s = 0.02\nphysics_substeps = 5\nepisode_steps = 500\n", "s.toml");
  const auto flown = px4::sitl_scenario(s);
  EXPECT_DOUBLE_EQ(flown.timing.policy_dt_s, 0.004);
  EXPECT_EQ(flown.timing.physics_substeps, 1u);
  EXPECT_EQ(flown.timing.episode_steps, 2500u);
  EXPECT_EQ(flown.num_envs, 1u);
  // A policy acting every 5 steps reads frames 5 steps apart: one of its own steps.
  EXPECT_EQ(flown.observation.history_every_steps, 5u);
}
