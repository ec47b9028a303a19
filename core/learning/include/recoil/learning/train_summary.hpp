// What a training did, read back from its train_log.csv: written as
// summary.md beside it by `recoil train`, and printed.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {

inline constexpr uint32_t kFinalReturnEpochs = 20;  // "final return": the mean of the last this many epochs
inline constexpr double kKlSpikeFactor = 4.0;       // a KL spike: kl > this × train.kl_threshold

struct KlSpike {
  uint32_t epoch = 0;
  double kl = 0, return_at = 0, return_after = 0;  // mean return at that epoch and at the next one
};

struct TrainingDigest {
  uint32_t epochs = 0;
  uint64_t samples = 0;
  double wall_s = 0;
  double final_return = 0;  // mean of mean_return over the last kFinalReturnEpochs epochs that have one
  double last_return = 0;   // the last epoch's
  double best_eval_return = 0;  // over the evaluations (train.eval_every); NaN when none
  uint32_t best_eval_epoch = 0;
  double kl_threshold = 0;
  std::vector<KlSpike> kl_spikes;  // every spike, in epoch order
  double sim_s = 0, inference_s = 0, update_s = 0;  // summed over the epochs

  // Quality checks (train.quality_scenario): columns quality_p_x_m, quality_lost.
  uint32_t quality_checks = 0;
  uint32_t last_quality_epoch = 0;
  double last_quality_p_x_m = NAN;
  uint32_t last_quality_lost = 0;
  // The best check (best_quality_policy.hpp's order: fewest lost, then on
  // aim, then the ranking metric, the earlier on a tie): policy.pt is its
  // policy. nullopt: no check. Its NaN fields: the log has no such column.
  std::optional<QualityScore> best_quality;
  // Time to quality: the first check with p_x <= stop_at_p_x_m and no episode
  // lost (train.stop_at_p_x_m; 0 = none given), its epoch and wall_s. 0 / NaN: never.
  double stop_at_p_x_m = 0;
  uint32_t quality_met_epoch = 0;
  double quality_met_wall_s = NAN;
  double quality_met_p_x_m = NAN;
};

// For people, at the end of `recoil train`: epochs, samples, time, final
// return and KL spikes -> OUT/policy.pt; and the best evaluation, if any.
std::string describe_training(const TrainingDigest& digest, const std::string& scenario_file, const std::string& out_dir);

// How a log's checks are ranked and when one met the stop: a training's
// train.stop_at_p_x_m, train.quality_max_aim_error_deg and train.quality_metric.
struct CheckRanking {
  double stop_at_p_x_m = 0;      // > 0: also find the first check that met it (on aim, nothing lost)
  double max_aim_error_deg = 0;  // > 0: checks above it (column quality_aim_error_deg) are off aim
  double max_worst_aim_error_deg = 0;  // > 0: so are checks above it in quality_worst_aim_error_deg
  QualityMetric metric = QualityMetric::p_x;  // p_norm: column quality_p_norm_m
};

// Throws std::runtime_error naming the file for a missing or malformed log.
TrainingDigest digest_train_log(const std::string& train_log_csv, double kl_threshold, const CheckRanking& ranking = {});

// The summary as Markdown: the definitions, the numbers, the spikes.
std::string training_summary_markdown(const TrainingDigest& d);

// After a training that ran epochs: OUT/train_log.csv (a resumed run's
// whole log) digested with the training's [train] (config: its kl_threshold
// and check ranking), written as OUT/summary.md, and OUT/training.png drawn.
// The best quality check is the one OUT/policy_quality_best.toml records
// (exact, where the log rounds). A figure that cannot be drawn costs no
// result: `warning` gets why.
TrainingDigest write_training_summary(const TrainConfig& config, const std::string& out_dir,
                                      const std::function<void(const std::string&)>& warning);

}  // namespace recoil::learning
