// The PPO epoch loop: roll the policy out in the vector environment for
// horizon_steps, compute advantages, update actor and critic, log, checkpoint.
// This header has no libtorch in it, so the command line builds quickly.
//
// Files written into out_dir:
//   train_log.csv   one row per epoch (kTrainLogColumns)
//   checkpoint.pt   every checkpoint_every epochs, at the end and when stopped
//   policy.pt       only once train.epochs are done: what the `mlp` plugin flies
//                   (with quality checks on, the best check's policy: best_quality_policy.hpp)
//   policy_unfinished.pt  with every checkpoint before that (removed at the end),
//                   so an interrupted training never looks finished
//   scenario.toml   the resolved scenario, [train] included
//   policy_quality_best.pt, .toml  with quality checks on: the best check's policy and its epoch
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {

extern const char* const kTrainLogColumns;

struct TrainOptions {
  std::string out_dir;
  bool resume = false;     // continue from out_dir/checkpoint.pt
  bool progress = true;    // one line per epoch on stderr
  // Set asynchronously (SIGINT, SIGTERM): finish the epoch, checkpoint, return.
  const std::atomic<bool>* stop_requested = nullptr;
  // Tests: stop as if requested once this many epochs are complete (0: never).
  uint32_t stop_after_epoch = 0;
};

struct EpochReport {
  uint32_t epoch = 0;             // 1-based: epochs completed after this one
  uint64_t samples = 0;           // cumulative environment steps
  double wall_s = 0;              // cumulative training wall time
  double mean_return = 0;         // over the episodes that ended this epoch (NaN-free: carried over if none)
  double mean_episode_length = 0;
  uint32_t episodes = 0;          // episodes counted this epoch
  double policy_loss = 0, value_loss = 0, entropy = 0, kl = 0, learning_rate = 0;
  double sim_s = 0, inference_s = 0, update_s = 0;  // this epoch's time split
  double eval_return = std::numeric_limits<double>::quiet_NaN();  // mean-action evaluation (train.eval_every), else NaN
  double quality_p_x_m = std::numeric_limits<double>::quiet_NaN();  // quality check (train.quality_scenario), else NaN
  int64_t quality_lost = -1;                                        // its lost episodes; -1: no check
  double quality_aim_error_deg = std::numeric_limits<double>::quiet_NaN();  // its mean aim error, else NaN
  double quality_p_norm_m = std::numeric_limits<double>::quiet_NaN();       // its mean ‖p‖, else NaN
  double quality_worst_aim_error_deg = std::numeric_limits<double>::quiet_NaN();  // its worst episode's aim error
  double quality_target_ratio = std::numeric_limits<double>::quiet_NaN();  // its target ratio (train.quality_targets)
};

struct TrainSummary {
  uint32_t first_epoch = 0;        // epochs already done when this run started
  uint32_t epochs_completed = 0;   // after this run
  bool stopped = false;            // ended by a stop request rather than by reaching train.epochs
  uint32_t quality_met_epoch = 0;  // > 0: ended there, a quality check met train.stop_at_p_x_m
  uint32_t shipped_quality_epoch = 0;  // > 0 (quality checks on): the best check's epoch, policy.pt's once finished
  std::vector<EpochReport> epochs; // this run's
};

class TrainError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The simulation of a training episode diverged (a non-finite or run-away
// state, task.hpp): the training stops before that epoch updates the
// networks, writing no policy.pt (`recoil train` exits 3, as rollout and eval
// do for a diverged episode).
class TrainDiverged : public TrainError {
 public:
  using TrainError::TrainError;
};

// Throws ScenarioError (bad [train] values), TrainError, CheckpointError, PolicyFileError, PluginError.
TrainSummary train(const Scenario& scenario, PluginRegistry& registry, const TrainOptions& options);
// The same with [train] already read (read_train_config(scenario)). A
// population (config.population > 1) is a TrainError here: population.hpp runs one.
TrainSummary train(const Scenario& scenario, const TrainConfig& config, PluginRegistry& registry,
                   const TrainOptions& options);

}  // namespace recoil::learning
