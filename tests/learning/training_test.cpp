// A short deterministic training: the mean return must rise, and the trained
// policy, flown through the `mlp` plugin, must hold position better than an
// untrained network of the same shape.
#include <cmath>
#include <iostream>
#include <numeric>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "mean_action.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/networks.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::learning {
namespace {

const std::vector<std::string> kShortTraining = {
    "train.hidden_sizes=[64, 64]", "train.minibatch_size=512", "train.epochs=60", "train.threads=2",
    "train.checkpoint_every=1000"};

struct FlightResult {
  double position_rmse_m;
  uint32_t crashes;
};

// Flies `policy_file` through the mlp plugin for one episode of every environment.
FlightResult fly(const std::string& text, const std::string& policy_file, const std::string& folder) {
  PluginRegistry registry = test::test_registry();
  const Scenario scenario = test::learning_scenario(
      text, {"policy.plugin=mlp", "policy.config.file=" + policy_file, "scenario.seed=77"}, folder);
  VecEnv env(scenario, registry, /*load_policy=*/true);
  env.reset_all();
  double squared_m2 = 0;
  uint64_t samples = 0;
  FlightResult result{0, 0};
  for (uint32_t step = 0; step < scenario.timing.episode_steps; ++step) {
    env.act();
    env.step();
    for (uint32_t e = 0; e < env.num_envs(); ++e) {
      for (int k = 0; k < 3; ++k) squared_m2 += std::pow(env.buffers().position_m[3 * e + k], 2);
      ++samples;
    }
    for (const auto& ended : env.ended_episodes()) result.crashes += ended.end == EpisodeEnd::crashed;
  }
  result.position_rmse_m = std::sqrt(squared_m2 / samples);
  return result;
}

double mean_of(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }

TEST(Training, ReturnRisesAndTheTrainedPolicyHoversBetterThanAnUntrainedOne) {
  const std::string text = test::learning_scenario_text(64, 200);
  const std::string dir = test::scratch_folder("train");
  PluginRegistry registry = test::test_registry();
  const Scenario scenario = test::learning_scenario(text, kShortTraining, dir);
  TrainOptions options;
  options.out_dir = dir;
  options.progress = false;
  const TrainSummary summary = train(scenario, registry, options);
  ASSERT_EQ(summary.epochs.size(), 60u);

  std::vector<double> finite;
  for (const EpochReport& r : summary.epochs)
    if (std::isfinite(r.mean_return)) finite.push_back(r.mean_return);
  ASSERT_GE(finite.size(), 40u);
  const double early = mean_of({finite.begin(), finite.begin() + 5});
  const double late = mean_of({finite.end() - 5, finite.end()});
  // An episode is 200 steps with a reward of at most 1 per step; the crash penalty is 50.
  EXPECT_GT(late, early + 60.0) << "early " << early << ", late " << late;

  // The untrained network: same shape, freshly initialised, identity normalisation.
  auto generator = at::make_generator<at::CPUGeneratorImpl>(1);
  ActorCritic untrained(19, 3, std::vector<int64_t>{64, 64}, Activation::elu, 0.0);
  untrained->initialize(generator);
  const PolicyFile trained = load_policy_file(dir + "/policy.pt");
  save_policy_file(dir + "/untrained.pt", trained.description, untrained->actor, std::vector<double>(19, 0.0),
                   std::vector<double>(19, 1.0));

  const FlightResult before = fly(text, dir + "/untrained.pt", dir);
  const FlightResult after = fly(text, dir + "/policy.pt", dir);
  EXPECT_LT(after.position_rmse_m, 0.8 * before.position_rmse_m)
      << "untrained " << before.position_rmse_m << " m, trained " << after.position_rmse_m << " m";
  EXPECT_LE(after.crashes, before.crashes);
}

TEST(Training, SameSeedGivesTheSameNumbers) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  std::vector<std::string> overrides = {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.epochs=3",
                                        "train.threads=2"};
  std::vector<double> losses[2];
  for (int run = 0; run < 2; ++run) {
    const std::string dir = test::scratch_folder("run" + std::to_string(run));
    TrainOptions options;
    options.out_dir = dir;
    options.progress = false;
    for (const EpochReport& r : train(test::learning_scenario(text, overrides, dir), registry, options).epochs)
      losses[run].insert(losses[run].end(), {r.policy_loss, r.value_loss, r.kl, r.learning_rate});
  }
  EXPECT_EQ(losses[0], losses[1]);
}

// train.learning_rate_anneal_from_epoch: the constant rate of epoch e is
// learning_rate · (1 − 0.9 (e − from) / (epochs − from)) beyond `from`, and
// the optimiser takes it: at a final scale of 0 the last update moves
// nothing (its KL is exactly 0), where the epoch before it moved the actor.
TEST(Training, AnAnnealedRateFallsLinearlyAfterItsEpochAndTheOptimiserTakesIt) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  const auto rates_and_kls = [&](const std::string& final_scale) {
    const std::string dir = test::scratch_folder("scale_" + final_scale);
    TrainOptions options;
    options.out_dir = dir;
    options.progress = false;
    const std::vector<std::string> overrides = {
        "train.hidden_sizes=[16]", "train.minibatch_size=128", "train.epochs=4", "train.threads=2",
        "train.learning_rate_schedule=constant", "train.learning_rate=1e-3", "train.learning_rate_anneal_from_epoch=2",
        "train.learning_rate_anneal_final_scale=" + final_scale};
    std::vector<std::pair<double, double>> out;
    for (const EpochReport& r : train(test::learning_scenario(text, overrides, dir), registry, options).epochs)
      out.emplace_back(r.learning_rate, r.kl);
    return out;
  };
  const auto annealed = rates_and_kls("0.1");
  ASSERT_EQ(annealed.size(), 4u);
  EXPECT_DOUBLE_EQ(annealed[0].first, 1e-3);
  EXPECT_DOUBLE_EQ(annealed[1].first, 1e-3);
  EXPECT_DOUBLE_EQ(annealed[2].first, 1e-3 * 0.55);
  EXPECT_DOUBLE_EQ(annealed[3].first, 1e-4);
  const auto to_zero = rates_and_kls("0");
  ASSERT_EQ(to_zero.size(), 4u);
  EXPECT_DOUBLE_EQ(to_zero[3].first, 0.0);
  EXPECT_GT(to_zero[2].second, 0.0);
  EXPECT_EQ(to_zero[3].second, 0.0);
}

// A policy file travels: it names the scenario it was trained on by its file
// name, not by where that file was on the training machine.
TEST(Training, ThePolicyFileNamesItsScenarioByFileNameOnly) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  const std::string dir = test::scratch_folder("where");  // absolute: /tmp/recoil_learning_tests/...
  TrainOptions options;
  options.out_dir = dir;
  options.progress = false;
  const Scenario scenario = test::learning_scenario(
      text, {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.epochs=1", "train.threads=2"}, dir);
  ASSERT_EQ(scenario.file.front(), '/');
  train(scenario, registry, options);
  const std::string trained_on = load_policy_file(dir + "/policy.pt").description.trained_on;
  EXPECT_NE(trained_on.find("(scenario_under_test.toml)"), std::string::npos) << trained_on;
  EXPECT_EQ(trained_on.find(dir), std::string::npos) << trained_on;
  EXPECT_EQ(trained_on.find('/'), std::string::npos) << trained_on;
}

// Fine-tunings start from a short training's policy (test::ShortTraining).
class FineTuning : public test::ShortTraining {};

// train.initial_policy + critic_warmup_epochs: during the warm-up the actor
// is the initial policy's, weight for weight, and its observation statistics
// are the file's; after it, the actor trains.
TEST_F(FineTuning, WarmupKeepsTheInitialActorThenTrainsIt) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  const std::vector<std::string> base = {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.threads=2",
                                         "train.checkpoint_every=1000"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), base.begin(), base.end());
    return more;
  };
  const std::string first = test::scratch_folder("first");
  TrainOptions options;
  options.progress = false;
  options.out_dir = first;
  train(test::learning_scenario(text, with({"train.epochs=2"}), first), registry, options);
  const PolicyFile initial = load_policy_file(first + "/policy.pt");

  // Two warm-up epochs of three: the policy written after epoch 2 is the initial one.
  const std::string tuned = test::scratch_folder("tuned");
  options.out_dir = tuned;
  options.stop_after_epoch = 2;
  const std::vector<std::string> fine = with({"train.epochs=3", "train.critic_warmup_epochs=2",
                                              "train.initial_policy=" + first + "/policy.pt"});
  const TrainSummary warm = train(test::learning_scenario(text, fine, tuned), registry, options);
  ASSERT_TRUE(warm.stopped);
  for (const EpochReport& r : warm.epochs) {
    EXPECT_EQ(r.kl, 0.0) << "epoch " << r.epoch;  // the actor did not move within the update either
    EXPECT_EQ(r.learning_rate, 1e-4) << "epoch " << r.epoch;  // the adaptive rule waits too
  }
  const PolicyFile after_warmup = load_policy_file(tuned + "/policy_unfinished.pt");
  const auto a = initial.actor->parameters(), b = after_warmup.actor->parameters();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "actor tensor " << i;
  // The statistics count as 1e6 rows: two epochs of 16 × 128 rows move the mean by < 1 % of the gap.
  for (size_t i = 0; i < initial.observation_mean.size(); ++i)
    EXPECT_NEAR(after_warmup.observation_mean[i], initial.observation_mean[i],
                0.01 * std::sqrt(initial.observation_variance[i]) + 1e-9)
        << "observation " << i;

  options.stop_after_epoch = 0;
  options.resume = true;
  train(test::learning_scenario(text, fine, tuned), registry, options);
  const PolicyFile trained = load_policy_file(tuned + "/policy.pt");
  bool moved = false;
  const auto c = trained.actor->parameters();
  for (size_t i = 0; i < a.size(); ++i) moved = moved || !torch::equal(a[i], c[i]);
  EXPECT_TRUE(moved) << "the third epoch should train the actor";
}

TEST_F(FineTuning, RefusesAPolicyOfAnotherNetworkOrAMissingFile) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  const std::string first = test::scratch_folder("first");
  TrainOptions options;
  options.progress = false;
  options.out_dir = first;
  train(test::learning_scenario(text, {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.epochs=1"}, first),
        registry, options);

  const std::string other = test::scratch_folder("other");
  options.out_dir = other;
  try {
    train(test::learning_scenario(text,
                                  {"train.hidden_sizes=[32]", "train.minibatch_size=128", "train.epochs=2",
                                   "train.initial_policy=" + first + "/policy.pt"},
                                  other),
          registry, options);
    FAIL() << "a 1 × 16 policy cannot start a 1 × 32 training";
  } catch (const TrainError& e) {
    EXPECT_NE(std::string(e.what()).find("another network"), std::string::npos) << e.what();
  }
  try {
    const Scenario s = test::learning_scenario(text, {"train.initial_policy=no_such.pt"}, other);
    read_train_config(s);
    FAIL() << "a missing initial policy must be an error";
  } catch (const ScenarioError& e) {
    const std::string m = e.messages().front();
    EXPECT_NE(m.find("train.initial_policy"), std::string::npos) << m;
    EXPECT_NE(m.find("no such file"), std::string::npos) << m;
  }
}

TEST_F(FineTuning, FrozenObservationStatisticsStayTheInitialPolicys) {
  const std::string first = train_into("first", {"train.epochs=1"});
  const PolicyFile initial = load_policy_file(first + "/policy.pt");

  // Another scenario (wider initial velocities): updated statistics would move.
  for (const bool update : {false, true}) {
    const std::string tuned =
        train_into(update ? "updated" : "frozen",
                   {"train.epochs=2", "initial.velocity_m_s=[2, 2, 2]", "train.initial_policy=" + first + "/policy.pt",
                    std::string("train.update_observation_statistics=") + (update ? "true" : "false")});
    const PolicyFile after = load_policy_file(tuned + "/policy.pt");
    if (update)
      EXPECT_NE(after.observation_variance, initial.observation_variance);
    else {
      EXPECT_EQ(after.observation_mean, initial.observation_mean);
      ASSERT_EQ(after.observation_variance.size(), initial.observation_variance.size());
      for (size_t i = 0; i < initial.observation_variance.size(); ++i)  // restored as count · variance: rounding only
        EXPECT_NEAR(after.observation_variance[i], initial.observation_variance[i],
                    1e-12 * initial.observation_variance[i])
            << "observation " << i;
    }
  }
}

// A fine-tuning whose learning rate is too small to move the actor, on
// another scenario (wider initial states), so that only the statistics
// move (slowly: the initial policy's count as 1e6 rows, these 3 short
// epochs add a few thousand): with compensate_statistics_updates the actor's mean action for
// observations inside the clip range is what the initial policy's was, to
// float rounding (measured ~1e-7 of the largest action); without it the same
// statistics change moves it (~1e-4).
TEST_F(FineTuning, CompensatedStatisticsUpdatesKeepTheActorsActions) {
  const std::string first = train_into("compensate_first", {"train.epochs=1"});
  const PolicyFile initial = load_policy_file(first + "/policy.pt");

  // Observations near the initial policy's own: its mean plus up to ±1.5 σ.
  const torch::Tensor raw = states_around(initial, 7, 64, 3.0);
  const torch::Tensor before = mean_action(initial, raw);

  for (const bool compensate : {true, false}) {
    const std::string tuned =
        train_into(compensate ? "compensated" : "uncompensated",
                   {"train.epochs=3", "initial.velocity_m_s=[2, 2, 2]", "initial.position_m=[2, 2, 2]",
                    "train.initial_policy=" + first + "/policy.pt", "train.learning_rate_schedule=constant",
                    "train.learning_rate=1e-12",
                    std::string("train.compensate_statistics_updates=") + (compensate ? "true" : "false")});
    const PolicyFile after = load_policy_file(tuned + "/policy.pt");
    ASSERT_NE(after.observation_variance, initial.observation_variance);  // the statistics did move
    const double moved = (mean_action(after, raw) - before).abs().max().item<double>();
    const double scale = before.abs().max().item<double>();
    std::cout << (compensate ? "compensated" : "uncompensated") << ": largest action change " << moved
              << " (largest action " << scale << ")\n";
    if (compensate)
      EXPECT_LT(moved, 2e-6 * scale) << "the compensated actor's actions moved";  // float rounding: ~1e-7
    else
      EXPECT_GT(moved, 2e-5 * scale) << "the statistics change should have moved the actions";  // ~1e-4
  }
}

// train.initial_observation_statistics: the initial actor starts on another
// file's statistics, its first layer compensated: the same actions inside the
// initial policy's range, and the other file's statistics in the result.
TEST_F(FineTuning, InitialObservationStatisticsKeepTheActorsActions) {
  const std::string first = train_into("first", {"train.epochs=1"});
  const PolicyFile initial = load_policy_file(first + "/policy.pt");
  const std::string wide =
      train_into("wide", {"train.epochs=1", "initial.position_m=[3, 3, 3]", "initial.velocity_m_s=[2, 2, 2]"});
  const PolicyFile wider = load_policy_file(wide + "/policy.pt");

  const torch::Tensor raw = states_around(initial, 17, 64, 3.0);
  options_.stop_after_epoch = 1;  // one epoch of critic warm-up: the actor as it started
  const std::string tuned =
      train_into("tuned", {"train.epochs=2", "train.critic_warmup_epochs=1",
                           "train.update_observation_statistics=false", "train.initial_policy=" + first + "/policy.pt",
                           "train.initial_observation_statistics=" + wide + "/policy.pt"});
  const PolicyFile started = load_policy_file(tuned + "/policy_unfinished.pt");
  for (size_t i = 0; i < wider.observation_mean.size(); ++i)
    EXPECT_NEAR(started.observation_mean[i], wider.observation_mean[i], 1e-12 + 1e-12 * std::abs(wider.observation_mean[i]))
        << "observation " << i;
  const torch::Tensor before = mean_action(initial, raw);
  const double moved = (mean_action(started, raw) - before).abs().max().item<double>();
  EXPECT_LT(moved, 2e-6 * before.abs().max().item<double>()) << "the compensated actor's actions moved";
  EXPECT_NE(started.observation_variance, initial.observation_variance);
}

// train.rescale_initial_policy_actions: a policy trained for ±3 rad/s and
// ±30 N starts a training for ±6 rad/s and ±45 N. Its output layer is scaled
// so it commands the same body rates and thrust in newtons and rad/s; without
// the key such a start is refused, and the key alone needs an initial policy.
TEST_F(FineTuning, RescaledInitialActionsCommandTheSameThrustAndRates) {
  const std::string first = train_into(
      "narrow_actions", {"train.epochs=2", "train.learning_rate_schedule=constant", "train.learning_rate=1e-2"});
  const PolicyFile initial = load_policy_file(first + "/policy.pt");
  ASSERT_EQ(initial.description.max_body_rate_rad_s, 3.0);
  ASSERT_EQ(initial.description.max_collective_thrust_n, 30.0);

  const std::vector<std::string> wider = {"action.max_body_rate_rad_s=6", "action.max_collective_thrust_n=45",
                                          "train.epochs=2", "train.critic_warmup_epochs=1",
                                          "train.update_observation_statistics=false",
                                          "train.initial_policy=" + first + "/policy.pt"};
  try {
    train_into("wide_actions", wider);
    FAIL() << "another action scaling must be refused without train.rescale_initial_policy_actions";
  } catch (const TrainError& e) {
    EXPECT_NE(std::string(e.what()).find("rescale_initial_policy_actions"), std::string::npos) << e.what();
  }
  options_.stop_after_epoch = 1;  // one epoch of critic warm-up: the actor as it started
  std::vector<std::string> fine = wider;
  fine.push_back("train.rescale_initial_policy_actions=true");
  const std::string tuned = train_into("wide_actions", fine);  // a fresh folder again
  const PolicyFile started = load_policy_file(tuned + "/policy_unfinished.pt");
  EXPECT_EQ(started.description.max_body_rate_rad_s, 6.0);

  const torch::Tensor raw = states_around(initial, 23, 64, 2.0);
  const torch::Tensor scale_before = torch::tensor({30.0f, 3.0f, 3.0f}), scale_after = torch::tensor({45.0f, 6.0f, 6.0f});
  const torch::Tensor before = mean_action(initial, raw) * scale_before;  // N, rad/s, rad/s
  const torch::Tensor after = mean_action(started, raw) * scale_after;
  ASSERT_GT(before.abs().max().item<double>(), 0.05) << "the initial actor should command something";
  EXPECT_LT((after - before).abs().max().item<double>(), 1e-5 * before.abs().max().item<double>())
      << "the rescaled actor commands other thrust or rates";
  EXPECT_GT((mean_action(started, raw) - mean_action(initial, raw)).abs().max().item<double>(), 0.01)
      << "the normalised actions should have changed";
  try {
    read_train_config(test::learning_scenario(text_, {"train.rescale_initial_policy_actions=true"}, tuned));
    FAIL() << "rescale_initial_policy_actions without an initial policy must be an error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(e.messages().front().find("needs train.initial_policy"), std::string::npos) << e.messages().front();
  }
}

TEST(MlpPlugin, RefusesAPolicyForAnotherObservationSize) {
  const std::string dir = test::scratch_folder("mlp");
  auto generator = at::make_generator<at::CPUGeneratorImpl>(1);
  Mlp actor(19, std::vector<int64_t>{8}, 3, Activation::elu);
  actor->initialize(generator, 1.0);
  PolicyDescription d;
  d.hidden_sizes = {8};
  d.max_collective_thrust_n = 30;
  d.max_body_rate_rad_s = 3;
  d.policy_dt_s = 0.01;
  save_policy_file(dir + "/policy.pt", d, actor, std::vector<double>(19, 0.0), std::vector<double>(19, 1.0));
  PluginRegistry registry = test::test_registry();
  const std::string text = test::learning_scenario_text(4, 10);
  const Scenario history = test::learning_scenario(
      text, {"policy.plugin=mlp", "policy.config.file=policy.pt", "observation.history_steps=10"}, dir);
  try {
    VecEnv env(history, registry, true);
    FAIL() << "expected the plugin to refuse the policy";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("observes 19 floats"), std::string::npos) << m;
    EXPECT_NE(m.find("gives 209"), std::string::npos) << m;
  }
  const Scenario scaled =
      test::learning_scenario(text, {"policy.plugin=mlp", "policy.config.file=policy.pt",
                                     "action.max_body_rate_rad_s=5.0"}, dir);
  // Another action scaling is flown, by the user's choice (recoil eval flies a
  // policy file with its own unless its own setting says otherwise, and warns).
  EXPECT_NO_THROW(VecEnv(scaled, registry, true));
  // The relative path resolves against the scenario's folder.
  const Scenario fine = test::learning_scenario(text, {"policy.plugin=mlp", "policy.config.file=policy.pt"}, dir);
  VecEnv env(fine, registry, true);
  env.reset_all();
  env.act();
  for (float a : env.buffers().action) EXPECT_LE(std::abs(a), 1.0f);
}

}  // namespace
}  // namespace recoil::learning
