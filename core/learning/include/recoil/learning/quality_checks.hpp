// train.quality_scenario: every train.quality_every epochs (and after the
// last) the epoch's policy flies the quality scenario's episodes through the
// `mlp` plugin, the numbers `recoil eval` gives for it there, and the best
// check so far is kept (best_quality_policy.hpp). A check touches neither the
// training environments nor the torch generator (the mean action needs no
// noise), so checks change no training. No libtorch here: the caller writes
// the policy file a check flies.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/pipeline/eval_config.hpp"

namespace recoil::pipeline {
class ScenarioSource;
}

namespace recoil::learning {

class QualityChecks {
 public:
  // Reads train.quality_scenario once, on the training's threads (a sweep
  // job's share of the cores), with train.quality_seed and in the world of
  // `training` (world_of: its rate too). Throws ScenarioError for the file
  // (said before the first epoch).
  QualityChecks(const Scenario& training, const TrainConfig& config, PluginRegistry& registry);
  ~QualityChecks();

  // The best check so far from out_dir, when resuming after `resumed_epoch` (0: a fresh training).
  void start(const std::string& out_dir, uint32_t resumed_epoch);

  // Whether epoch `epoch` (1-based) ends with a check.
  bool due(uint32_t epoch, bool last_epoch) const { return last_epoch || epoch % every_ == 0; }

  // Flies the policy `save_policy` writes to the path it is given (after
  // start): kept as the best check's policy when it is, else removed. Its
  // score: p_x, ‖p‖ and aim over the protocol's episodes (the aim over those
  // that have one; NaN when none has, e.g. no aim.direction), lost over the
  // protocol's and every condition's, and with train.quality_targets the
  // target ratio (each condition's mean ‖p‖ against its target).
  QualityScore check(uint32_t epoch, const std::function<void(const std::string& path)>& save_policy);

  // The score a check of `policy_file` gets (check's numbers, recorded as
  // epoch `epoch`), kept nowhere: needs no start.
  QualityScore score(uint32_t epoch, const std::string& policy_file) const;

  // A check with nothing lost, on aim and p_x at or below train.stop_at_p_x_m (when set) ends the training.
  bool meets_stop_target(const QualityScore& check) const {
    return stop_at_p_x_m_ > 0 && check.lost == 0 && !check.off_aim && check.p_x_m <= stop_at_p_x_m_;
  }

  // The episodes `policy` flies: the quality scenario's protocol in the
  // training's world (its airframe, cannon, trigger, action scaling, timing
  // and history, every value as the training resolved it), not the file's.
  Scenario scenario_for(const pipeline::PolicyChoice& policy) const;

  // The best check so far; nullopt before the first (or before start).
  std::optional<QualityScore> best() const;
  // Copies the best check's policy to `policy_file`; false (nothing written) when there is none.
  bool ship(const std::string& policy_file) const;

 private:
  const Scenario& training_;
  PluginRegistry& registry_;
  uint32_t every_, episodes_;
  double stop_at_p_x_m_;
  AimLimits aim_limits_;  // train.quality_max_aim_error_deg, train.quality_max_worst_aim_error_deg
  QualityMetric metric_;
  QualityTargets targets_;  // train.quality_targets: each check's target_ratio when any is set
  std::vector<std::string> condition_names_;  // train.quality_conditions as written, to name a binding target
  std::unique_ptr<pipeline::ScenarioSource> source_;
  std::vector<pipeline::ScenarioSource> conditions_;  // train.quality_conditions, each on the protocol
  std::string out_dir_;
  std::optional<BestQualityPolicy> best_;
};

// The population's final ranking (train.population_selection_episodes): a
// member's policy file flown as a check flies, on population_selection_episodes
// episodes with population_selection_seed, in the world of `training` and on
// `threads` threads (0: every core; the members are done by then). Reads
// the quality scenario now (throws ScenarioError for it); `registry` must
// outlive the function.
std::function<QualityScore(const std::string& policy_file, uint32_t epoch)> population_selection_flights(
    const Scenario& training, const TrainConfig& config, PluginRegistry& registry, uint32_t threads);

}  // namespace recoil::learning
