// Episode metrics against values computed by hand on synthetic trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recoil/core/evaluation.hpp"

namespace {

using recoil::EpisodeTrace;

EpisodeTrace constant_trace(size_t steps, std::array<double, 3> e, std::array<double, 3> u) {
  EpisodeTrace t;
  t.dt_s = 0.01;
  t.position_m.assign(steps, e);
  t.action.assign(steps, u);
  t.pitch_rad.assign(steps, 0.0);
  t.trigger.assign(steps, 0.0);
  t.fire_time_s = t.shot_time_s = std::numeric_limits<double>::infinity();
  return t;
}

TEST(EpisodeMetrics, RmseOfAConstantErrorIsItsMagnitudeAndTheNormCombinesAxes) {
  const auto m = recoil::episode_metrics(constant_trace(100, {0.3, -0.4, 1.2}, {0, 0, 0}));
  EXPECT_DOUBLE_EQ(m.p_x, 0.3);
  EXPECT_DOUBLE_EQ(m.p_y, 0.4);
  EXPECT_DOUBLE_EQ(m.p_z, 1.2);
  EXPECT_DOUBLE_EQ(m.p_norm, 1.3);  // sqrt(0.09 + 0.16 + 1.44)
  EXPECT_EQ(m.steps, 100u);
}

TEST(EpisodeMetrics, RmseIsTheRootOfTheMeanSquareNotAMeanOfRoots) {
  // e_x = 0 for half the episode and 2 m for the other half: RMSE sqrt(2) (a
  // mean of |e| would give 1, the paper's printed sum of roots something else).
  auto t = constant_trace(4, {0, 0, 0}, {0, 0, 0});
  t.position_m[2][0] = t.position_m[3][0] = 2.0;
  EXPECT_DOUBLE_EQ(recoil::episode_metrics(t).p_x, std::sqrt(2.0));
}

TEST(EpisodeMetrics, EffortSumsTheNormOfTheNormalisedAction) {
  const auto m = recoil::episode_metrics(constant_trace(10, {0, 0, 0}, {0.6, 0.0, -0.8}));
  EXPECT_NEAR(m.effort, 10.0, 1e-12);  // |(0.6, 0, −0.8)| = 1 per step
}

TEST(EpisodeMetrics, PeakRecoveryAndPitchAtTheShot) {
  // Shot at t = 0.105 s lands in step 10; |e| rises to 0.5 m at step 12 and
  // is back within 0.1 m from step 20 on. Pitch at step 10 is 0.1 rad.
  auto t = constant_trace(40, {0, 0, 0}, {0, 0, 0});
  t.shot_time_s = 0.105;
  t.fire_time_s = 0.0;
  for (int k = 11; k < 20; ++k) t.position_m[k] = {-0.3, 0.0, 0.0};
  t.position_m[12] = {-0.3, 0.0, 0.4};
  t.position_m[20] = {-0.05, 0.0, 0.0};
  t.pitch_rad[10] = 0.1;
  const auto m = recoil::episode_metrics(t);
  EXPECT_DOUBLE_EQ(m.peak_m, 0.5);
  EXPECT_NEAR(m.recovery_s, 0.20 - 0.105, 1e-12);  // last outside at step 19: back at t = 0.20 s
  EXPECT_NEAR(m.pitch_at_shot_deg, 0.1 * 180.0 / M_PI, 1e-12);
}

TEST(EpisodeMetrics, NeverSettlingIsAnInfiniteRecoveryTime) {
  auto t = constant_trace(40, {0, 0, 0}, {0, 0, 0});
  t.shot_time_s = 0.1;
  for (int k = 15; k < 40; ++k) t.position_m[k] = {0.2, 0, 0};
  EXPECT_TRUE(std::isinf(recoil::episode_metrics(t).recovery_s));
}

TEST(EpisodeMetrics, StayingInsideTheBandIsZeroRecoveryTime) {
  auto t = constant_trace(40, {0.05, 0, 0}, {0, 0, 0});
  t.shot_time_s = 0.1;
  EXPECT_EQ(recoil::episode_metrics(t).recovery_s, 0.0);
}

TEST(EpisodeMetrics, AnEpisodeLostBeforeTheShotNeverRecovers) {
  // Lost at step 30 (t = 0.3 s) beyond e_m; the shot was due at 0.5 s. It is
  // "not settled" (inf), not a recovery time of 0 s.
  auto t = constant_trace(30, {0.0, 0, 0}, {0, 0, 0});
  t.position_m[29] = {3.2, 0, 0};
  t.fire_time_s = 0.0;
  t.shot_time_s = 0.5;
  t.crashed = true;
  const auto m = recoil::episode_metrics(t);
  EXPECT_TRUE(std::isinf(m.recovery_s)) << m.recovery_s;
  EXPECT_TRUE(m.crashed);
  // Without a shot due (shot disabled) a lost episode has not recovered either.
  t.shot_time_s = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isinf(recoil::episode_metrics(t).recovery_s));
}

TEST(EpisodeMetrics, AnEpisodeLostAfterTheShotNeverRecovers) {
  auto t = constant_trace(30, {0.0, 0, 0}, {0, 0, 0});
  t.shot_time_s = 0.1;
  for (int k = 12; k < 30; ++k) t.position_m[k] = {0.5 + 0.1 * k, 0, 0};
  t.crashed = true;
  EXPECT_TRUE(std::isinf(recoil::episode_metrics(t).recovery_s));
}

TEST(Spread, MeanAndSampleStandardDeviation) {
  const auto s = recoil::spread({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(5.0 / 3.0));
  EXPECT_EQ(recoil::spread({7.0}).std, 0.0);
}

TEST(Spread, FiniteSpreadLeavesOutTheNeverSettled) {
  const double inf = std::numeric_limits<double>::infinity();
  const auto s = recoil::finite_spread({1.0, inf, 3.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.0));
  EXPECT_EQ(recoil::finite_spread({inf, inf}).mean, inf);
  EXPECT_EQ(recoil::finite_spread({inf, inf}).std, 0.0);
}

}  // namespace
