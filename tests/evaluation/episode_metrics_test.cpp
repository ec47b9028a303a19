// Episode metrics against values computed by hand on synthetic trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recoil/pipeline/evaluation.hpp"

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

namespace {

// Body → world quaternion of a yaw ψ then pitch θ (ZYX, θ > 0 nose down: body x tilts towards −z).
std::array<double, 4> yaw_pitch(double yaw_rad, double pitch_rad) {
  const double cy = std::cos(yaw_rad / 2), sy = std::sin(yaw_rad / 2), cp = std::cos(pitch_rad / 2),
               sp = std::sin(pitch_rad / 2);
  return {cy * cp, -sy * sp, cy * sp, sy * cp};  // q_z(ψ) q_y(θ)
}

EpisodeTrace aim_trace(std::array<double, 4> q) {
  auto t = constant_trace(40, {0, 0, 0}, {0, 0, 0});
  t.attitude_wxyz.assign(40, q);
  t.fire_time_s = 0.0;
  t.shot_time_s = 0.105;  // lands in step 10
  return t;
}

constexpr double kDeg = 180.0 / M_PI;

TEST(AimMetrics, NoseDownPitchIsAnAimBelowTheTargetByThatAngle) {
  // Pitched 10° nose down at the set point: body x = (cos 10°, 0, −sin 10°).
  const auto m = recoil::episode_metrics(aim_trace(yaw_pitch(0, 10 / kDeg)));
  EXPECT_NEAR(m.aim_error_deg, 10.0, 1e-9);
  EXPECT_NEAR(m.aim_elevation_deg, -10.0, 1e-9);
  EXPECT_NEAR(m.aim_azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(m.miss_m, 10.0 * std::tan(10 / kDeg), 1e-9);  // 1.7633 m low at 10 m
  EXPECT_NEAR(m.pitch_at_shot_deg, 0.0, 1e-12);  // the trace's pitch column is its own (0 here)
}

TEST(AimMetrics, YawIsAzimuthAndItsCombinationWithPitchIsTheAngleBetweenTheVectors) {
  // Yaw 20° left, pitch 5° nose down: b = (cos5 cos20, cos5 sin20, −sin5), aim +x: cos θ = cos5 cos20.
  auto t = aim_trace(yaw_pitch(20 / kDeg, 5 / kDeg));
  const auto m = recoil::episode_metrics(t);
  EXPECT_NEAR(m.aim_error_deg, std::acos(std::cos(5 / kDeg) * std::cos(20 / kDeg)) * kDeg, 1e-9);
  EXPECT_NEAR(m.aim_elevation_deg, -5.0, 1e-9);
  EXPECT_NEAR(m.aim_azimuth_deg, 20.0, 1e-9);
  // The jet (10/(cos5 cos20)) b crosses x = 10 at y = 10 tan20, z = −10 tan5/cos20.
  EXPECT_NEAR(m.miss_m, std::hypot(10 * std::tan(20 / kDeg), 10 * std::tan(5 / kDeg) / std::cos(20 / kDeg)), 1e-9);
  // Against an aim 20° left of x and 10 m away, the same airframe is off by the pitch only.
  t.aim_direction = {std::cos(20 / kDeg), std::sin(20 / kDeg), 0};
  t.aim_target_distance_m = 4.0;
  const auto left = recoil::episode_metrics(t);
  EXPECT_NEAR(left.aim_error_deg, 5.0, 1e-9);
  EXPECT_NEAR(left.aim_azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(left.miss_m, 4.0 * std::tan(5 / kDeg), 1e-9);
}

TEST(AimMetrics, AzimuthWrapsAroundTheBack) {
  // Aim at 170°, body x at −170°: 20° apart, counter-clockwise of the aim.
  auto t = aim_trace(yaw_pitch(-170 / kDeg, 0));
  t.aim_direction = {std::cos(170 / kDeg), std::sin(170 / kDeg), 0};
  const auto m = recoil::episode_metrics(t);
  EXPECT_NEAR(m.aim_azimuth_deg, 20.0, 1e-9);
  EXPECT_NEAR(m.aim_error_deg, 20.0, 1e-9);
}

TEST(AimMetrics, MissCountsThePositionOffTheAimLine) {
  // Level, aimed true, but 0.3 m left and 0.4 m up of the set point, 1 m behind
  // it: the jet passes 0.5 m from the target whatever the distance along the aim.
  auto t = aim_trace(yaw_pitch(0, 0));
  for (auto& p : t.position_m) p = {-1.0, 0.3, 0.4};
  const auto m = recoil::episode_metrics(t);
  EXPECT_NEAR(m.aim_error_deg, 0.0, 1e-12);
  EXPECT_NEAR(m.miss_m, 0.5, 1e-12);
  // Pitched 45° nose down from 1 m behind the set point at its height: the
  // jet falls 11 m over the 11 m to the target plane.
  auto down = aim_trace(yaw_pitch(0, 45 / kDeg));
  for (auto& p : down.position_m) p = {-1.0, 0.0, 0.0};
  EXPECT_NEAR(recoil::episode_metrics(down).miss_m, 11.0, 1e-9);
}

TEST(AimMetrics, AJetAwayFromTheTargetPlaneMissesByInfinity) {
  const auto m = recoil::episode_metrics(aim_trace(yaw_pitch(M_PI * 0.75, 0)));
  EXPECT_NEAR(m.aim_error_deg, 135.0, 1e-9);
  EXPECT_TRUE(std::isinf(m.miss_m));
}

TEST(AimMetrics, TheAttitudeIsInterpolatedToTheInstantOfTheShot) {
  // Pitch 0 at the start of step 10 (t = 0.10 s), 4° at its end (0.11 s): the
  // shot at 0.105 s meets 2° (slerp, uniform rotation rate), and a position moving
  // along y from 0 to 0.2 m meets 0.1 m.
  auto t = aim_trace(yaw_pitch(0, 0));
  for (size_t k = 11; k < t.attitude_wxyz.size(); ++k) {
    t.attitude_wxyz[k] = yaw_pitch(0, 4 / kDeg);
    t.position_m[k] = {0, 0.2, 0};
  }
  const auto m = recoil::episode_metrics(t);
  EXPECT_NEAR(m.aim_error_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.aim_elevation_deg, -2.0, 1e-9);
  // From (0, 0.1, 0) pitched 2° down: crosses x = 10 at z = −10 tan 2°.
  EXPECT_NEAR(m.miss_m, std::hypot(0.1, 10 * std::tan(2 / kDeg)), 1e-9);
}

TEST(AimMetrics, AnEpisodeWithoutAShotOrLostBeforeItHasNoAim) {
  auto none = aim_trace(yaw_pitch(0, 0.2));
  none.fire_time_s = none.shot_time_s = std::numeric_limits<double>::infinity();
  const auto m = recoil::episode_metrics(none);
  EXPECT_TRUE(std::isnan(m.aim_error_deg) && std::isnan(m.aim_elevation_deg) && std::isnan(m.aim_azimuth_deg) &&
              std::isnan(m.miss_m));
  auto lost = aim_trace(yaw_pitch(0, 0.2));
  lost.shot_time_s = 0.5;  // step 50, after the 40 steps it flew
  lost.crashed = true;
  EXPECT_TRUE(std::isnan(recoil::episode_metrics(lost).aim_error_deg));
}

TEST(AimMetrics, MeansLeaveOutTheEpisodesWithoutAShot) {
  const auto s = recoil::spread_without_nan({2.0, NAN, 4.0});
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.0));
  EXPECT_TRUE(std::isnan(recoil::spread_without_nan({NAN, NAN}).mean));
  EXPECT_TRUE(std::isinf(recoil::spread_without_nan({1.0, INFINITY}).mean));
}

TEST(AimMetrics, TheWindowCurveIsOnTheGridOfTimeFromTheShot) {
  // Two episodes, shots at 0.1049 s and 0.2031 s; pitch 3° and 5° everywhere:
  // every grid time within ±0.05 s holds one sample of each, mean 4°, std sqrt(2).
  auto a = aim_trace(yaw_pitch(0, 3 / kDeg)), b = aim_trace(yaw_pitch(0, 5 / kDeg));
  a.shot_time_s = 0.1049;
  b.shot_time_s = 0.2031;
  const auto curve = recoil::aim_error_around_shot({a, b}, 0.05, 0.05);
  ASSERT_EQ(curve.time_from_shot_s.size(), 11u);
  EXPECT_NEAR(curve.time_from_shot_s.front(), -0.05, 1e-12);
  for (size_t k = 0; k < curve.mean_deg.size(); ++k) {
    EXPECT_NEAR(curve.mean_deg[k], 4.0, 1e-9);
    EXPECT_NEAR(curve.std_deg[k], std::sqrt(2.0), 1e-9);
    EXPECT_EQ(curve.episodes[k], 2u);
  }
}

// A false alarm (or shots = 0): nothing happened after a shot, so peak,
// recovery and pitch at the shot are NaN, not 0 m / 0 s / 0° (which read as a
// perfect recovery and a level airframe in the robustness tables).
TEST(EpisodeMetrics, AnEpisodeWithoutAShotHasNoPeakRecoveryOrPitchAtTheShot) {
  auto t = constant_trace(40, {0.3, 0, 0}, {0, 0, 0});
  t.pitch_rad.assign(40, 0.2);
  const auto m = recoil::episode_metrics(t);
  EXPECT_DOUBLE_EQ(m.p_x, 0.3);
  EXPECT_TRUE(std::isnan(m.peak_m));
  EXPECT_TRUE(std::isnan(m.recovery_s));
  EXPECT_TRUE(std::isnan(m.pitch_at_shot_deg));
  EXPECT_TRUE(std::isnan(m.aim_error_deg));
}

}  // namespace
