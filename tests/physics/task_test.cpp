// The task (core/src/simulation/task.cpp) against hand computations: when an
// episode ends, and what a step earns.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recoil/core/task.hpp"

namespace {

using recoil::EpisodeEnd;

const double kZero[3] = {0, 0, 0};
constexpr double kIdentity[4] = {1, 0, 0, 0};

TEST(Task, AnEpisodeEndsLostAtTheErrorSphereAndOnlyThere) {
  recoil::RewardParams reward;  // e_m = 3 m
  const double inside[3] = {1.0, 2.0, 2.0 - 1e-9};  // ‖e_p‖ just under 3
  const double on[3] = {1.0, 2.0, 2.0};             // ‖e_p‖ = 3 exactly
  EXPECT_EQ(recoil::episode_end(inside, kZero, kZero, 10, 1000, reward), EpisodeEnd::running);
  EXPECT_EQ(recoil::episode_end(on, kZero, kZero, 10, 1000, reward), EpisodeEnd::crashed);
  // Lost beats the time limit on the last step.
  EXPECT_EQ(recoil::episode_end(on, kZero, kZero, 1000, 1000, reward), EpisodeEnd::crashed);
  EXPECT_EQ(recoil::episode_end(inside, kZero, kZero, 1000, 1000, reward), EpisodeEnd::time_limit);
}

// episode_end() skips its square roots well inside the bounds: around the
// margin (0.98 of each bound squared) and the bounds themselves it must say
// what the norms say.
TEST(Task, TheOutcomeIsTheNormsOnBothSidesOfTheShortcutsMargin) {
  recoil::RewardParams reward;  // e_m = 3 m
  const double direction[3] = {2.0 / 3.0, -1.0 / 3.0, 2.0 / 3.0};  // unit
  const auto norm = [](const double* x) { return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]); };
  int crashed = 0, running = 0, diverged = 0;
  for (double scale = 0.97; scale <= 1.01; scale += 1e-5) {
    double p[3], v[3], w[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = 3.0 * scale * direction[k];
      v[k] = 1e3 * scale * direction[k];
      w[k] = 1e4 * scale * direction[k];
    }
    const EpisodeEnd by_position = recoil::episode_end(p, kZero, kZero, 10, 1000, reward);
    EXPECT_EQ(by_position, norm(p) >= 3.0 ? EpisodeEnd::crashed : EpisodeEnd::running) << scale;
    (by_position == EpisodeEnd::crashed ? crashed : running) += 1;
    EXPECT_EQ(recoil::episode_end(kZero, v, kZero, 10, 1000, reward),
              norm(v) > 1e3 ? EpisodeEnd::diverged : EpisodeEnd::running) << scale;
    const EpisodeEnd by_rate = recoil::episode_end(kZero, kZero, w, 1000, 1000, reward);
    EXPECT_EQ(by_rate, norm(w) > 1e4 ? EpisodeEnd::diverged : EpisodeEnd::time_limit) << scale;
    diverged += by_rate == EpisodeEnd::diverged;
  }
  EXPECT_GT(crashed, 100);
  EXPECT_GT(running, 100);
  EXPECT_GT(diverged, 100);
}

TEST(Task, ARunawayOrNonFiniteStateIsDivergedWithItsReport) {
  recoil::RewardParams reward;
  const double fast[3] = {0, 0, 1001.0};  // > 1e3 m/s
  const double nan[3] = {std::numeric_limits<double>::quiet_NaN(), 0, 0};
  EXPECT_EQ(recoil::episode_end(kZero, fast, kZero, 1, 1000, reward), EpisodeEnd::diverged);
  EXPECT_EQ(recoil::episode_end(nan, kZero, kZero, 1, 1000, reward), EpisodeEnd::diverged);
  EXPECT_EQ(recoil::divergence_detail(kZero, fast, kZero), "|e_p| = 0 m, |v| = 1001 m/s, |w| = 0 rad/s");
}

TEST(Task, TheStepRewardIsTheProductOfAxisTermsSquaredMinusTheEffort) {
  recoil::RewardParams reward;  // α = 0.5 /m, k_u = 0.05, c = 50
  recoil::AimParams aim;
  const double p[3] = {0.2, -0.4, 1.0};
  const float a[3] = {0.5f, -0.5f, 0.0f};
  // r_e = (0.9 · 0.8 · 0.5)² = 0.1296; effort 0.5; r = 0.1296 − 0.025.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, p, a, kIdentity, inf, 0.01, reward, aim), 0.1046, 1e-12);
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::time_limit, p, a, kIdentity, inf, 0.01, reward, aim), 0.1046, 1e-12);
  EXPECT_EQ(recoil::step_reward(EpisodeEnd::crashed, p, a, kIdentity, inf, 0.01, reward, aim), -50.0);
  EXPECT_EQ(recoil::step_reward(EpisodeEnd::diverged, p, a, kIdentity, inf, 0.01, reward, aim), -50.0);
  // An axis beyond 1/α earns nothing at all.
  const double far[3] = {2.5, 0, 0};
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, far, a, kIdentity, inf, 0.01, reward, aim), -0.025, 1e-12);
}

TEST(Task, TheSquaredErrorTermSubtractsKeTimesTheSquaredDistance) {
  recoil::RewardParams reward;
  reward.squared_error_weight_per_m2 = 0.5;
  recoil::AimParams aim;
  const double p[3] = {0.2, -0.4, 1.0};  // ‖e_p‖² = 0.04 + 0.16 + 1 = 1.2
  const float a[3] = {0.5f, -0.5f, 0.0f};
  const double inf = std::numeric_limits<double>::infinity();
  // The paper's 0.1046 (above) minus 0.5 · 1.2.
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, p, a, kIdentity, inf, 0.01, reward, aim), 0.1046 - 0.6, 1e-12);
  const double far[3] = {2.5, 0, 0};  // beyond 1/α the paper's term is 0; this one keeps growing
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, far, a, kIdentity, inf, 0.01, reward, aim),
              -0.025 - 0.5 * 6.25, 1e-12);
  EXPECT_EQ(recoil::step_reward(EpisodeEnd::crashed, p, a, kIdentity, inf, 0.01, reward, aim), -50.0);
}

TEST(Task, TheSquaredErrorCapStopsTheTermGrowingPastItsDistance) {
  recoil::RewardParams reward;
  reward.squared_error_weight_per_m2 = 0.5;
  reward.squared_error_cap_m = 1.5;  // the term tops out at 0.5 · 2.25 = 1.125
  recoil::AimParams aim;
  const float a[3] = {0.5f, -0.5f, 0.0f};
  const double inf = std::numeric_limits<double>::infinity();
  const double inside[3] = {0.2, -0.4, 1.0};  // ‖e_p‖² = 1.2 < 2.25: as without the cap
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, inside, a, kIdentity, inf, 0.01, reward, aim), 0.1046 - 0.6, 1e-12);
  const double far[3] = {2.5, 0, 0};  // 6.25 > 2.25: r_e 0, effort 0.025, the capped 1.125
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, far, a, kIdentity, inf, 0.01, reward, aim), -0.025 - 1.125, 1e-12);
  const double farther[3] = {0, 4.0, -3.0};  // 25 m²: the same 1.125
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, farther, a, kIdentity, inf, 0.01, reward, aim), -0.025 - 1.125,
              1e-12);
}

TEST(Task, TheAimTermIsPaidOnlyNearTheShot) {
  recoil::RewardParams reward;
  reward.aim_weight = 2.0;  // θ_a = 0.25 rad
  recoil::AimParams aim;
  const double level[3] = {0, 0, 0};
  const float none[3] = {0, 0, 0};
  // Pitched by 0.1 rad about y: body x is 0.1 rad off world +x: 2 · (1 − 0.1/0.25) = 1.2.
  const double q[4] = {std::cos(0.05), 0, std::sin(0.05), 0};
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, level, none, q, 0.004, 0.01, reward, aim), 1.0 + 1.2, 1e-12);
  EXPECT_NEAR(recoil::step_reward(EpisodeEnd::running, level, none, q, 0.006, 0.01, reward, aim), 1.0, 1e-12);
}

TEST(Task, AnAimExponentOfTwoPaysLessNearTheAimAndNothingBeyondTheScale) {
  recoil::RewardParams reward;
  reward.aim_weight = 2.0;  // θ_a = 0.25 rad
  reward.aim_exponent = 2.0;
  recoil::AimParams aim;
  // 0.1 rad off: 2 · (1 − (0.1/0.25)²) = 1.68 (linear: 1.2); 0.2 rad off: 2 · (1 − 0.64) = 0.72 (linear: 0.4).
  const double q_0_1[4] = {std::cos(0.05), 0, std::sin(0.05), 0};
  const double q_0_2[4] = {std::cos(0.1), 0, std::sin(0.1), 0};
  const double q_0_3[4] = {std::cos(0.15), 0, std::sin(0.15), 0};
  EXPECT_NEAR(recoil::aim_reward(reward, aim, q_0_1, 0.0, 0.01), 1.68, 1e-12);
  EXPECT_NEAR(recoil::aim_reward(reward, aim, q_0_2, 0.0, 0.01), 0.72, 1e-12);
  EXPECT_EQ(recoil::aim_reward(reward, aim, q_0_3, 0.0, 0.01), 0.0);
  // Each further 0.1 rad costs more than the one before: 0.32 then 0.96 (linear: 0.8 each).
  const double q_level[4] = {1, 0, 0, 0};
  EXPECT_NEAR(recoil::aim_reward(reward, aim, q_level, 0.0, 0.01) - recoil::aim_reward(reward, aim, q_0_1, 0.0, 0.01),
              0.32, 1e-12);
  EXPECT_NEAR(recoil::aim_reward(reward, aim, q_0_1, 0.0, 0.01) - recoil::aim_reward(reward, aim, q_0_2, 0.0, 0.01),
              0.96, 1e-12);
}

}  // namespace
