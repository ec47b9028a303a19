// Episodes of the vector environment: the first-order rotor lag against its
// closed form, the reward of docs/model.md §4 computed by hand, termination beyond
// e_m with the crash penalty, the time limit with its final observation, and
// the automatic reset that follows. Test-only plugins as in vec_env_physics_test.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::EpisodeEnd;
using recoil::VecEnv;

recoil::Scenario scenario(const std::string& extra) {
  return recoil::parse_scenario(
      "[scenario]\nenvs = 3\nthreads = 1\n[trigger]\nplugin = \"none\"\n[policy]\nplugin = \"zero\"\n"
      "[disturbance]\nplugin = \"none\"\n" +
          extra,
      "vec_env_episode.toml");
}

TEST(VecEnvEpisode, RotorLagFollowsTheFirstOrderClosedForm) {
  // Rotors start at Ω_h; the controller holds 1.2 Ω_h. With time constant τ
  // and the command held, Ω(t) = Ω_c + (Ω_h − Ω_c) exp(−t/τ) exactly at every sub-step.
  const double tau_s = 0.05;
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[airframe]\nrotor_time_constant_s = 0.05\n[timing]\nphysics_substeps = 4\n"
                      "[controller]\nplugin = \"hover_hold\"\n[controller.config]\nspeed_scale = 1.2\n"
                      "[reward]\nmax_error_m = 1000.0\n"),
             registry);
  env.reset_all();
  const double hover = env.scenario().airframe.hover_rotor_speed_rad_s();
  const double command = 1.2 * hover;
  for (int k = 1; k <= 20; ++k) {
    env.act();
    env.step();
    const double t = 0.01 * k;
    const double expected = command + (hover - command) * std::exp(-t / tau_s);
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(env.buffers().rotor_speed_rad_s[r], expected, 1e-9 * hover) << "t = " << t;
  }
}

TEST(VecEnvEpisode, IdealRotorsReachTheCommandAtOnce) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[controller.config]\nspeed_scale = 1.2\n"
                      "[reward]\nmax_error_m = 1000.0\n"),
             registry);
  env.reset_all();
  env.act();
  env.step();
  EXPECT_DOUBLE_EQ(env.buffers().rotor_speed_rad_s[0], 1.2 * env.scenario().airframe.hover_rotor_speed_rad_s());
}

TEST(VecEnvEpisode, RewardIsTheSquaredProductOfPerAxisTermsMinusEffort) {
  // Random initial offsets; hovering rotors, zero action: r = (Π_j max(0, 1 − α|e_j|))².
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[initial]\nposition_m = [1.5, 0.5, 0.8]\n"
                      "[reward]\nalpha_per_m = 0.9\nmax_error_m = 100.0\n"),
             registry);
  env.reset_all();
  env.act();
  env.step();
  const auto& b = env.buffers();
  for (uint32_t e = 0; e < env.num_envs(); ++e) {
    double product = 1;
    for (int k = 0; k < 3; ++k) product *= std::max(0.0, 1.0 - 0.9 * std::abs(b.position_m[3 * e + k]));
    EXPECT_NEAR(b.reward[e], product * product, 1e-6) << "env " << e;
  }
}

TEST(VecEnvEpisode, EffortTermIsKuTimesSquaredNormOfTheAction) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[reward]\neffort_weight = 0.3\nmax_error_m = 100.0\n"),
             registry);
  env.reset_all();
  auto& b = env.buffers();
  for (uint32_t e = 0; e < env.num_envs(); ++e) {
    b.action[3 * e + 0] = 0.5f;
    b.action[3 * e + 1] = -0.2f;
    b.action[3 * e + 2] = 2.0f;  // clamped to 1
  }
  env.step();
  // At the set point with no offset r_e = 1 (to float precision of the position after one step).
  EXPECT_NEAR(b.reward[0], 1.0 - 0.3 * (0.25 + 0.04 + 1.0), 1e-6);
}

// The aim term of docs/model.md §4 by hand: the airframe hovers level with
// yaw 0 (hover_hold, no torque), so body x is world x and θ is the angle of
// aim.direction from world x; the shot lands at t = 0.01 s, the end of step 1.
std::string aim_scenario(const std::string& direction, const std::string& window_s = "0.0") {
  return "[controller]\nplugin = \"hover_hold\"\n[shot]\nfire_time_min_s = 0.0\nfire_time_max_s = 0.0\n"
         "lead_time_s = 0.01\njitter_s = 0.0\n[reward]\neffort_weight = 0.0\nmax_error_m = 100.0\naim_weight = 2.0\n"
         "aim_scale_rad = 0.25\naim_window_s = " + window_s + "\n[aim]\ndirection = " + direction + "\n";
}

std::vector<float> rewards_of_steps(const std::string& extra, int steps) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario(extra), registry);
  env.reset_all();
  std::vector<float> rewards;
  for (int k = 0; k < steps; ++k) {
    env.step();  // the zero policy's action: no effort
    rewards.push_back(env.buffers().reward[0]);
  }
  return rewards;
}

TEST(VecEnvEpisode, AimTermIsWeightTimesOneMinusAngleOverScaleOnTheStepOfTheShot) {
  // θ = atan(0.1) = 0.0996687 rad: 2 · (1 − 0.0996687 / 0.25) = 1.2026505.
  const auto above = rewards_of_steps(aim_scenario("[1.0, 0.0, 0.1]"), 3);
  EXPECT_NEAR(above[0], 1.0 + 2.0 * (1.0 - std::atan(0.1) / 0.25), 1e-5);
  EXPECT_NEAR(above[1], 1.0, 1e-5);  // the step ending at 0.02 s: 0.01 s from the shot, beyond Δt/2
  EXPECT_NEAR(above[2], 1.0, 1e-5);
  // 0.2 rad to the side: 2 · (1 − 0.8) = 0.4.
  EXPECT_NEAR(rewards_of_steps(aim_scenario("[0.9800665778, 0.1986693308, 0.0]"), 1)[0], 1.4, 1e-5);
  // Beyond the scale, and pointing away: nothing (not negative).
  EXPECT_NEAR(rewards_of_steps(aim_scenario("[1.0, 0.0, 1.0]"), 1)[0], 1.0, 1e-5);
  EXPECT_NEAR(rewards_of_steps(aim_scenario("[-1.0, 0.0, 0.0]"), 1)[0], 1.0, 1e-5);
}

TEST(VecEnvEpisode, AimWindowPaysTheStepsEndingWithinItOfTheShot) {
  // Window 0.015 s: the steps ending at 0.01 s and 0.02 s pay, 0.03 s does not.
  const auto r = rewards_of_steps(aim_scenario("[1.0, 0.0, 0.0]", "0.015"), 3);
  EXPECT_NEAR(r[0], 3.0, 1e-5);
  EXPECT_NEAR(r[1], 3.0, 1e-5);
  EXPECT_NEAR(r[2], 1.0, 1e-5);
}

TEST(VecEnvEpisode, AimTermIsOffByDefault) {
  const auto r = rewards_of_steps(
      "[controller]\nplugin = \"hover_hold\"\n[shot]\nfire_time_min_s = 0.0\nfire_time_max_s = 0.0\n"
      "lead_time_s = 0.01\njitter_s = 0.0\n[reward]\neffort_weight = 0.0\nmax_error_m = 100.0\n",
      1);
  EXPECT_NEAR(r[0], 1.0, 1e-5);
}

TEST(VecEnvEpisode, LeavingTheErrorBallEndsTheEpisodeWithTheCrashPenaltyAndResets) {
  // Rotors off: free fall, z_n = −g dt² n(n+1)/2 (semi-implicit Euler). With
  // e_m = 0.5 m the episode ends at the first n with |z_n| >= 0.5.
  const double g = 9.81, dt = 0.01, e_m = 0.5;
  int expected_steps = 1;
  while (g * dt * dt * expected_steps * (expected_steps + 1) / 2 < e_m) ++expected_steps;
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[controller.config]\nspeed_scale = 0.0\n"
                      "[reward]\nmax_error_m = 0.5\ncrash_penalty = 77.0\n"),
             registry);
  env.reset_all();
  for (int k = 1; k < expected_steps; ++k) {
    env.act();
    env.step();
    ASSERT_TRUE(env.ended_episodes().empty()) << "ended early at step " << k;
  }
  env.act();
  env.step();
  ASSERT_EQ(env.ended_episodes().size(), env.num_envs());
  const auto& ended = env.ended_episodes()[0];
  EXPECT_EQ(ended.end, EpisodeEnd::crashed);
  EXPECT_EQ(ended.steps, static_cast<uint32_t>(expected_steps));
  const auto& b = env.buffers();
  EXPECT_FLOAT_EQ(b.reward[0], -77.0f);
  EXPECT_EQ(b.ended[0], EpisodeEnd::crashed);
  // The final observation holds the state that crossed the boundary; the
  // environment itself has restarted at the set point.
  EXPECT_NEAR(b.final_observation[2], -g * dt * dt * expected_steps * (expected_steps + 1) / 2, 1e-6);  // observations are float
  EXPECT_EQ(b.step_in_episode[0], 0u);
  EXPECT_EQ(b.episode_index[0], 1u);
  EXPECT_EQ(b.time_s[0], 0.0);
  EXPECT_EQ(b.position_m[2], 0.0);
  EXPECT_EQ(b.observation[2], 0.0f);
}

TEST(VecEnvEpisode, TimeLimitEndsTheEpisodeAfterEpisodeStepsAndKeepsTheLastObservation) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[timing]\nepisode_steps = 7\n"
                      "[initial]\nposition_m = [0.3, 0.3, 0.3]\n[reward]\nmax_error_m = 100.0\n"),
             registry);
  env.reset_all();
  float x_before_last_step = 0;
  for (int k = 1; k <= 7; ++k) {
    x_before_last_step = env.buffers().observation[0];
    env.act();
    env.step();
    if (k < 7) {
      ASSERT_TRUE(env.ended_episodes().empty());
    }
  }
  ASSERT_EQ(env.ended_episodes().size(), env.num_envs());
  EXPECT_EQ(env.ended_episodes()[0].end, EpisodeEnd::time_limit);
  EXPECT_EQ(env.ended_episodes()[0].steps, 7u);
  // Hovering with thrust = weight and no rate: x does not move.
  EXPECT_FLOAT_EQ(env.buffers().final_observation[0], x_before_last_step);
  // Each environment draws a new initial state from its own stream.
  EXPECT_NE(env.buffers().observation[0], x_before_last_step);
}

TEST(VecEnvEpisode, HistoryFramesShiftByOneStepAndStartFilledWithTheFirstFrame) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[controller]\nplugin = \"hover_hold\"\n[controller.config]\nspeed_scale = 0.0\n"
                      "[observation]\nhistory_steps = 2\n[reward]\nmax_error_m = 100.0\n"),
             registry);
  ASSERT_EQ(env.observation_size(), 57u);
  env.reset_all();
  const auto& obs = env.buffers().observation;
  for (int f = 0; f < 3; ++f) EXPECT_EQ(obs[19 * f + 5], 0.0f);  // v_z of every frame at rest
  env.act();
  env.step();
  const float vz1 = obs[5];
  env.act();
  env.step();
  EXPECT_FLOAT_EQ(obs[5], static_cast<float>(-9.81 * 0.02));  // newest: after two steps of free fall
  EXPECT_EQ(obs[19 + 5], vz1);                                 // one step older
  EXPECT_EQ(obs[38 + 5], 0.0f);                                // two steps older: the start
}

// The SITL route steps at the physics rate and acts every physics_substeps
// steps; with history_every_steps = 3 the frames the policy reads at step 6
// are those of steps 6, 3 and 0 (free fall from rest: v_z = −g t), as a
// policy trained at a step three times as long read them.
TEST(VecEnvEpisode, HistoryFramesEverySoManyStepsAreThoseOfEveryThirdStep) {
  auto registry = recoil::test::registry();
  recoil::Scenario s = scenario("[controller]\nplugin = \"hover_hold\"\n[controller.config]\nspeed_scale = 0.0\n"
                                "[observation]\nhistory_steps = 2\n[reward]\nmax_error_m = 100.0\n");
  s.observation.history_every_steps = 3;
  VecEnv env(s, registry);
  env.reset_all();
  const auto& obs = env.buffers().observation;
  const double dt_s = env.scenario().timing.policy_dt_s;
  const auto fall_m_s = [&](int steps) { return static_cast<float>(-9.81 * dt_s * steps); };
  for (int step = 1; step <= 7; ++step) {
    env.act();
    env.step();
    EXPECT_FLOAT_EQ(obs[5], fall_m_s(step)) << "newest frame after step " << step;
    if (step == 6) {
      EXPECT_FLOAT_EQ(obs[19 + 5], fall_m_s(3));
      EXPECT_EQ(obs[38 + 5], 0.0f);
    }
  }
  // Step 7: step 6's frame is kept, and the oldest is step 3's.
  EXPECT_FLOAT_EQ(obs[19 + 5], fall_m_s(6));
  EXPECT_FLOAT_EQ(obs[38 + 5], fall_m_s(3));
}

#if RECOIL_TEST_HAS_MLP_PLUGIN  // the mlp plugin is built only with libtorch (RECOIL_WITH_TORCH)
// A trained policy refuses a step other than the one it was trained at. On
// the SITL route the environment steps at the physics rate (here 2.5 ms) and
// the policy acts every history_every_steps steps (4: 10 ms, it_policy.pt's
// step), so the policy must be told 10 ms, not the physics step: before, the
// route refused every trained policy with sub-steps.
TEST(VecEnvEpisode, APolicyActingEverySoManyStepsIsToldItsOwnStepSoATrainedPolicyFliesThere) {
  auto registry = recoil::test::registry();
  recoil::Scenario s = recoil::parse_scenario(
      "[scenario]\nenvs = 2\nthreads = 1\n[timing]\npolicy_dt_s = 0.0025\n"
      "[initial]\nposition_m = [0.3, 0.3, 0.3]\nvelocity_m_s = [0.5, 0.5, 0.5]\n[trigger]\nplugin = \"pulse\"\n"
      "[disturbance]\nplugin = \"none\"\n[policy]\nplugin = \"mlp\"\n[policy.config]\nfile = \"" +
          recoil::test::source_path("scenarios/policies/it_policy.pt") + "\"\nthreads = 1\n",
      "vec_env_episode.toml");
  try {
    VecEnv refused(s, registry, /*load_policy=*/true);
    FAIL() << "a policy trained at 10 ms flew at 2.5 ms";
  } catch (const recoil::PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("timing.policy_dt_s"), std::string::npos) << e.what();
  }
  s.observation.history_every_steps = 4;
  VecEnv env(s, registry, /*load_policy=*/true);
  env.reset_all();
  env.act();
  // The same start flown at the policy's own 10 ms: the same first action.
  recoil::Scenario own = s;
  own.timing.policy_dt_s = 0.01;
  own.observation.history_every_steps = 1;
  VecEnv reference(own, registry, /*load_policy=*/true);
  reference.reset_all();
  reference.act();
  EXPECT_EQ(env.buffers().observation, reference.buffers().observation);
  EXPECT_EQ(env.buffers().action, reference.buffers().action);
  EXPECT_NE(env.buffers().action, std::vector<float>(env.buffers().action.size(), 0.f));
}
#endif

}  // namespace
