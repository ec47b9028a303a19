// Quality checks and the evaluation-based stop (train.quality_scenario,
// train.stop_at_p_x_m): a check is `recoil eval` of the epoch's policy, it
// changes nothing in the training, and the first check that meets the target
// ends the training with that policy shipped.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "evaluated_metric.hpp"
#include "learning_fixture.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/quality_checks.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/learning/train_summary.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::learning {
namespace {

namespace fs = std::filesystem;

// The checks' episodes: the training's hover with a wider error bound, so no
// episode of an untrained policy is lost and only p_x decides the stop.
std::string write_quality_scenario(const std::string& dir, const std::string& text) {
  const std::string file = dir + "/quality.toml";
  std::ofstream(file) << text << "[reward]\nmax_error_m = 20.0\n";
  return file;
}

// Every epoch's losses, KL and mean return are the same in both: the checks
// changed nothing in the training.
void expect_same_training(const TrainSummary& one, const TrainSummary& other) {
  ASSERT_EQ(one.epochs.size(), other.epochs.size());
  for (size_t i = 0; i < one.epochs.size(); ++i) {
    const EpochReport &a = one.epochs[i], &b = other.epochs[i];
    EXPECT_EQ(a.policy_loss, b.policy_loss) << "epoch " << i + 1;
    EXPECT_EQ(a.value_loss, b.value_loss) << "epoch " << i + 1;
    EXPECT_EQ(a.kl, b.kl) << "epoch " << i + 1;
    EXPECT_TRUE(a.mean_return == b.mean_return || (std::isnan(a.mean_return) && std::isnan(b.mean_return)))
        << "epoch " << i + 1 << ": " << a.mean_return << " against " << b.mean_return;
  }
}

// What `recoil eval FILE --episodes N --policy X=policy` reports as mean p_x.
double evaluated_p_x(const std::string& scenario_file, const std::string& policy_file, uint32_t episodes,
                     const std::vector<std::string>& policy_settings = {}) {
  return test::evaluated_mean(scenario_file, policy_file, episodes, &EpisodeMetrics::p_x, policy_settings);
}

TEST(QualityChecks, ReportWhatAnEvaluationOfThePolicyGivesAndChangeNoTraining) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;

  const std::string plain = test::scratch_folder("plain");
  options.out_dir = plain;
  const TrainSummary without =
      train(test::learning_scenario(text, test::small_training({"train.epochs=3"}), plain), registry, options);

  const std::string checked = test::scratch_folder("checked");
  const std::string quality = write_quality_scenario(checked, text);
  options.out_dir = checked;
  const TrainSummary with_checks =
      train(test::learning_scenario(text,
                                    test::small_training({"train.epochs=3", "train.quality_scenario=" + quality,
                                                          "train.quality_every=2", "train.quality_episodes=4"}),
                                    checked),
            registry, options);

  ASSERT_EQ(without.epochs.size(), 3u);
  expect_same_training(without, with_checks);
  for (const EpochReport& a : without.epochs) EXPECT_TRUE(std::isnan(a.quality_p_x_m));
  // Checks at epoch 2 (quality_every) and after the last, none at epoch 1.
  EXPECT_TRUE(std::isnan(with_checks.epochs[0].quality_p_x_m));
  EXPECT_EQ(with_checks.epochs[0].quality_lost, -1);
  EXPECT_TRUE(std::isfinite(with_checks.epochs[1].quality_p_x_m));
  EXPECT_EQ(with_checks.epochs[2].quality_lost, 0);
  EXPECT_EQ(with_checks.quality_met_epoch, 0u);  // no stop asked for
  // The last check flew the policy that was shipped: the same number as evaluating policy.pt.
  EXPECT_EQ(with_checks.epochs[2].quality_p_x_m, evaluated_p_x(quality, checked + "/policy.pt", 4));
  EXPECT_FALSE(fs::exists(checked + "/quality_check.pt"));  // the check's file is not left behind

  // The log carries both columns, and the digest finds the last check.
  const TrainingDigest digest = digest_train_log(checked + "/train_log.csv", 0.016);
  EXPECT_EQ(digest.quality_checks, 2u);
  EXPECT_EQ(digest.last_quality_epoch, 3u);
  EXPECT_NEAR(digest.last_quality_p_x_m, with_checks.epochs[2].quality_p_x_m, 1e-8);
}

TEST(QualityChecks, TheFirstCheckThatMeetsTheTargetEndsTheTrainingAndShipsItsPolicy) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string dir = test::scratch_folder("stop");
  const std::string quality = write_quality_scenario(dir, text);
  // Any p_x of these short hovers is below 100 m: the first check, at epoch 2, stops the training.
  const std::vector<std::string> overrides =
      test::small_training({"train.epochs=8", "train.quality_scenario=" + quality, "train.quality_every=2",
                            "train.quality_episodes=4", "train.stop_at_p_x_m=100"});
  options.out_dir = dir;
  const TrainSummary summary = train(test::learning_scenario(text, overrides, dir), registry, options);
  EXPECT_EQ(summary.quality_met_epoch, 2u);
  EXPECT_EQ(summary.epochs_completed, 2u);
  ASSERT_EQ(summary.epochs.size(), 2u);
  EXPECT_FALSE(summary.stopped);  // not a stop request: the training is complete
  ASSERT_TRUE(fs::exists(dir + "/policy.pt"));
  EXPECT_FALSE(fs::exists(dir + "/policy_unfinished.pt"));
  EXPECT_EQ(summary.epochs[1].quality_p_x_m, evaluated_p_x(quality, dir + "/policy.pt", 4));

  // The checkpoint knows: a resume has nothing left to do.
  options.resume = true;
  const TrainSummary resumed = train(test::learning_scenario(text, overrides, dir), registry, options);
  EXPECT_TRUE(resumed.epochs.empty());
  EXPECT_EQ(resumed.epochs_completed, 2u);
  EXPECT_EQ(resumed.quality_met_epoch, 2u);

  const TrainingDigest digest = digest_train_log(dir + "/train_log.csv", 0.016, {.stop_at_p_x_m = 100});
  EXPECT_EQ(digest.quality_met_epoch, 2u);
  EXPECT_EQ(digest.quality_met_wall_s, digest.wall_s);
  const std::string line = describe_training(digest, "s.toml", dir);
  EXPECT_NE(line.find("p_x <= 100 m first at epoch 2"), std::string::npos) << line;

  // A target no check meets: every epoch runs.
  const std::string never = test::scratch_folder("never");
  write_quality_scenario(never, text);
  options.resume = false;
  options.out_dir = never;
  const TrainSummary full =
      train(test::learning_scenario(
                text,
                test::small_training({"train.epochs=3", "train.quality_scenario=" + never + "/quality.toml",
                                      "train.quality_every=1", "train.quality_episodes=2", "train.stop_at_p_x_m=1e-9"}),
                never),
            registry, options);
  EXPECT_EQ(full.epochs_completed, 3u);
  EXPECT_EQ(full.quality_met_epoch, 0u);
}

// A policy with two history frames, trained under the pulse trigger, checked
// on a file without history or trigger: the check flies it as it was trained
// (what `recoil eval --policy-set` would give it), not as the file says.
// train.quality_conditions: each condition flies the same episodes, and its
// lost episodes count with the protocol's; p_x stays the protocol's.
TEST(QualityChecks, ConditionsAddTheirLostEpisodesAndLeaveTheProtocolsPx) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string dir = test::scratch_folder("conditions");
  const std::string quality = write_quality_scenario(dir, text);
  options.out_dir = dir;
  // A bound of a micrometre loses every episode at its first step; a bound of 30 m none.
  const TrainSummary summary = train(
      test::learning_scenario(text,
                              test::small_training({"train.epochs=2", "train.quality_scenario=" + quality, "train.quality_every=2",
                                    "train.quality_episodes=4",
                                    "train.quality_conditions=[\"reward.max_error_m=1e-6\", \"reward.max_error_m=30.0\"]"}),
                              dir),
      registry, options);
  ASSERT_EQ(summary.epochs.size(), 2u);
  EXPECT_EQ(summary.epochs[1].quality_lost, 4);  // the micrometre condition's 4, nothing else
  EXPECT_EQ(summary.epochs[1].quality_p_x_m, evaluated_p_x(quality, dir + "/policy.pt", 4));
}

double evaluated_aim_error_deg(const std::string& scenario_file, const std::string& policy_file, uint32_t episodes) {
  return test::evaluated_mean(scenario_file, policy_file, episodes, &EpisodeMetrics::aim_error_deg);
}
double evaluated_p_norm(const std::string& scenario_file, const std::string& policy_file, uint32_t episodes) {
  return test::evaluated_mean(scenario_file, policy_file, episodes, &EpisodeMetrics::p_norm);
}
// The largest aim error of the file's first `episodes` episodes, as `recoil eval` flies them.
double evaluated_worst_aim_error_deg(const std::string& scenario_file, const std::string& policy_file,
                                     uint32_t episodes) {
  double worst = 0;
  for (const EpisodeMetrics& e : test::evaluated_episodes(scenario_file, policy_file, episodes))
    worst = std::max(worst, e.aim_error_deg);
  return worst;
}

// train.quality_targets: the logged target ratio is the larger of the
// protocol's ‖p‖ against its target and the condition's against its own, each
// as an evaluation of the shipped policy on a file of its own gives it.
TEST(QualityChecks, TheTargetRatioIsTheWorstOfEachMeasuredNormAgainstItsTarget) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string dir = test::scratch_folder("target_ratio");
  const std::string quality = write_quality_scenario(dir, text);
  const std::string tight = dir + "/tight.toml";  // the condition as a file: episodes end 5 cm out
  std::ofstream(tight) << text << "[reward]\nmax_error_m = 0.05\n";
  options.out_dir = dir;
  const TrainSummary summary = train(
      test::learning_scenario(
          text,
          test::small_training({"train.epochs=2", "train.quality_scenario=" + quality, "train.quality_every=2",
                                "train.quality_episodes=4", "train.quality_conditions=[\"reward.max_error_m=0.05\"]",
                                "train.quality_metric=\"target_ratio\"", "train.quality_targets.p_norm_m=0.5",
                                "train.quality_targets.condition_p_norm_m=[0.01]"}),
          dir),
      registry, options);
  ASSERT_EQ(summary.epochs.size(), 2u);
  const double protocol = evaluated_p_norm(quality, dir + "/policy.pt", 4) / 0.5;
  const double condition = evaluated_p_norm(tight, dir + "/policy.pt", 4) / 0.01;
  EXPECT_NE(protocol, condition);
  EXPECT_NEAR(summary.epochs[1].quality_target_ratio, std::max(protocol, condition),
              1e-12 * std::max(protocol, condition));
  EXPECT_TRUE(std::isnan(summary.epochs[0].quality_target_ratio));  // no check at epoch 1
}

// train.quality_actor_average_epochs = 2: after each epoch's update the
// average moves half way to the actor, w̄_e = w̄_{e-1} + (w_e − w̄_{e-1}) / 2;
// the checks fly w̄ and the training (PPO's actor) is the same as without.
// One check, at the last epoch, so policy.pt is the average (or the actor) there.
TEST(QualityChecks, AnAveragedActorIsWhatTheChecksFlyAndTheTrainingStaysTheSame) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string root = test::scratch_folder("averaged");
  const std::string quality = write_quality_scenario(root, text);
  auto run = [&](const std::string& name, uint32_t epochs, double average_epochs, uint32_t stop_after = 0) {
    const std::string dir = root + "/" + name;
    const std::string e = std::to_string(epochs);
    options.out_dir = dir;
    options.stop_after_epoch = stop_after;
    options.resume = false;
    const Scenario scenario = test::learning_scenario(
        text,
        test::small_training({"train.epochs=" + e, "train.quality_scenario=" + quality, "train.quality_every=" + e,
                              "train.quality_episodes=4", "train.trim_hover=false",
                              "train.checkpoint_every=1",
                              "train.quality_actor_average_epochs=" + std::to_string(average_epochs)}),
        dir);
    TrainSummary summary = train(scenario, registry, options);
    if (stop_after != 0) {
      options.stop_after_epoch = 0;
      options.resume = true;
      summary = train(scenario, registry, options);
    }
    return summary;
  };
  const TrainSummary plain = run("plain", 3, 0);
  const TrainSummary averaged = run("averaged", 3, 2);
  run("averaged_2", 2, 2);
  run("resumed", 3, 2, /*stop_after=*/2);

  ASSERT_EQ(plain.epochs.size(), 3u);
  expect_same_training(plain, averaged);
  // The check flew another policy than the actor's.
  EXPECT_NE(plain.epochs[2].quality_p_x_m, averaged.epochs[2].quality_p_x_m);
  EXPECT_EQ(averaged.epochs[2].quality_p_x_m, evaluated_p_x(quality, root + "/averaged/policy.pt", 4));

  const PolicyFile actor_3 = load_policy_file(root + "/plain/policy.pt");
  const PolicyFile average_2 = load_policy_file(root + "/averaged_2/policy.pt");
  const PolicyFile average_3 = load_policy_file(root + "/averaged/policy.pt");
  const PolicyFile resumed_3 = load_policy_file(root + "/resumed/policy.pt");
  const auto w = actor_3.actor->parameters(), before = average_2.actor->parameters(),
             after = average_3.actor->parameters(), resumed = resumed_3.actor->parameters();
  ASSERT_EQ(w.size(), after.size());
  bool moved = false;
  for (size_t i = 0; i < w.size(); ++i) {
    const torch::Tensor expected = before[i] + 0.5 * (w[i] - before[i]);
    EXPECT_TRUE(torch::allclose(after[i], expected, 0.0, 1e-6)) << "parameter " << i;
    EXPECT_TRUE(torch::equal(after[i], resumed[i])) << "parameter " << i << ": the resume lost the average";
    moved = moved || !torch::equal(after[i], w[i]);
  }
  EXPECT_TRUE(moved) << "the average is the actor itself";
  EXPECT_EQ(average_3.observation_mean, actor_3.observation_mean);  // the same statistics: the training's
}

// train.quality_max_aim_error_deg: the log holds each check's mean aim error
// (what an evaluation of that policy gives), and with a limit between two
// checks' aims the shipped check is the one on aim, whatever their p_x.
TEST(QualityChecks, AnAimLimitShipsTheCheckOnAimAndTheLogHoldsEachChecksAim) {
  // 1.5 s episodes: the shot lands 0.5 s after its fire time (0.2-0.5 s), inside every episode.
  const std::string text = test::learning_scenario_text(16, 150, "recoil_impulse") + "[aim]\ndirection = [1.0, 0.0, 0.0]\n";
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  auto run = [&](const std::string& name, const std::vector<std::string>& more) {
    const std::string dir = test::scratch_folder(name);
    const std::string quality = write_quality_scenario(dir, text);
    std::vector<std::string> settings = {"train.epochs=2", "train.quality_scenario=" + quality,
                                         "train.quality_every=1", "train.quality_episodes=4"};
    settings.insert(settings.end(), more.begin(), more.end());
    options.out_dir = dir;
    return std::make_pair(train(test::learning_scenario(text, test::small_training(settings), dir), registry, options),
                          dir);
  };
  const auto [free, free_dir] = run("aim_free", {});
  ASSERT_EQ(free.epochs.size(), 2u);
  const double aim1 = free.epochs[0].quality_aim_error_deg, aim2 = free.epochs[1].quality_aim_error_deg;
  ASSERT_TRUE(std::isfinite(aim1) && std::isfinite(aim2));
  ASSERT_NE(aim1, aim2);
  // policy.pt is the best check's policy: an evaluation of it gives that check's aim.
  const std::optional<QualityScore> free_best = read_best_quality_record(free_dir);
  ASSERT_TRUE(free_best.has_value());
  EXPECT_FALSE(free_best->off_aim);
  EXPECT_DOUBLE_EQ(free.epochs[free_best->epoch - 1].quality_aim_error_deg,
                   evaluated_aim_error_deg(free_dir + "/quality.toml", free_dir + "/policy.pt", 4));

  // A limit just above the lower aim: the other check is off aim and ranks after it.
  const uint32_t on_aim_epoch = aim1 < aim2 ? 1 : 2;
  const double limit = std::min(aim1, aim2) + 0.5 * std::abs(aim1 - aim2);
  const auto [limited, limited_dir] = run("aim_limited", {"train.quality_max_aim_error_deg=" + std::to_string(limit)});
  EXPECT_EQ(limited.epochs[1].quality_aim_error_deg, aim2);  // checks change no training
  const std::optional<QualityScore> best = read_best_quality_record(limited_dir);
  ASSERT_TRUE(best.has_value());
  EXPECT_EQ(best->epoch, on_aim_epoch);
  EXPECT_FALSE(best->off_aim);
  EXPECT_DOUBLE_EQ(best->aim_error_deg, on_aim_epoch == 1 ? aim1 : aim2);

  // train.quality_max_worst_aim_error_deg: the log holds each check's worst
  // episode (what an evaluation gives, and at least the mean), and a limit
  // between the two checks' worst episodes ships the one below it.
  const double worst1 = free.epochs[0].quality_worst_aim_error_deg, worst2 = free.epochs[1].quality_worst_aim_error_deg;
  ASSERT_TRUE(std::isfinite(worst1) && std::isfinite(worst2));
  ASSERT_NE(worst1, worst2);
  EXPECT_GE(worst1, aim1);
  EXPECT_GE(worst2, aim2);
  EXPECT_DOUBLE_EQ(free.epochs[free_best->epoch - 1].quality_worst_aim_error_deg,
                   evaluated_worst_aim_error_deg(free_dir + "/quality.toml", free_dir + "/policy.pt", 4));
  EXPECT_DOUBLE_EQ(free_best->worst_aim_error_deg, free.epochs[free_best->epoch - 1].quality_worst_aim_error_deg);
  const uint32_t steady_epoch = worst1 < worst2 ? 1 : 2;
  const double worst_limit = std::min(worst1, worst2) + 0.5 * std::abs(worst1 - worst2);
  const auto [steady, steady_dir] =
      run("worst_aim_limited", {"train.quality_max_worst_aim_error_deg=" + std::to_string(worst_limit)});
  EXPECT_EQ(steady.epochs[1].quality_worst_aim_error_deg, worst2);  // checks change no training
  const std::optional<QualityScore> steady_best = read_best_quality_record(steady_dir);
  ASSERT_TRUE(steady_best.has_value());
  EXPECT_EQ(steady_best->epoch, steady_epoch);
  EXPECT_FALSE(steady_best->off_aim);
  EXPECT_LE(steady_best->worst_aim_error_deg, worst_limit);

  // train.quality_metric = "p_norm": the same checks (each row's ‖p‖ what an
  // evaluation of its policy gives), and the shipped one has the lowest ‖p‖.
  const auto [by_norm, by_norm_dir] = run("by_norm", {"train.quality_metric=\"p_norm\""});
  const double norm1 = by_norm.epochs[0].quality_p_norm_m, norm2 = by_norm.epochs[1].quality_p_norm_m;
  ASSERT_NE(norm1, norm2);
  EXPECT_EQ(by_norm.epochs[1].quality_p_x_m, free.epochs[1].quality_p_x_m);
  const std::optional<QualityScore> norm_best = read_best_quality_record(by_norm_dir);
  ASSERT_TRUE(norm_best.has_value());
  EXPECT_EQ(norm_best->epoch, norm1 < norm2 ? 1u : 2u);
  EXPECT_DOUBLE_EQ(norm_best->p_norm_m, std::min(norm1, norm2));
  EXPECT_DOUBLE_EQ(norm_best->p_norm_m, evaluated_p_norm(by_norm_dir + "/quality.toml", by_norm_dir + "/policy.pt", 4));
}

TEST(QualityChecks, FlyThePolicyWithItsTrainingsHistoryAndTrigger) {
  const std::string text = test::learning_scenario_text(16, 50, "recoil_impulse", "pulse");
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string dir = test::scratch_folder("history");
  const std::string quality = write_quality_scenario(dir, test::learning_scenario_text(16, 50));
  options.out_dir = dir;
  const TrainSummary summary = train(
      test::learning_scenario(text,
                              test::small_training({"train.epochs=1", "observation.history_steps=2",
                                                    "train.quality_scenario=" + quality, "train.quality_episodes=4"}),
                              dir),
      registry, options);
  ASSERT_EQ(summary.epochs.size(), 1u);
  EXPECT_EQ(summary.epochs[0].quality_p_x_m,
            evaluated_p_x(quality, dir + "/policy.pt", 4, {"observation.history_steps=2", "trigger.plugin=pulse"}));

  // A quality file of another policy rate: the check flies the training's world, its rate included.
  const std::string other = test::scratch_folder("other_rate");
  std::string slow = test::learning_scenario_text(16, 50);
  slow.replace(slow.find("[timing]\n"), 9, "[timing]\npolicy_dt_s = 0.02\n");
  std::ofstream(other + "/quality.toml") << slow;
  options.out_dir = other;
  train(test::learning_scenario(
            text, test::small_training({"train.epochs=1", "train.quality_scenario=" + other + "/quality.toml"}), other),
        registry, options);
  EXPECT_DOUBLE_EQ(load_scenario(other + "/quality_scenario.toml").timing.policy_dt_s, 0.01);
}

// The checks' schedule, their stop and the episodes they fly, without a training.
TEST(QualityChecks, AloneTheyFollowTheirScheduleTargetAndTheTrainingsSettings) {
  const std::string dir = test::scratch_folder("alone");
  const Scenario training = test::learning_scenario(
      test::learning_scenario_text(16, 50, "recoil_impulse", "pulse"),
      {"observation.history_steps=2", "action.max_body_rate_rad_s=5", "scenario.threads=3"}, dir);
  TrainConfig config;
  config.quality_scenario_path = write_quality_scenario(dir, test::learning_scenario_text(8, 50));
  config.quality_every = 10;
  config.quality_episodes = 6;
  config.quality_seed = 4242;
  config.stop_at_p_x_m = 0.05;
  PluginRegistry registry = test::test_registry();
  const QualityChecks checks(training, config, registry);
  EXPECT_TRUE(checks.due(10, false));
  EXPECT_TRUE(checks.due(20, false));
  EXPECT_FALSE(checks.due(15, false));
  EXPECT_TRUE(checks.due(15, true));  // the last epoch is always checked
  EXPECT_TRUE(checks.meets_stop_target({0, 0.05, 0}));
  EXPECT_FALSE(checks.meets_stop_target({0, 0.04, 1}));  // an episode lost
  EXPECT_FALSE(checks.meets_stop_target({0, 0.06, 0}));
  EXPECT_FALSE(checks.meets_stop_target({0, 0.04, 0, 9.0, true}));  // off aim
  EXPECT_FALSE(checks.best());  // none before the first check

  pipeline::PolicyChoice choice;
  choice.name = "X";
  choice.path = dir + "/policy.pt";
  const Scenario flown = checks.scenario_for(choice);
  EXPECT_EQ(flown.num_envs, 6u);
  EXPECT_EQ(flown.seed, 4242u);
  EXPECT_EQ(flown.threads, 3u);
  EXPECT_EQ(flown.observation.history_steps, 2u);
  EXPECT_EQ(flown.trigger.name_or_path, "pulse");
  EXPECT_EQ(flown.action.max_body_rate_rad_s, 5.0);
  EXPECT_EQ(flown.reward.max_error_m, 20.0);  // the quality file's own

  TrainConfig without_stop = config;
  without_stop.stop_at_p_x_m = 0;
  EXPECT_FALSE(QualityChecks(training, without_stop, registry).meets_stop_target({0, 0.0, 0}));
}

// A hand-made log: time to quality is the first check at or below the target
// with no episode lost, whatever comes after it.
TEST(QualityChecks, TimeToQualityIsTheFirstCheckBelowTheTargetWithNothingLost) {
  const std::string dir = test::scratch_folder("log");
  std::ofstream(dir + "/train_log.csv") << "epoch,samples,wall_s,mean_return,kl,quality_p_x_m,quality_lost\n"
                                        << "1,10,1.5,0,0.01,nan,nan\n"
                                        << "2,20,3.0,0,0.01,0.08,0\n"
                                        << "3,30,4.5,0,0.01,0.04,1\n"   // below, but one episode lost
                                        << "4,40,6.0,0,0.01,0.045,0\n"  // the first that counts
                                        << "5,50,7.5,0,0.01,0.03,0\n";
  const TrainingDigest d = digest_train_log(dir + "/train_log.csv", 0.016, {.stop_at_p_x_m = 0.05});
  EXPECT_EQ(d.quality_checks, 4u);
  EXPECT_EQ(d.quality_met_epoch, 4u);
  EXPECT_DOUBLE_EQ(d.quality_met_wall_s, 6.0);
  EXPECT_DOUBLE_EQ(d.quality_met_p_x_m, 0.045);
  EXPECT_EQ(d.last_quality_epoch, 5u);
  EXPECT_DOUBLE_EQ(d.last_quality_p_x_m, 0.03);
  const TrainingDigest unasked = digest_train_log(dir + "/train_log.csv", 0.016);
  EXPECT_EQ(unasked.quality_met_epoch, 0u);
}

TEST(QualityChecks, AStopWithoutChecksOrAMissingScenarioIsAnErrorWithItsLine) {
  const std::string text = test::learning_scenario_text(16, 50);
  const std::string dir = test::scratch_folder("bad");
  auto first_message = [&](const std::vector<std::string>& overrides) {
    try {
      read_train_config(test::learning_scenario(text, overrides, dir));
    } catch (const ScenarioError& e) {
      return e.messages().front();
    }
    return std::string("(no error)");
  };
  const std::string stop = first_message({"train.stop_at_p_x_m=0.05"});
  EXPECT_NE(stop.find("train.stop_at_p_x_m"), std::string::npos) << stop;
  EXPECT_NE(stop.find("quality_scenario"), std::string::npos) << stop;
  const std::string missing = first_message({"train.quality_scenario=no_such.toml"});
  EXPECT_NE(missing.find("train.quality_scenario"), std::string::npos) << missing;
  EXPECT_NE(missing.find("no such file"), std::string::npos) << missing;
  const std::string negative = first_message({"train.stop_at_p_x_m=-1"});
  EXPECT_NE(negative.find("train.stop_at_p_x_m"), std::string::npos) << negative;
  const std::string aim = first_message({"train.quality_max_aim_error_deg=3.0"});
  EXPECT_NE(aim.find("train.quality_max_aim_error_deg"), std::string::npos) << aim;
  EXPECT_NE(aim.find("quality_scenario"), std::string::npos) << aim;
  const std::string worst = first_message({"train.quality_max_worst_aim_error_deg=5.0"});
  EXPECT_NE(worst.find("train.quality_max_worst_aim_error_deg"), std::string::npos) << worst;
  EXPECT_NE(worst.find("quality_scenario"), std::string::npos) << worst;
  const std::string metric = first_message({"train.quality_metric=\"p_y\""});
  EXPECT_NE(metric.find("train.quality_metric"), std::string::npos) << metric;
  EXPECT_NE(metric.find("p_norm"), std::string::npos) << metric;
}

}  // namespace
}  // namespace recoil::learning

namespace recoil::learning {
namespace {

// The mean p_x of `policy_file` flown on `quality_file`'s episodes with `overrides` (recoil eval's numbers).
double p_x_in(const std::string& quality_file, const std::vector<std::string>& overrides, const std::string& policy_file,
              uint32_t episodes) {
  PluginRegistry registry = test::test_registry();
  const pipeline::ScenarioSource source(quality_file, overrides);
  pipeline::PolicyChoice choice;
  choice.name = "X";
  choice.path = policy_file;
  const PolicyEvaluation run = evaluate_policy(source.for_policy(choice, episodes), "X", {}, &registry);
  double sum = 0;
  for (const EpisodeMetrics& e : run.episodes) sum += e.p_x;
  return sum / static_cast<double>(run.episodes.size());
}

// The quality file holds its own world (the default 3.1 kg airframe, no
// cannon); a training of a 4.5 kg airframe with a recoil cannon checks its
// policy on the quality file's protocol in ITS world: the resolved quality
// scenario says 4.5 kg and recoil_impulse, and the check's p_x is what
// `recoil eval` gives in that world, not in the file's own.
TEST(QualityChecks, TheQualityCheckFliesTheTrainingsWorldNotItsFilesOwn) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string dir = test::scratch_folder("heavy");
  const std::string quality = write_quality_scenario(dir, text);
  options.out_dir = dir;
  const std::vector<std::string> heavy_world = {"airframe.mass_kg=4.5", "disturbance.plugin=recoil_impulse",
                                                "disturbance.config.duration_s=0.02"};
  std::vector<std::string> overrides = test::small_training(
      {"train.epochs=1", "train.quality_scenario=" + quality, "train.quality_every=1", "train.quality_episodes=4"});
  overrides.insert(overrides.end(), heavy_world.begin(), heavy_world.end());
  const TrainSummary summary = train(test::learning_scenario(text, overrides, dir), registry, options);
  ASSERT_EQ(summary.epochs.size(), 1u);

  const Scenario flown = load_scenario(dir + "/quality_scenario.toml");
  EXPECT_DOUBLE_EQ(flown.airframe.mass_kg, 4.5);
  EXPECT_EQ(flown.disturbance_names(), "recoil_impulse");
  EXPECT_DOUBLE_EQ(flown.disturbances.at(0).config["duration_s"].value_or(0.0), 0.02);  // the training's cannon
  EXPECT_EQ(flown.timing.episode_steps, 50u);   // the quality file's protocol
  EXPECT_DOUBLE_EQ(flown.reward.max_error_m, 20.0);
  EXPECT_EQ(flown.num_envs, 4u);                // quality_episodes, one environment each

  const double check_p_x = summary.epochs[0].quality_p_x_m;
  EXPECT_EQ(check_p_x, p_x_in(quality, heavy_world, dir + "/policy.pt", 4));
  EXPECT_NE(check_p_x, p_x_in(quality, {}, dir + "/policy.pt", 4)) << "the quality file's own world flies otherwise";
}

}  // namespace
}  // namespace recoil::learning
