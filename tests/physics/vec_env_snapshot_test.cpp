// VecEnv::snapshot() and restore(): an environment restored from a snapshot
// continues exactly as the original does, byte for byte, with plugins that
// keep state and draw random numbers (recoil_impulse in the middle of a shot,
// the fixture trigger "stateful", rate_pid's integrators, the mlp policy),
// with observation history and noise; the target environment is built with
// another seed and thread count and has its own past, so whatever restore()
// missed would show. A snapshot of another model, a truncated or corrupt one
// is refused with a message and leaves the environment as it was. Also the
// episode clocks that training staggers.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "recoil/core/state_snapshot.hpp"
#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::EpisodeEnd;
using recoil::SnapshotError;
using recoil::VecEnv;

// Shots early and long (50 ms over 2 sub-steps of 5 ms per 10 ms policy
// step), episodes short (0.6 s) so that resets happen after the restore.
std::string stateful_scenario() {
  return "[scenario]\nenvs = 6\nthreads = 2\nseed = 7\n"
         "[timing]\npolicy_dt_s = 0.01\nphysics_substeps = 2\nepisode_steps = 60\n"
         "[observation]\nhistory_steps = 2\nposition_noise_m = 0.01\nvelocity_noise_m_s = 0.02\n"
         "attitude_noise = 0.003\nbody_rate_noise_rad_s = 0.01\n"
         "[initial]\nposition_m = [0.3, 0.3, 0.3]\nvelocity_m_s = [0.2, 0.2, 0.2]\n"
         "attitude_rad = [0.1, 0.1, 0.1]\nbody_rate_rad_s = [0.2, 0.2, 0.2]\n"
         "[shot]\nfire_time_min_s = 0.02\nfire_time_max_s = 0.1\nlead_time_s = 0.1\njitter_s = 0.02\n"
         "[disturbance]\nplugin = \"recoil_impulse\"\n"
         "[disturbance.config]\npeak_force_min_n = -120.0\npeak_force_max_n = -60.0\nduration_s = 0.05\n"
         "[trigger]\nplugin = \"stateful\"\n"
         "[controller]\nplugin = \"rate_pid\"\n"
         "[policy]\nplugin = \"position_hold\"\n";
}

#if RECOIL_TEST_HAS_MLP_PLUGIN  // the mlp plugin is built only with libtorch (RECOIL_WITH_TORCH)
// The shipped IT-Policy through the mlp plugin (H = 0), the pulse trigger.
std::string mlp_scenario() {
  return "[scenario]\nenvs = 5\nthreads = 2\nseed = 3\n"
         "[timing]\nepisode_steps = 40\n"
         "[observation]\nposition_noise_m = 0.01\nbody_rate_noise_rad_s = 0.01\n"
         "[initial]\nposition_m = [0.3, 0.3, 0.3]\nattitude_rad = [0.1, 0.1, 0.1]\n"
         "[shot]\nfire_time_min_s = 0.02\nfire_time_max_s = 0.1\nlead_time_s = 0.1\njitter_s = 0.02\n"
         "[disturbance]\nplugin = \"recoil_impulse\"\n"
         "[disturbance.config]\nduration_s = 0.05\npeak_force_min_n = -300.0\npeak_force_max_n = -200.0\n"
         "[trigger]\nplugin = \"pulse\"\n"
         "[controller]\nplugin = \"rate_pid\"\n"
         "[policy]\nplugin = \"mlp\"\n[policy.config]\nfile = \"" +
         recoil::test::source_path("scenarios/policies/it_policy.pt") + "\"\nthreads = 1\n";
}
#endif

recoil::Scenario scenario(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return recoil::parse_scenario(text, "vec_env_snapshot.toml", overrides);
}

void policy_step(VecEnv& env) {
  env.act();
  env.step();
}

bool mid_shot(const VecEnv& env, uint32_t e) {
  const auto& b = env.buffers();
  return b.time_s[e] > b.shot_time_s[e] + 0.005 && b.time_s[e] < b.shot_time_s[e] + 0.04;
}

// Steps `original` until env 0 is inside its shot, snapshots it, restores the
// snapshot into an environment of the same model built with another seed and
// one thread and stepped on its own first, then runs both `steps` more steps.
void expect_restored_continues_like_original(const std::string& text, uint32_t steps) {
  auto registry = recoil::test::registry();
  VecEnv original(scenario(text), registry);
  original.reset_all();
  for (int k = 0; k < 100 && !mid_shot(original, 0); ++k) policy_step(original);
  ASSERT_TRUE(mid_shot(original, 0)) << "env 0 never got inside its shot";
  const std::vector<uint8_t> saved = original.snapshot();

  VecEnv restored(scenario(text, {"scenario.seed=12345", "scenario.threads=1"}), registry);
  restored.reset_all();
  for (int k = 0; k < 9; ++k) policy_step(restored);
  ASSERT_NE(restored.snapshot(), saved) << "the target must start out different";
  restored.restore(saved);
  EXPECT_EQ(restored.snapshot(), saved) << "snapshot(restore(s)) must be s";

  uint32_t resets = 0;
  bool force_right_after_restore = false;
  const auto& a = original.buffers();
  const auto& b = restored.buffers();
  for (uint32_t k = 0; k < steps; ++k) {
    original.act();
    restored.act();
    ASSERT_EQ(a.action, b.action) << "step " << k;
    original.step();
    restored.step();
    if (k == 0) force_right_after_restore = a.step_force_body_n[0] != 0.0;
    ASSERT_EQ(a.observation, b.observation) << "step " << k;
    ASSERT_EQ(a.reward, b.reward) << "step " << k;
    ASSERT_EQ(a.position_m, b.position_m) << "step " << k;
    ASSERT_EQ(original.ended_episodes().size(), restored.ended_episodes().size()) << "step " << k;
    resets += static_cast<uint32_t>(original.ended_episodes().size());
  }
  EXPECT_TRUE(force_right_after_restore) << "the shot must still be acting after the restore";
  EXPECT_GT(resets, 0u) << "episodes must end (and restart) after the restore";
  EXPECT_EQ(restored.snapshot(), original.snapshot());
}

TEST(VecEnvSnapshot, RestoredMidShotContinuesByteForByteWithStatefulPluginsHistoryAndNoise) {
  expect_restored_continues_like_original(stateful_scenario(), 150);
}

#if RECOIL_TEST_HAS_MLP_PLUGIN
TEST(VecEnvSnapshot, RestoredMidShotContinuesByteForByteWithTheMlpPolicy) {
  expect_restored_continues_like_original(mlp_scenario(), 100);
}
#endif

TEST(VecEnvSnapshot, SnapshotRightAfterResetRestoresToo) {
  auto registry = recoil::test::registry();
  VecEnv original(scenario(stateful_scenario()), registry);
  original.reset_all();
  const std::vector<uint8_t> saved = original.snapshot();
  VecEnv restored(scenario(stateful_scenario(), {"scenario.seed=2"}), registry);
  restored.restore(saved);  // never reset: restore() alone sets everything
  for (int k = 0; k < 70; ++k) {
    policy_step(original);
    policy_step(restored);
  }
  EXPECT_EQ(restored.snapshot(), original.snapshot());
}

// Expects restore() to throw a SnapshotError whose message contains `phrase`,
// and the environment to be unchanged.
void expect_refused(VecEnv& target, const std::vector<uint8_t>& bytes, const std::string& phrase) {
  const std::vector<uint8_t> before = target.snapshot();
  try {
    target.restore(bytes);
    ADD_FAILURE() << "accepted; expected an error containing '" << phrase << "'";
  } catch (const SnapshotError& e) {
    EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
  }
  EXPECT_EQ(target.snapshot(), before) << "a refused snapshot must leave the environment as it was";
}

TEST(VecEnvSnapshot, RestoreIntoAnotherScenarioIsRefusedNamingTheDifference) {
  auto registry = recoil::test::registry();
  VecEnv original(scenario(stateful_scenario()), registry);
  original.reset_all();
  policy_step(original);
  const std::vector<uint8_t> saved = original.snapshot();

  struct Case {
    std::vector<std::string> overrides;
    std::string phrase;
  };
  const std::vector<Case> cases = {
      {{"trigger.plugin=pulse"}, "trigger.plugin: snapshot has stateful, this environment has pulse"},
      {{"airframe.mass_kg=3.2"}, "airframe.mass_kg: snapshot has 3.1, this environment has 3.2"},
      {{"scenario.envs=5"}, "num_envs: snapshot has 6, this environment has 5"},
      {{"observation.history_steps=1"}, "observation_size: snapshot has 57, this environment has 38"},
      {{"disturbance.config.duration_s=0.04"}, "disturbance.config.duration_s: snapshot has 0.05, this environment has 0.04"},
      {{"controller.plugin=hover_hold"}, "controller.plugin: snapshot has rate_pid, this environment has hover_hold"},
  };
  for (const Case& c : cases) {
    VecEnv other(scenario(stateful_scenario(), c.overrides), registry);
    other.reset_all();
    expect_refused(other, saved, "belongs to another environment model");
    expect_refused(other, saved, c.phrase);
  }
  // What does not change what a state means is not part of the model.
  VecEnv same_model(scenario(stateful_scenario() + "[train]\nepochs = 89\n[eval]\nepisodes = 3\n",
                             {"scenario.seed=99", "scenario.threads=1", "scenario.episodes=4", "scenario.name=\"other\""}),
                    registry);
  same_model.restore(saved);
  EXPECT_EQ(same_model.snapshot(), saved);
  // Built without its policy (as training does) is another model too.
  VecEnv no_policy(scenario(stateful_scenario()), registry, /*load_policy=*/false);
  no_policy.reset_all();
  expect_refused(no_policy, saved, "policy.plugin: snapshot has position_hold, this environment has (absent)");
}

TEST(VecEnvSnapshot, TruncatedCorruptOrForeignSnapshotsAreRefused) {
  auto registry = recoil::test::registry();
  VecEnv original(scenario(stateful_scenario()), registry);
  original.reset_all();
  policy_step(original);
  const std::vector<uint8_t> saved = original.snapshot();
  ASSERT_GT(saved.size(), 1000u);
  VecEnv target(scenario(stateful_scenario()), registry);
  target.reset_all();

  expect_refused(target, {}, "shorter than its 40-byte header");
  expect_refused(target, std::vector<uint8_t>(saved.begin(), saved.begin() + 20), "shorter than its 40-byte header");
  expect_refused(target, std::vector<uint8_t>(saved.begin(), saved.begin() + 40), "truncated state snapshot");
  expect_refused(target, std::vector<uint8_t>(saved.begin(), saved.end() - 1), "truncated state snapshot");
  std::vector<uint8_t> longer = saved;
  longer.push_back(0);
  expect_refused(target, longer, "1 bytes after its payload");
  std::vector<uint8_t> flipped = saved;
  flipped[saved.size() / 2] ^= 0x10;
  expect_refused(target, flipped, "corrupt state snapshot: its payload does not match its checksum");
  std::vector<uint8_t> magic = saved;
  magic[0] = 'X';
  expect_refused(target, magic, "not a recoil state snapshot");
  std::vector<uint8_t> version = saved;
  const uint32_t next_version = recoil::kSnapshotFormatVersion + 1;
  std::memcpy(version.data() + 8, &next_version, 4);
  expect_refused(target, version,
                 "format version " + std::to_string(next_version) + ", this build reads version " +
                     std::to_string(recoil::kSnapshotFormatVersion));
  std::vector<uint8_t> swapped = saved;
  std::swap(swapped[12], swapped[15]);
  expect_refused(target, swapped, "another byte order");
  const std::string text = "not a snapshot at all, but long enough to hold a header of forty bytes";
  expect_refused(target, std::vector<uint8_t>(text.begin(), text.end()), "not a recoil state snapshot");
}

TEST(VecEnvClocks, StaggeredClocksStartEpisodesPartWayAndEndThemOnTime) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario("[scenario]\nenvs = 3\nthreads = 1\n[timing]\nepisode_steps = 10\n[reward]\nmax_error_m = 100.0\n"
                      "[trigger]\nplugin = \"none\"\n[disturbance]\nplugin = \"none\"\n[policy]\nplugin = \"zero\"\n"),
             registry);
  env.reset_all();
  env.stagger_episode_clocks({0, 3, 9});
  const auto& b = env.buffers();
  EXPECT_EQ(b.step_in_episode, (std::vector<uint32_t>{0, 3, 9}));
  EXPECT_EQ(b.time_s, (std::vector<double>{0.0, 0.01 * 3, 0.01 * 9}));
  std::vector<uint32_t> ended_at(3, 0);
  for (uint32_t k = 1; k <= 10; ++k) {
    policy_step(env);
    for (const auto& episode : env.ended_episodes()) {
      EXPECT_EQ(episode.end, EpisodeEnd::time_limit);
      EXPECT_EQ(episode.steps, 10u) << "an episode started part-way still ends at episode_steps";
      if (!ended_at[episode.env]) ended_at[episode.env] = k;
    }
  }
  EXPECT_EQ(ended_at, (std::vector<uint32_t>{10, 7, 1}));

  EXPECT_THROW(env.stagger_episode_clocks({0, 1}), std::invalid_argument);
  EXPECT_THROW(env.stagger_episode_clocks({0, 10, 1}), std::invalid_argument);
}

}  // namespace

namespace {

// time_plugins() (`recoil bench`'s per-plugin costs) starts every call from the
// plugin state it found, so that each call does the loop's work: fifty calls
// leave the state one call leaves (the stateful scenario: rate_pid's
// integrators, recoil_impulse's draws, the fixture trigger's state).
TEST(VecEnvPluginTiming, EveryTimedCallStartsFromTheSameStateWhateverTheCount) {
  auto registry = recoil::test::registry();
  VecEnv once(scenario(stateful_scenario()), registry), fifty(scenario(stateful_scenario()), registry);
  for (VecEnv* env : {&once, &fifty}) {
    env->reset_all();
    for (int k = 0; k < 5; ++k) policy_step(*env);
  }
  ASSERT_EQ(once.snapshot(), fifty.snapshot());
  const auto costs = once.time_plugins(1);
  fifty.time_plugins(50);
  EXPECT_EQ(once.snapshot(), fifty.snapshot());
  ASSERT_EQ(costs.size(), 4u);  // disturbance, trigger, controller, policy
  for (const auto& cost : costs) {
    EXPECT_GT(cost.ns_per_env, 0.0) << cost.label;
    EXPECT_FALSE(cost.label.empty());
  }
  EXPECT_EQ(costs[2].label, "controller plugin 'rate_pid'");
}

}  // namespace
