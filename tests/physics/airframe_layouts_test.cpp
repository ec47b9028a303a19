// Airframes other than the X quadrotor fly the closed loop: the hexacopter and
// the "+" quadrotor of scenarios/ hover with position_hold + rate_pid (the
// rotor allocation derived from their geometry) and recover from a shot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::VecEnv;

struct Recovery {
  double hover_error_m = 0;  // largest |e_p| before the shot
  double peak_m = 0;         // largest |e_p| after it
  double final_m = 0;        // |e_p| at the end
  double last_out_s = 0;     // last time |e_p| was beyond 0.1 m
  bool ended_early = false;
};

double error_m(const recoil::EnvBuffers& b, uint32_t e) {
  const double* p = &b.position_m[3 * e];
  return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}

// Flies one 10 s episode per environment from rest at the set point.
std::vector<Recovery> fly(const std::string& scenario_file) {
  const recoil::Scenario scenario = recoil::load_scenario(
      recoil::test::source_path(scenario_file),
      {"scenario.envs=4", "scenario.threads=1", "initial.position_m=[0, 0, 0]", "initial.attitude_rad=[0, 0, 0]"});
  auto registry = recoil::test::registry();
  VecEnv env(scenario, registry);
  env.reset_all();
  const recoil::EnvBuffers& b = env.buffers();
  std::vector<Recovery> r(env.num_envs());
  const std::vector<double> shot_s(b.shot_time_s.begin(), b.shot_time_s.end());
  for (uint32_t step = 0; step < scenario.timing.episode_steps; ++step) {
    env.act();
    env.step();
    for (const auto& ended : env.ended_episodes())
      if (ended.end != recoil::EpisodeEnd::time_limit) r[ended.env].ended_early = true;
    if (step + 1 == scenario.timing.episode_steps) break;  // the ended episodes have restarted
    for (uint32_t e = 0; e < env.num_envs(); ++e) {
      const double t = b.time_s[e], err = error_m(b, e);
      if (t < shot_s[e]) r[e].hover_error_m = std::max(r[e].hover_error_m, err);
      else r[e].peak_m = std::max(r[e].peak_m, err);
      if (err > 0.1) r[e].last_out_s = t;
      r[e].final_m = err;
    }
  }
  return r;
}

void expect_hover_and_recovery(const std::string& scenario_file, uint32_t rotors) {
  const recoil::Scenario s = recoil::load_scenario(recoil::test::source_path(scenario_file));
  ASSERT_EQ(s.airframe.rotor_count(), rotors);
  for (const Recovery& r : fly(scenario_file)) {
    std::printf("[ measured ] %s: hover |e_p| <= %.2g m, peak %.3f m after the shot, |e_p| at 10 s %.3g m, last beyond 0.1 m at %.2f s\n",
                scenario_file.c_str(), r.hover_error_m, r.peak_m, r.final_m, r.last_out_s);
    EXPECT_FALSE(r.ended_early);
    EXPECT_LT(r.hover_error_m, 1e-3);  // from rest at the set point, the loop holds it
    EXPECT_GT(r.peak_m, 0.1);          // the shot (about 3.2 m/s of kick) does move it
    EXPECT_LT(r.peak_m, 2.0);
    EXPECT_LT(r.final_m, 0.02);        // and it comes back
    EXPECT_LT(r.last_out_s, 9.0);
  }
}

TEST(AirframeLayouts, HexacopterHoversAndRecoversFromAShotWithPositionHold) {
  expect_hover_and_recovery("scenarios/hex_x_one_shot.toml", 6);
}

TEST(AirframeLayouts, QuadPlusHoversAndRecoversFromAShotWithPositionHold) {
  expect_hover_and_recovery("scenarios/quad_plus_one_shot.toml", 4);
}

TEST(AirframeLayouts, HexacopterStartsEveryRotorAtTheHoverSpeedOfSixRotors) {
  auto registry = recoil::test::registry();
  VecEnv env(recoil::load_scenario(recoil::test::source_path("scenarios/hex_x_one_shot.toml"), {"scenario.envs=2"}),
             registry);
  env.reset_all();
  ASSERT_EQ(env.rotor_count(), 6u);
  ASSERT_EQ(env.buffers().rotor_speed_rad_s.size(), 12u);
  const double omega_h = std::sqrt(3.1 * 9.81 / (6 * 2.5e-5));  // 6 c_f Ω² = m g
  for (double w : env.buffers().rotor_speed_rad_s) EXPECT_NEAR(w, omega_h, 1e-9);
}

}  // namespace
