#include "recoil/learning/quality_checks.hpp"

#include <filesystem>

#include "recoil/core/evaluation.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::learning {

QualityChecks::QualityChecks(const Scenario& training, const TrainConfig& config, PluginRegistry& registry)
    : training_(training),
      registry_(registry),
      every_(config.quality_every),
      episodes_(config.quality_episodes),
      stop_at_p_x_m_(config.stop_at_p_x_m) {
  std::vector<std::string> overrides = {"scenario.threads=" + std::to_string(training.threads)};
  if (config.quality_seed > 0) overrides.push_back("scenario.seed=" + std::to_string(config.quality_seed));
  source_ = std::make_unique<pipeline::ScenarioSource>(config.quality_scenario_path, overrides);
  const double check_dt_s = source_->shared().timing.policy_dt_s;
  if (check_dt_s != training.timing.policy_dt_s)
    throw TrainError(config.quality_scenario_path + ": train.quality_scenario flies the policy every " +
                     std::to_string(check_dt_s) + " s (timing.policy_dt_s), this training every " +
                     std::to_string(training.timing.policy_dt_s) + " s");
}

QualityChecks::~QualityChecks() = default;

void QualityChecks::start(const std::string& out_dir, uint32_t resumed_epoch) {
  out_dir_ = out_dir;
  best_.emplace(out_dir, resumed_epoch);
}

Scenario QualityChecks::scenario_for(const pipeline::PolicyChoice& policy) const {
  Scenario s = source_->for_policy(policy, episodes_);
  s.observation.history_steps = training_.observation.history_steps;
  s.trigger = training_.trigger;
  s.action.max_collective_thrust_n = training_.action.max_collective_thrust_n;
  s.action.max_body_rate_rad_s = training_.action.max_body_rate_rad_s;
  return s;
}

QualityCheck QualityChecks::check(uint32_t epoch, const std::function<void(const std::string& path)>& save_policy) {
  const std::string file =
      std::filesystem::absolute(out_dir_ + "/quality_check.pt").lexically_normal().string();
  save_policy(file);
  pipeline::PolicyChoice choice;
  choice.name = "quality check";
  choice.source = pipeline::PolicySource::policy_file;
  choice.path = file;
  const PolicyEvaluation run = evaluate_policy(scenario_for(choice), choice.name, {}, &registry_);
  QualityCheck check;
  double sum = 0;
  for (const EpisodeMetrics& episode : run.episodes) {
    sum += episode.p_x;
    check.lost += episode.crashed ? 1u : 0u;
  }
  check.p_x_m = sum / static_cast<double>(run.episodes.size());
  // Kept when it is the best check so far (policy.pt at the end), else removed.
  best_->offer({epoch, check.p_x_m, check.lost}, file);
  return check;
}

std::optional<QualityScore> QualityChecks::best() const {
  if (!best_) return std::nullopt;
  return best_->best();
}

bool QualityChecks::ship(const std::string& policy_file) const { return best_ && best_->ship(policy_file); }

}  // namespace recoil::learning
