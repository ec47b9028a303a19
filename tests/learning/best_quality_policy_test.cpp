// With quality checks on (train.quality_scenario), policy.pt is the best
// check's policy, not the last epoch's: fewest lost episodes, then the lowest
// mean p_x, the earlier epoch on a tie (best_quality_policy.hpp).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "evaluated_metric.hpp"
#include "learning_fixture.hpp"
#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/train_summary.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::learning {
namespace {

namespace fs = std::filesystem;

// What `recoil eval FILE --episodes N --policy X=policy` reports as mean p_x.
double evaluated_p_x(const std::string& scenario_file, const std::string& policy_file, uint32_t episodes) {
  return test::evaluated_mean(scenario_file, policy_file, episodes, &EpisodeMetrics::p_x);
}

void expect_same_policy(const std::string& a_file, const std::string& b_file) {
  const PolicyFile a = load_policy_file(a_file), b = load_policy_file(b_file);
  const std::vector<torch::Tensor> pa = a.actor->parameters(), pb = b.actor->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
  EXPECT_EQ(a.observation_mean, b.observation_mean);
  EXPECT_EQ(a.observation_variance, b.observation_variance);
}

TEST(BestQualityPolicy, ChecksOrderByLostEpisodesThenPxAndTiesKeepTheEarlier) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(better_quality({2, 0.05, 0}, {1, 0.06, 0}));
  EXPECT_FALSE(better_quality({2, 0.06, 0}, {1, 0.05, 0}));
  EXPECT_FALSE(better_quality({2, 0.05, 0}, {1, 0.05, 0}));  // a tie: the earlier stays
  EXPECT_TRUE(better_quality({2, 0.30, 0}, {1, 0.01, 1}));   // nothing lost beats any p_x with a loss
  EXPECT_TRUE(better_quality({2, 0.30, 1}, {1, 0.01, 3}));   // every check lost some: the fewest lost
  EXPECT_TRUE(better_quality({2, 0.30, 0}, {1, nan, 0}));    // a NaN p_x is the worst
  EXPECT_FALSE(better_quality({2, nan, 0}, {1, 0.30, 0}));
  // train.quality_max_aim_error_deg: with as few lost, on aim beats any p_x off aim; fewer lost still comes first.
  EXPECT_TRUE(better_quality({2, 0.30, 0, 2.0, false}, {1, 0.05, 0, 9.0, true}));
  EXPECT_FALSE(better_quality({2, 0.05, 0, 9.0, true}, {1, 0.30, 0, 2.0, false}));
  EXPECT_TRUE(better_quality({2, 0.05, 0, 9.0, true}, {1, 0.01, 1, 2.0, false}));
  EXPECT_TRUE(better_quality({2, 0.05, 0, 4.0, true}, {1, 0.06, 0, 9.0, true}));  // both off aim: p_x
  // train.quality_metric = "p_norm": ‖p‖ ranks, so a low p_x bought with height loses; lost and aim still come first.
  const QualityMetric norm = QualityMetric::p_norm;
  EXPECT_TRUE(better_quality({2, 0.08, 0, 2.0, false, 0.10}, {1, 0.05, 0, 2.0, false, 0.30}, norm));
  EXPECT_FALSE(better_quality({2, 0.08, 0, 2.0, false, 0.10}, {1, 0.05, 0, 2.0, false, 0.30}));
  EXPECT_TRUE(better_quality({2, 0.08, 0, 2.0, false, 0.50}, {1, 0.05, 1, 2.0, false, 0.10}, norm));
  EXPECT_TRUE(better_quality({2, 0.08, 0, 2.0, false, 0.50}, {1, 0.05, 0, 9.0, true, 0.10}, norm));
  EXPECT_TRUE(better_quality({2, 0.08, 0, 2.0, false, 0.50}, {1, 0.05, 0, 2.0, false, nan}, norm));
}

TEST(BestQualityPolicy, PolicyPtEqualsTheBestQualityChecksPolicyTensorForTensor) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  const std::string dir = test::scratch_folder("checked");
  const std::string quality = dir + "/quality.toml";
  std::ofstream(quality) << text << "[reward]\nmax_error_m = 20.0\n";
  constexpr uint32_t kEpochs = 6;
  options.out_dir = dir;
  const TrainSummary summary =
      train(test::learning_scenario(
                text,
                test::small_training({"train.epochs=" + std::to_string(kEpochs), "train.quality_scenario=" + quality,
                                      "train.quality_every=1", "train.quality_episodes=4"}),
                dir),
            registry, options);
  ASSERT_EQ(summary.epochs.size(), kEpochs);

  // The best check, by hand from the epochs' reports.
  uint32_t best = 0;
  for (const EpochReport& r : summary.epochs) {
    ASSERT_EQ(r.quality_lost, 0) << "epoch " << r.epoch;
    if (best == 0 || r.quality_p_x_m < summary.epochs[best - 1].quality_p_x_m) best = r.epoch;
  }
  ASSERT_NE(best, kEpochs) << "this training's best check is its last: the test shows nothing";
  EXPECT_EQ(summary.shipped_quality_epoch, best);

  // Epoch `best`'s policy: the same training stopped there, without checks (they change no training).
  const std::string reference = test::scratch_folder("reference");
  options.out_dir = reference;
  train(test::learning_scenario(text, test::small_training({"train.epochs=" + std::to_string(best)}), reference),
        registry, options);
  expect_same_policy(dir + "/policy.pt", reference + "/policy.pt");
  EXPECT_EQ(evaluated_p_x(quality, dir + "/policy.pt", 4), summary.epochs[best - 1].quality_p_x_m);
  EXPECT_NE(load_policy_file(dir + "/policy.pt").description.trained_on.find("epoch " + std::to_string(best)),
            std::string::npos);

  // The record, the summary and `recoil train`'s lines name that epoch.
  const std::optional<QualityScore> record = read_best_quality_record(dir);
  ASSERT_TRUE(record.has_value());
  EXPECT_EQ(record->epoch, best);
  EXPECT_EQ(record->p_x_m, summary.epochs[best - 1].quality_p_x_m);
  const TrainingDigest digest = write_training_summary(
      read_train_config(test::learning_scenario(text, test::small_training({"train.quality_scenario=" + quality}), dir)),
      dir, {});
  EXPECT_EQ(digest.best_quality.value().epoch, best);
  EXPECT_EQ(digest.best_quality.value().p_x_m, record->p_x_m);
  const std::string line = describe_training(digest, "s.toml", dir);
  EXPECT_NE(line.find("policy.pt is the best quality check's policy: epoch " + std::to_string(best)),
            std::string::npos)
      << line;
  std::ifstream summary_md(dir + "/summary.md");
  const std::string markdown((std::istreambuf_iterator<char>(summary_md)), std::istreambuf_iterator<char>());
  EXPECT_NE(markdown.find("| shipped policy (policy.pt): the best quality check | epoch " + std::to_string(best)),
            std::string::npos)
      << markdown;
}

// A hand-made log in which every check lost episodes: the digest's best is the fewest lost, then the lowest p_x.
TEST(BestQualityPolicy, WhenEveryCheckLostEpisodesTheDigestPicksTheFewestLost) {
  const std::string dir = test::scratch_folder("log");
  std::ofstream(dir + "/train_log.csv") << "epoch,samples,wall_s,mean_return,kl,quality_p_x_m,quality_lost\n"
                                        << "1,10,1.5,0,0.01,0.02,3\n"
                                        << "2,20,3.0,0,0.01,0.09,1\n"
                                        << "3,30,4.5,0,0.01,0.07,1\n"   // the best: 1 lost, lower p_x
                                        << "4,40,6.0,0,0.01,0.07,1\n"   // a tie: the earlier stays
                                        << "5,50,7.5,0,0.01,0.01,2\n";
  const TrainingDigest d = digest_train_log(dir + "/train_log.csv", 0.016);
  EXPECT_EQ(d.best_quality.value().epoch, 3u);
  EXPECT_DOUBLE_EQ(d.best_quality.value().p_x_m, 0.07);
  EXPECT_EQ(d.best_quality.value().lost, 1u);
}

// The same with the aim column: a limit of 3° sends the lower p_x off aim,
// and an older log without the column ranks as before.
TEST(BestQualityPolicy, TheDigestRanksAChecksOffAimAfterThoseOnAimWithAsFewLost) {
  const std::string dir = test::scratch_folder("aim_log");
  std::ofstream(dir + "/train_log.csv")
      << "epoch,samples,wall_s,mean_return,kl,quality_p_x_m,quality_lost,quality_aim_error_deg\n"
      << "1,10,1.5,0,0.01,0.09,0,2.0\n"
      << "2,20,3.0,0,0.01,0.05,0,2.5\n"   // the best on aim
      << "3,30,4.5,0,0.01,0.03,0,7.0\n"   // lower p_x, off aim
      << "4,40,6.0,0,0.01,0.02,1,1.0\n";  // on aim, but one lost
  const TrainingDigest limited = digest_train_log(dir + "/train_log.csv", 0.016, {.max_aim_error_deg = 3.0});
  EXPECT_EQ(limited.best_quality.value().epoch, 2u);
  EXPECT_DOUBLE_EQ(limited.best_quality.value().aim_error_deg, 2.5);
  EXPECT_FALSE(limited.best_quality.value().off_aim);
  const TrainingDigest unlimited = digest_train_log(dir + "/train_log.csv", 0.016);
  EXPECT_EQ(unlimited.best_quality.value().epoch, 3u);
}

// train.quality_max_worst_aim_error_deg: a check whose worst episode is above
// the limit is off aim, however good its mean; the mean limit still applies.
TEST(BestQualityPolicy, TheDigestSendsACheckWithAWorstEpisodeAboveTheLimitOffAim) {
  const std::string dir = test::scratch_folder("worst_aim_log");
  std::ofstream(dir + "/train_log.csv")
      << "epoch,samples,wall_s,mean_return,kl,quality_p_x_m,quality_lost,quality_aim_error_deg,quality_p_norm_m,"
         "quality_worst_aim_error_deg\n"
      << "1,10,1.5,0,0.01,0.09,0,2.0,0.10,4.0\n"   // the best with both limits
      << "2,20,3.0,0,0.01,0.05,0,1.5,0.06,8.0\n"   // lower ‖p‖, one episode 8° off
      << "3,30,4.5,0,0.01,0.04,0,3.5,0.05,4.5\n";  // lowest ‖p‖, worst 4.5°, but off aim in the mean
  const CheckRanking both{.max_aim_error_deg = 3.0, .max_worst_aim_error_deg = 5.0, .metric = QualityMetric::p_norm};
  const TrainingDigest d = digest_train_log(dir + "/train_log.csv", 0.016, both);
  EXPECT_EQ(d.best_quality.value().epoch, 1u);
  EXPECT_DOUBLE_EQ(d.best_quality.value().worst_aim_error_deg, 4.0);
  EXPECT_FALSE(d.best_quality.value().off_aim);
  const CheckRanking mean_only{.max_aim_error_deg = 3.0, .metric = QualityMetric::p_norm};
  EXPECT_EQ(digest_train_log(dir + "/train_log.csv", 0.016, mean_only).best_quality.value().epoch, 2u);
  const CheckRanking worst_only{.max_worst_aim_error_deg = 5.0, .metric = QualityMetric::p_norm};
  EXPECT_EQ(digest_train_log(dir + "/train_log.csv", 0.016, worst_only).best_quality.value().epoch, 3u);
}

TEST(BestQualityPolicy, AnUnknownAimIsAboveNoLimit) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_off_aim(nan, nan, {.max_mean_deg = 3.0, .max_worst_deg = 5.0}));
  EXPECT_FALSE(is_off_aim(2.0, 6.0, {.max_mean_deg = 3.0}));
  EXPECT_TRUE(is_off_aim(2.0, 6.0, {.max_mean_deg = 3.0, .max_worst_deg = 5.0}));
  EXPECT_TRUE(is_off_aim(3.5, 4.0, {.max_mean_deg = 3.0, .max_worst_deg = 5.0}));
  EXPECT_FALSE(is_off_aim(3.0, 5.0, {.max_mean_deg = 3.0, .max_worst_deg = 5.0}));  // at the limit is on aim
}

// With ‖p‖ as the metric the digest ranks by the quality_p_norm_m column.
TEST(BestQualityPolicy, TheDigestRanksByPNormWhenThatIsTheMetric) {
  const std::string dir = test::scratch_folder("norm_log");
  std::ofstream(dir + "/train_log.csv")
      << "epoch,samples,wall_s,mean_return,kl,quality_p_x_m,quality_lost,quality_aim_error_deg,quality_p_norm_m\n"
      << "1,10,1.5,0,0.01,0.09,0,2.0,0.10\n"   // the lowest ‖p‖
      << "2,20,3.0,0,0.01,0.05,0,2.5,0.30\n";  // the lowest p_x, by climbing
  const CheckRanking by_norm{.max_aim_error_deg = 3.0, .metric = QualityMetric::p_norm};
  EXPECT_EQ(digest_train_log(dir + "/train_log.csv", 0.016, by_norm).best_quality.value().epoch, 1u);
  EXPECT_DOUBLE_EQ(digest_train_log(dir + "/train_log.csv", 0.016, by_norm).best_quality.value().p_norm_m,
                   0.10);
  EXPECT_EQ(digest_train_log(dir + "/train_log.csv", 0.016, {.max_aim_error_deg = 3.0}).best_quality.value().epoch, 2u);
}

// By hand: p_x 0.066 against 0.06 is 1.1, ‖p‖ 0.072 against 0.08 is 0.9, the
// worst aim 5.75° against 5° 1.15, the burst's 0.78 m against 0.6 m 1.3; the
// unset aim target and the condition without one do not count.
TEST(BestQualityPolicy, TheTargetRatioIsTheLargestMeasuredOverTargetAmongTheTargetsSet) {
  QualityScore check{10, 0.066, 0, 2.9, false, 0.072, 5.75};
  QualityTargets targets;
  targets.p_x_m = 0.06;
  targets.p_norm_m = 0.08;
  targets.worst_aim_error_deg = 5.0;
  EXPECT_DOUBLE_EQ(target_ratio(check, {}, targets).ratio, 1.15);
  EXPECT_EQ(target_ratio(check, {}, targets).binding, "worst aim");
  targets.condition_p_norm_m = {0.6, 0.0};
  const std::vector<std::string> conditions = {"disturbance.0.config.shots=3", "action.latency_steps=[2, 2]"};
  EXPECT_DOUBLE_EQ(target_ratio(check, {0.78, 9.0}, targets, conditions).ratio, 1.3);
  EXPECT_EQ(target_ratio(check, {0.78, 9.0}, targets, conditions).binding, "disturbance.0.config.shots=3");
  EXPECT_EQ(target_ratio(check, {0.78, 9.0}, targets).binding, "condition 1");  // no names given
  EXPECT_DOUBLE_EQ(target_ratio(check, {0.3, 9.0}, targets, conditions).ratio, 1.15);
  EXPECT_EQ(target_ratio(check, {0.3, 9.0}, targets, conditions).binding, "worst aim");
  EXPECT_EQ(target_ratio({10, 0.09, 0, 2.9, false, 0.072, 4.0}, {0.3, 9.0}, targets, conditions).binding, "p_x");
  // A targeted value that is unknown makes the ratio unknown; no target at all too.
  targets.aim_error_deg = 3.0;
  check.aim_error_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(target_ratio(check, {0.3, 9.0}, targets).ratio));
  EXPECT_EQ(target_ratio(check, {0.3, 9.0}, targets).binding, "");
  EXPECT_FALSE(QualityTargets{}.any());
  EXPECT_TRUE(std::isnan(target_ratio(check, {0.3, 9.0}, QualityTargets{}).ratio));
  QualityTargets only_a_condition;
  only_a_condition.condition_p_norm_m = {0.0, 0.5};
  EXPECT_TRUE(only_a_condition.any());
  EXPECT_DOUBLE_EQ(target_ratio(check, {0.3, 0.6}, only_a_condition).ratio, 1.2);
  EXPECT_EQ(target_ratio(check, {0.3, 0.6}, only_a_condition, conditions).binding, "action.latency_steps=[2, 2]");
}

// Ranked on the target ratio, the check that misses its worst target by least
// is the best, whatever its p_x; lost episodes and the aim limit still come first.
TEST(BestQualityPolicy, RankedOnTheTargetRatioTheCheckNearestToEveryTargetWins) {
  QualityScore low_p_x{10, 0.050, 0, 2.0, false, 0.060, 4.0, 1.40};  // the best p_x, the burst far off
  QualityScore balanced{20, 0.066, 0, 2.0, false, 0.072, 4.5, 1.10};
  EXPECT_TRUE(better_quality(balanced, low_p_x, QualityMetric::target_ratio));
  EXPECT_FALSE(better_quality(balanced, low_p_x, QualityMetric::p_x));
  QualityScore lost_one = balanced;
  lost_one.lost = 1;
  lost_one.target_ratio = 0.9;
  EXPECT_FALSE(better_quality(lost_one, low_p_x, QualityMetric::target_ratio));
  QualityScore unknown = balanced;
  unknown.target_ratio = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(better_quality(unknown, low_p_x, QualityMetric::target_ratio));
  EXPECT_TRUE(better_quality(low_p_x, unknown, QualityMetric::target_ratio));

  // The record keeps the ratio exactly, so a member's best check ranks after a resume as before it.
  const std::string dir = test::scratch_folder("ratio_record");
  BestQualityPolicy best(dir, 0, QualityMetric::target_ratio);
  std::ofstream(dir + "/checked.pt") << "policy";
  balanced.target_ratio = 1.0 / 3.0;
  ASSERT_TRUE(best.offer(balanced, dir + "/checked.pt"));
  const std::optional<QualityScore> read = read_best_quality_record(dir);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->target_ratio, 1.0 / 3.0);
  EXPECT_EQ(read->epoch, 20u);

  // The digest of a log ranks on its quality_target_ratio column the same way.
  std::ofstream(dir + "/train_log.csv")
      << "epoch,samples,wall_s,mean_return,kl,quality_p_x_m,quality_lost,quality_aim_error_deg,quality_p_norm_m,"
         "quality_worst_aim_error_deg,quality_target_ratio\n"
      << "10,10,1.5,0,0.01,0.050,0,2.0,0.060,4.0,1.40\n"
      << "20,20,3.0,0,0.01,0.066,0,2.0,0.072,4.5,1.10\n"
      << "30,30,4.5,0,0.01,0.070,0,2.0,0.075,4.5,1.20\n";
  const CheckRanking by_ratio{.metric = QualityMetric::target_ratio};
  EXPECT_EQ(digest_train_log(dir + "/train_log.csv", 0.016, by_ratio).best_quality.value().epoch, 20u);
  EXPECT_EQ(digest_train_log(dir + "/train_log.csv", 0.016, {}).best_quality.value().epoch, 10u);
}

}  // namespace
}  // namespace recoil::learning
