// policy "position_hold": signs and magnitudes of its actions for simple
// observations (the closed loop is in closed_loop_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "plugin_paths.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::testing::PluginFixture;

constexpr uint32_t kPositionError = 0, kVelocity = 3, kAttitude = 6, kTrigger = 18;

std::string position_hold_library() { return recoil::test::plugin_library("policy", "position_hold"); }

struct Actions {
  double thrust, rate_x, rate_y;
};

// One policy step on a single observation frame set by `fill` (starting from
// the fixture's hover at the set point, level).
template <class Fill>
Actions act(Fill fill) {
  PluginFixture fx(position_hold_library(), 1);
  fx.create();
  fx.reset_all();
  fill(fx.observation_of(0));
  fx.step(fx.setup().policy_dt_s);
  return {fx.action[0], fx.action[1], fx.action[2]};
}

TEST(PositionHold, AtTheSetPointAndLevelActionsAreZero) {
  const Actions a = act([](float*) {});
  EXPECT_NEAR(a.thrust, 0.0, 1e-6);
  EXPECT_NEAR(a.rate_x, 0.0, 1e-6);
  EXPECT_NEAR(a.rate_y, 0.0, 1e-6);
}

TEST(PositionHold, OffsetAlongXPitchesBackTowardsTheSetPoint) {
  // e_p = +1 m in x: accelerate towards -x, i.e. tilt body z towards -x,
  // which is a negative rotation about body y.
  const Actions ahead = act([](float* o) { o[kPositionError + 0] = 1.0f; });
  EXPECT_LT(ahead.rate_y, -0.1);
  EXPECT_NEAR(ahead.rate_x, 0.0, 1e-6);
  EXPECT_NEAR(ahead.thrust, 0.0, 1e-6);  // F·z_B = m g while still level
  const Actions behind = act([](float* o) { o[kPositionError + 0] = -1.0f; });
  EXPECT_GT(behind.rate_y, 0.1);
}

TEST(PositionHold, OffsetAlongYRollsBackTowardsTheSetPoint) {
  // e_p = +1 m in y: tilt body z towards -y, a positive rotation about body x.
  const Actions a = act([](float* o) { o[kPositionError + 1] = 1.0f; });
  EXPECT_GT(a.rate_x, 0.1);
  EXPECT_NEAR(a.rate_y, 0.0, 1e-6);
}

TEST(PositionHold, HeightErrorChangesTheThrust) {
  const Actions above = act([](float* o) { o[kPositionError + 2] = 0.5f; });
  const Actions below = act([](float* o) { o[kPositionError + 2] = -0.5f; });
  EXPECT_LT(above.thrust, -0.01);
  EXPECT_GT(below.thrust, 0.01);
  EXPECT_NEAR(above.rate_x, 0.0, 1e-6);
  EXPECT_NEAR(above.rate_y, 0.0, 1e-6);
  // Small errors: linear, f_a = -m kp_z e_z.
  EXPECT_NEAR(below.thrust * 30.0, 3.1 * 2.25 * 0.5, 1e-4);
}

TEST(PositionHold, VelocityIsDampedLikeAnOffset) {
  const Actions moving = act([](float* o) { o[kVelocity + 0] = 1.0f; });
  EXPECT_LT(moving.rate_y, -0.1);
  const Actions rising = act([](float* o) { o[kVelocity + 2] = 1.0f; });
  EXPECT_LT(rising.thrust, -0.01);
}

TEST(PositionHold, AlreadyTiltedAsDesiredCommandsNoRate) {
  // e_p = +1 m in x asks a = (-kp, 0, 0): z_d ∝ (-2, 0, 9.81). Tilt the body
  // exactly there (rotation about y by -atan(2/9.81)) and the rates vanish.
  const double pitch_rad = -std::atan2(2.0, 9.81);
  const Actions a = act([&](float* o) {
    o[kPositionError + 0] = 1.0f;
    const std::array<double, 9> r = {std::cos(pitch_rad),  0, std::sin(pitch_rad), 0, 1, 0,
                                     -std::sin(pitch_rad), 0, std::cos(pitch_rad)};
    for (int i = 0; i < 9; ++i) o[kAttitude + i] = static_cast<float>(r[i]);
  });
  EXPECT_NEAR(a.rate_x, 0.0, 1e-5);
  EXPECT_NEAR(a.rate_y, 0.0, 1e-5);
  // Thrust along the tilted axis now carries the horizontal part too: |F| - m g.
  EXPECT_NEAR(a.thrust * 30.0, 3.1 * (std::hypot(2.0, 9.81) - 9.81), 1e-4);
}

// Level (R = I), the commanded pitch rate is k_att sin θ with θ the tilt of
// the thrust asked for, min(atan2(|F_h|, F_z), θ_max): the closed form with
// trig, against the plugin's trig-free limit, on both sides of the limit and
// at it (x error only: F = m (-kp e_x, 0, g)). k_att = 2 /s keeps the rate
// inside the action box, so the clamp hides nothing.
TEST(PositionHold, TiltLimitMatchesTheClosedFormOnBothSidesOfTheLimit) {
  const double m = 3.1, g = 9.81, kp = 2.0, k_att = 2.0, max_tilt = 0.6, max_rate = 3.0;
  PluginFixture fx(position_hold_library(), 1);
  fx.set("attitude_gain_per_s", k_att);
  fx.create();
  fx.reset_all();
  const double at_limit_m = g * std::tan(max_tilt) / kp;  // the error whose tilt is exactly θ_max
  for (double e_x : {-50.0, -3.0, -at_limit_m, -1.0, -0.01, 0.25, 2.0, 0.999 * at_limit_m, 1.001 * at_limit_m, 5.0}) {
    const float error = static_cast<float>(e_x);
    fx.observation_of(0)[kPositionError + 0] = error;
    fx.step(fx.setup().policy_dt_s);
    const double f_x = -m * kp * static_cast<double>(error), f_z = m * g;
    const double tilt = std::min(std::atan2(std::abs(f_x), f_z), max_tilt);
    EXPECT_NEAR(fx.action[2], k_att * std::copysign(std::sin(tilt), f_x) / max_rate, 1e-6) << "e_x = " << e_x;
    EXPECT_NEAR(fx.action[1], 0.0, 1e-7);
  }
}

TEST(PositionHold, ActionsStayInsideTheUnitBox) {
  const Actions a = act([](float* o) {
    o[kPositionError + 0] = 100.0f;
    o[kPositionError + 1] = -100.0f;
    o[kPositionError + 2] = -100.0f;
    o[kVelocity + 0] = 50.0f;
  });
  for (double value : {a.thrust, a.rate_x, a.rate_y}) {
    EXPECT_GE(value, -1.0);
    EXPECT_LE(value, 1.0);
  }
  EXPECT_EQ(a.thrust, 1.0);
}

TEST(PositionHold, UpsideDownStillCommandsARecoveryRate) {
  const Actions a = act([](float* o) {
    const float r[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1};  // rolled by pi
    for (int i = 0; i < 9; ++i) o[kAttitude + i] = r[i];
  });
  EXPECT_GT(std::abs(a.rate_x) + std::abs(a.rate_y), 0.5);
}

TEST(PositionHold, ReadsOnlyTheNewestFrameAndIgnoresTheTrigger) {
  PluginFixture fx(position_hold_library(), 2);
  fx.setup().observation_size = 3 * RECOIL_OBS_FRAME_SIZE;  // H = 2
  fx.create();
  fx.reset_all();
  for (uint32_t env = 0; env < 2; ++env) fx.observation_of(env)[kPositionError] = 0.3f;
  float* history = fx.observation_of(1);
  for (uint32_t i = RECOIL_OBS_FRAME_SIZE; i < 3 * RECOIL_OBS_FRAME_SIZE; ++i) history[i] = 7.0f;
  history[kTrigger] = 1.0f;
  fx.step(0.01);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(fx.action[k], fx.action[3 + k]);
}

}  // namespace
