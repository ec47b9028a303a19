// train.privileged_critic's facts (privileged_facts.hpp), checked against
// the episode a scenario draws, by hand: a shot fixed in time and size, a
// false alarm, a drawn airframe; a training with the privileged critic
// writes an ordinary policy file, the same for the same seed; and the facts
// help the critic predict the return.
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "learning_fixture.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/privileged_facts.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::learning {
namespace {

// Fired at 0.10 s, landing lead_time 0.2 s later (no jitter): at 0.30 s, a
// rectangular −500 N for 10 ms along body x (5 N s).
std::string fixed_shot_scenario() {
  return "[scenario]\nname = \"facts\"\nseed = 3\nthreads = 1\nenvs = 3\n"
         "[timing]\nepisode_steps = 100\n"
         "[shot]\nfire_time_min_s = 0.1\nfire_time_max_s = 0.1\nlead_time_s = 0.2\njitter_s = 0.0\n"
         "[disturbance]\nplugin = \"recoil_impulse\"\n"
         "[disturbance.config]\npeak_force_min_n = -500.0\npeak_force_max_n = -500.0\nduration_s = 0.01\nduration_jitter = 0.0\n"
         "[trigger]\nplugin = \"pulse\"\n[policy]\nplugin = \"position_hold\"\n";
}

std::vector<float> facts_of(const VecEnv& env, const Scenario& scenario, uint32_t e) {
  std::vector<float> f(kPrivilegedFactCount);
  write_privileged_facts(env.buffers(), scenario.airframe, e, f.data());
  return f;
}

TEST(PrivilegedFacts, FollowTheShotInTimeAndSize) {
  PluginRegistry registry = test::test_registry();
  const Scenario scenario = parse_scenario(fixed_shot_scenario(), "facts.toml");
  VecEnv env(scenario, registry, /*load_policy=*/true);
  env.reset_all();
  std::vector<float> f = facts_of(env, scenario, 1);
  EXPECT_NEAR(f[0], 0.30, 1e-6);  // time to the shot, s
  EXPECT_EQ(f[1], 0.0f);          // time since it
  EXPECT_EQ(f[2], 1.0f);          // a shot comes
  EXPECT_EQ(f[3], 1.0f);          // warned
  EXPECT_NEAR(f[4], 0.5, 1e-6);   // 5 N s / 10
  EXPECT_NEAR(f[5], 1.0, 1e-6);   // 10 ms / 0.01
  for (int k = 6; k <= 9; ++k) EXPECT_EQ(f[k], 0.0f) << "fact " << k << ": the nominal airframe, no latency";
  const double lag_keep = std::exp(-scenario.timing.physics_dt_s() / scenario.airframe.rotor_time_constant_s);
  EXPECT_NEAR(f[10], lag_keep, 1e-6);

  double force_sum = 0;  // Σ over steps of the mean force / 100 N: the impulse / (100 N · policy dt)
  for (int step = 1; step <= 40; ++step) {
    env.act();
    env.step();
    f = facts_of(env, scenario, 1);
    const double t = 0.01 * step;
    EXPECT_NEAR(f[0], std::max(0.0, 0.30 - t), 1e-6) << "t " << t;
    EXPECT_NEAR(f[1], std::max(0.0, t - 0.30), 1e-6) << "t " << t;
    force_sum += f[11];
    EXPECT_EQ(f[12], 0.0f);
    EXPECT_EQ(f[13], 0.0f);
  }
  EXPECT_NEAR(force_sum, -5.0 / (100.0 * 0.01), 1e-4);
}

TEST(PrivilegedFacts, AFalseAlarmHasNoShotAndAHeavierAirframeSaysSo) {
  PluginRegistry registry = test::test_registry();
  const Scenario scenario = parse_scenario(fixed_shot_scenario(), "facts.toml",
                                           {"shot.false_alarm_probability=1.0", "variation.mass_scale=[1.1, 1.1]",
                                            "variation.thrust_coefficient_scale=[0.9, 0.9]", "action.latency_steps=[2, 2]"});
  VecEnv env(scenario, registry, /*load_policy=*/true);
  env.reset_all();
  const std::vector<float> f = facts_of(env, scenario, 0);
  EXPECT_EQ(f[0], 1.0f);
  EXPECT_EQ(f[2], 0.0f);
  EXPECT_EQ(f[3], 1.0f);  // warned, but nothing comes
  EXPECT_EQ(f[4], 0.0f);
  EXPECT_EQ(f[5], 0.0f);
  EXPECT_NEAR(f[6], 1.0, 1e-5);   // (1.1 − 1) · 10
  EXPECT_NEAR(f[8], -1.0, 1e-5);  // (0.9 − 1) · 10
  EXPECT_EQ(f[9], 2.0f);
  double force_sum = 0;
  for (int step = 0; step < 60; ++step) {
    env.act();
    env.step();
    force_sum += std::abs(facts_of(env, scenario, 0)[11]);
  }
  EXPECT_EQ(force_sum, 0.0);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PrivilegedCritic, WritesAnOrdinaryPolicyFileTheSameForTheSameSeed) {
  const std::string text = test::learning_scenario_text(16, 50, "recoil_impulse", "pulse");
  PluginRegistry registry = test::test_registry();
  const std::vector<std::string> base = {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.threads=2",
                                         "train.epochs=4", "shot.false_alarm_probability=0.5"};
  TrainOptions options;
  options.progress = false;
  std::string policy[2];
  for (int run = 0; run < 2; ++run) {
    options.out_dir = test::scratch_folder("run");  // one folder: the policy file names its scenario file
    std::vector<std::string> overrides = base;
    overrides.push_back("train.privileged_critic=true");
    train(test::learning_scenario(text, overrides, options.out_dir), registry, options);
    const PolicyFile file = load_policy_file(options.out_dir + "/policy.pt");
    EXPECT_EQ(file.description.observation_size, 19u) << "the actor reads the observation only";
    policy[run] = read_bytes(options.out_dir + "/policy.pt");
  }
  EXPECT_EQ(policy[0], policy[1]) << "same seed, same policy";
}

// The facts say what the observation cannot: whether the warned shot comes,
// how large it is, what the real airframe is. With it_robust_from_scratch.pt's
// actor on its own training scenario and half the warnings false, a critic
// that reads them predicts the return better. Critic warm-up only, so both
// critics learn the values of the same actor. (Measured: value loss of the
// last 10 warm-up epochs 0.583 plain, 0.519 privileged.)
TEST(PrivilegedCritic, PredictsTheReturnBetterWhenHalfTheWarningsAreFalse) {
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string source = RECOIL_SOURCE_DIR;
  double late_value_loss[2];
  for (const bool privileged : {false, true}) {
    options.out_dir = test::scratch_folder(privileged ? "privileged" : "plain");
    const Scenario scenario = load_scenario(
        source + "/scenarios/train_it_robust.toml",
        {"scenario.envs=64", "train.threads=2", "train.epochs=31", "train.critic_warmup_epochs=30",
         "train.initial_policy=" + source + "/scenarios/policies/it_robust_from_scratch.pt", "train.initial_log_std=-1.8",
         "shot.false_alarm_probability=0.5", std::string("train.privileged_critic=") + (privileged ? "true" : "false")});
    const TrainSummary summary = train(scenario, registry, options);
    double sum = 0;
    for (size_t k = 20; k < 30; ++k) sum += summary.epochs[k].value_loss;
    late_value_loss[privileged] = sum / 10;
  }
  std::cout << "value loss, last 10 warm-up epochs: plain " << late_value_loss[0] << ", privileged " << late_value_loss[1]
            << "\n";
  // Facts all 0 (the critic input widened, nothing in it): 0.560, a ratio of 0.96.
  EXPECT_LT(late_value_loss[1], 0.93 * late_value_loss[0]);
}

}  // namespace
}  // namespace recoil::learning
