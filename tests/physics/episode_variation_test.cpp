// The per-episode faults and variations of docs/scenarios.md ([shot] faults,
// [variation], action.latency_steps): each draw's frequency within binomial
// bounds over 20 000 episodes, the same draws whatever the policy, the real
// airframe's effect by closed form (a heavier body under the nominal hover
// thrust falls at g (1 − 1/s)), the latency shifting the applied action by
// exactly k steps, and a snapshot taken with all of them on.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::VecEnv;

constexpr uint32_t kEpisodes = 20000;

recoil::Scenario scenario(const std::string& extra, uint32_t envs = 3, const std::string& policy = "zero") {
  return recoil::parse_scenario("[scenario]\nenvs = " + std::to_string(envs) +
                                    "\nthreads = 1\nseed = 7\n[trigger]\nplugin = \"none\"\n[policy]\nplugin = \"" +
                                    policy + "\"\n[disturbance]\nplugin = \"none\"\n[reward]\nmax_error_m = 1000.0\n" +
                                    extra,
                                "episode_variation.toml");
}

// |count − n p| within 5 standard deviations of a binomial count.
void expect_binomial(uint32_t count, uint32_t n, double p, const char* what) {
  const double sigma = std::sqrt(n * p * (1 - p));
  EXPECT_NEAR(count, n * p, 5 * sigma + 1e-9) << what << ": " << count << " of " << n << ", expected p = " << p;
}

TEST(EpisodeVariation, FaultFrequenciesAreWithinBinomialBounds) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[shot]\nfalse_alarm_probability = 0.2\nunannounced_probability = 0.3\nlead_error_s = [-0.1, 0.2]\n",
                      kEpisodes),
             registry);
  env.reset_all();
  const auto& b = env.buffers();
  uint32_t false_alarms = 0, unannounced = 0, normal = 0, lead_below_zero = 0;
  for (uint32_t e = 0; e < kEpisodes; ++e) {
    const bool warned = std::isfinite(b.fire_time_s[e]), shot = std::isfinite(b.shot_time_s[e]);
    ASSERT_TRUE(warned || shot) << "an episode with neither warning nor shot: the faults exclude each other";
    false_alarms += warned && !shot;
    unannounced += !warned && shot;
    if (warned && shot) {
      ++normal;
      // shot = fire + T_t − δ + lead_error, |δ| ≤ 0.05: the lead error is within [−0.1, 0.2] ± δ.
      const double lead_s = b.shot_time_s[e] - b.fire_time_s[e];
      EXPECT_GE(lead_s, 0.5 - 0.05 - 0.1 - 1e-12);
      EXPECT_LE(lead_s, 0.5 + 0.05 + 0.2 + 1e-12);
      lead_below_zero += lead_s < 0.5;
    }
  }
  expect_binomial(false_alarms, kEpisodes, 0.2, "false alarms");
  expect_binomial(unannounced, kEpisodes, 0.3, "unannounced shots");
  // lead − T_t = lead_error − δ: P(< 0) = P(U(−0.1, 0.2) < U(−0.05, 0.05)) = 1/3 by symmetry of δ
  // (the lead error is below 0 a third of the time and δ averages out).
  expect_binomial(lead_below_zero, normal, 1.0 / 3.0, "shorter leads than announced");
}

TEST(EpisodeVariation, AirframeAndLatencyDrawsCoverTheirRanges) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[variation]\nmass_scale = [0.85, 1.15]\ninertia_scale = [0.9, 1.1]\n"
                      "thrust_coefficient_scale = [0.95, 1.05]\nextra_rotor_time_constant_s = [0.0, 0.02]\n"
                      "[action]\nlatency_steps = [0, 2]\n",
                      kEpisodes),
             registry);
  env.reset_all();
  const auto& b = env.buffers();
  const auto& air = env.scenario().airframe;
  uint32_t heavy = 0, latency[3] = {0, 0, 0};
  for (uint32_t e = 0; e < kEpisodes; ++e) {
    const double mass_scale = b.mass_kg[e] / air.mass_kg;
    ASSERT_GE(mass_scale, 0.85);
    ASSERT_LE(mass_scale, 1.15);
    heavy += mass_scale > 1.0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(b.inertia_kg_m2[3 * e + k] / air.inertia_kg_m2[k], 0.9 - 1e-12);
      EXPECT_LE(b.inertia_kg_m2[3 * e + k] / air.inertia_kg_m2[k], 1.1 + 1e-12);
    }
    EXPECT_GE(b.thrust_coefficient[e] / air.thrust_coefficient, 0.95 - 1e-12);
    EXPECT_LE(b.thrust_coefficient[e] / air.thrust_coefficient, 1.05 + 1e-12);
    // keep = exp(−dt/τ), τ ∈ [0, 0.02]: keep ≤ exp(−0.01/0.02)
    EXPECT_LE(b.rotor_lag_keep[e], std::exp(-0.5) + 1e-12);
    ASSERT_LE(b.action_latency_steps[e], 2u);
    ++latency[b.action_latency_steps[e]];
  }
  expect_binomial(heavy, kEpisodes, 0.5, "heavier than nominal");
  for (uint32_t k = 0; k < 3; ++k) expect_binomial(latency[k], kEpisodes, 1.0 / 3.0, "latency k");
}

TEST(EpisodeVariation, TheSameSeedDrawsTheSameFaultsForEveryPolicyAndLeavesTheInitialStatesAlone) {
  const std::string faults =
      "[initial]\nposition_m = [0.5, 0.5, 0.5]\n[shot]\nfalse_alarm_probability = 0.3\nunannounced_probability = 0.3\n"
      "[variation]\nmass_scale = [0.8, 1.2]\n[action]\nlatency_steps = [0, 3]\n";
  auto registry = recoil::test::registry();
  VecEnv a(scenario(faults, 64, "zero"), registry);
  VecEnv b(scenario(faults, 64, "position_hold"), registry);
  VecEnv plain(scenario("[initial]\nposition_m = [0.5, 0.5, 0.5]\n", 64, "zero"), registry);
  for (VecEnv* env : {&a, &b, &plain}) env->reset_all();
  // Several episodes: the ended ones restart with the next draws of each stream.
  for (int episode = 0; episode < 3; ++episode) {
    EXPECT_EQ(a.buffers().shot_time_s, b.buffers().shot_time_s);
    EXPECT_EQ(a.buffers().fire_time_s, b.buffers().fire_time_s);
    EXPECT_EQ(a.buffers().mass_kg, b.buffers().mass_kg);
    EXPECT_EQ(a.buffers().action_latency_steps, b.buffers().action_latency_steps);
    // The faults' own stream: the initial states are those of the scenario without them.
    EXPECT_EQ(a.buffers().position_m, plain.buffers().position_m);
    for (VecEnv* env : {&a, &b, &plain}) env->reset_all();
  }
}

TEST(EpisodeVariation, AHeavierAirframeUnderTheNominalHoverThrustFallsAtTheClosedFormRate) {
  // hover_hold keeps the rotors at the nominal hover speed: thrust = m_nominal g.
  // Real mass s m: a_z = (m g − s m g) / (s m) = −g (1 − 1/s); weaker rotors
  // (c_f scaled by c): a_z = −g (1 − c).
  auto registry = recoil::test::registry();
  for (const auto& [extra, expected_factor] :
       std::vector<std::pair<std::string, double>>{{"mass_scale = [1.25, 1.25]\n", 1.0 - 1.0 / 1.25},
                                                  {"thrust_coefficient_scale = [0.9, 0.9]\n", 1.0 - 0.9}}) {
    VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[variation]\n" + extra), registry);
    env.reset_all();
    for (int k = 0; k < 10; ++k) {
      env.act();
      env.step();
    }
    const double g = env.scenario().airframe.gravity_m_s2;
    EXPECT_NEAR(env.buffers().velocity_m_s[2], -g * expected_factor * 0.1, 1e-9) << extra;
    // Between the exact ½ a t² and what an explicit step-by-step integrator gives, a dt² Σk (k = 1 … 10).
    const double a = g * expected_factor;
    EXPECT_LE(env.buffers().position_m[2], -0.5 * a * 0.01 + 1e-12) << extra;
    EXPECT_GE(env.buffers().position_m[2], -a * 1e-4 * 55 - 1e-12) << extra;
  }
}

TEST(EpisodeVariation, LatencyAppliesTheActionOfExactlyKStepsAgo) {
  for (uint32_t k : {0u, 1u, 2u, 3u}) {
    auto registry = recoil::test::registry();
    VecEnv env(scenario("[action]\nlatency_steps = [" + std::to_string(k) + ", " + std::to_string(k) + "]\n"), registry,
               /*load_policy=*/false);
    env.reset_all();
    const double max_thrust_n = env.scenario().action.max_collective_thrust_n;
    const double max_rate = env.scenario().action.max_body_rate_rad_s;
    auto action_at = [](int step) { return 0.01f * static_cast<float>(step + 1); };
    for (int step = 0; step < 12; ++step) {
      for (uint32_t e = 0; e < env.num_envs(); ++e) {
        env.buffers().action[3 * e + 0] = action_at(step);
        env.buffers().action[3 * e + 1] = -action_at(step);
        env.buffers().action[3 * e + 2] = 0.5f * action_at(step);
      }
      env.step();
      const int applied = step - static_cast<int>(k);
      const double a = applied >= 0 ? action_at(applied) : 0.0;  // before step k: the zero action
      EXPECT_DOUBLE_EQ(env.buffers().command[0], static_cast<float>(a) * max_thrust_n) << "k = " << k << ", step " << step;
      EXPECT_DOUBLE_EQ(env.buffers().command[1], static_cast<float>(-a) * max_rate) << "k = " << k << ", step " << step;
      EXPECT_DOUBLE_EQ(env.buffers().command[2], static_cast<float>(0.5 * a) * max_rate) << "k = " << k << ", step " << step;
    }
  }
}

TEST(EpisodeVariation, ASnapshotWithEveryDrawOnContinuesBitIdentically) {
  const std::string extra =
      "[controller]\nplugin = \"rate_pid\"\n[shot]\nfalse_alarm_probability = 0.3\nlead_error_s = [-0.1, 0.1]\n"
      "[variation]\nmass_scale = [0.85, 1.15]\ninertia_scale = [0.9, 1.1]\nthrust_coefficient_scale = [0.95, 1.05]\n"
      "extra_rotor_time_constant_s = [0.0, 0.02]\n[action]\nlatency_steps = [0, 2]\n[timing]\nepisode_steps = 40\n";
  auto registry = recoil::test::registry();
  VecEnv original(scenario(extra, 8, "position_hold"), registry);
  original.reset_all();
  for (int k = 0; k < 55; ++k) {  // past the first episodes' end: the second draws are in use
    original.act();
    original.step();
  }
  const std::vector<uint8_t> saved = original.snapshot();
  VecEnv copy(scenario(extra, 8, "position_hold"), registry);
  copy.reset_all();
  copy.restore(saved);
  for (int k = 0; k < 60; ++k) {
    for (VecEnv* env : {&original, &copy}) {
      env->act();
      env->step();
    }
    ASSERT_EQ(original.buffers().position_m, copy.buffers().position_m) << "step " << k;
    ASSERT_EQ(original.buffers().mass_kg, copy.buffers().mass_kg) << "step " << k;
  }
  EXPECT_EQ(original.snapshot(), copy.snapshot());
}

TEST(EpisodeVariation, BadValuesAreFileLineErrors) {
  using recoil::test::any_contains;
  using recoil::test::parse_errors;
  EXPECT_TRUE(any_contains(parse_errors("[shot]\nfalse_alarm_probability = 1.5\n"),
                           {"t.toml:2", "shot.false_alarm_probability"}));
  EXPECT_TRUE(any_contains(parse_errors("[shot]\nunannounced_probability = -0.1\n"),
                           {"t.toml:2", "shot.unannounced_probability"}));
  EXPECT_TRUE(any_contains(parse_errors("[shot]\nfalse_alarm_probability = 0.6\nunannounced_probability = 0.6\n"),
                           {"t.toml:3", "must not exceed 1"}));
  EXPECT_TRUE(any_contains(parse_errors("[variation]\nmass_scale = [1.2, 0.8]\n"),
                           {"t.toml:2", "variation.mass_scale", "reversed range"}));
  EXPECT_TRUE(any_contains(parse_errors("[shot]\nlead_error_s = [0.2, -0.2]\n"), {"t.toml:2", "reversed range"}));
  EXPECT_TRUE(any_contains(parse_errors("[shot]\nlead_error_s = [-0.5, 0.0]\n"), {"t.toml:2", "before the warning"}));
  EXPECT_TRUE(any_contains(parse_errors("[variation]\nmass_scale = [1.0]\n"), {"t.toml:2", "2 numbers"}));
  EXPECT_TRUE(any_contains(parse_errors("[timing]\nepisode_steps = 50\n[action]\nlatency_steps = [0, 50]\n"),
                           {"t.toml:4", "action.latency_steps", "not shorter than the episode"}));
  EXPECT_TRUE(any_contains(parse_errors("[action]\nlatency_steps = [0, 1.5]\n"), {"t.toml:2", "whole policy steps"}));
  EXPECT_TRUE(any_contains(parse_errors("[variation]\nmass_scale = [1.0, 3.0]\nthrust_coefficient_scale = [0.5, 1.0]\n"),
                           {"t.toml:3", "cannot lift"}));
  EXPECT_TRUE(any_contains(parse_errors("[variation]\nmass_scal = [1.0, 1.1]\n"), {"t.toml:2", "mass_scale"}));
  // One mistake, one message: an out-of-range value is not also reported by the checks built on it.
  EXPECT_EQ(parse_errors("[shot]\nfalse_alarm_probability = 1.5\n").size(), 1u);
  EXPECT_EQ(parse_errors("[action]\nlatency_steps = [0, 5000]\n").size(), 1u);
}

}  // namespace
