#include "recoil/learning/quality_checks.hpp"

#include <cmath>
#include <filesystem>
#include <memory>

#include "recoil/core/output_file.hpp"
#include "recoil/core/resolved_scenario.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::learning {

QualityChecks::QualityChecks(const Scenario& training, const TrainConfig& config, PluginRegistry& registry)
    : training_(training),
      registry_(registry),
      every_(config.quality_every),
      episodes_(config.quality_episodes),
      stop_at_p_x_m_(config.stop_at_p_x_m),
      aim_limits_{config.quality_max_aim_error_deg, config.quality_max_worst_aim_error_deg},
      metric_(config.quality_metric),
      targets_(config.quality_targets),
      condition_names_(config.quality_conditions) {
  std::vector<std::string> overrides = {"scenario.threads=" + std::to_string(training.threads)};
  if (config.quality_seed > 0) overrides.push_back("scenario.seed=" + std::to_string(config.quality_seed));
  // The quality protocol flown in the training's world (airframe, cannon, trigger, action, timing, history), not its own.
  const std::vector<ScenarioPatch> world{world_patch(training, "the world of " + training.file)};
  source_ = std::make_unique<pipeline::ScenarioSource>(config.quality_scenario_path, overrides, world);
  for (const std::string& condition : config.quality_conditions) {
    std::vector<std::string> with_condition = overrides;
    with_condition.push_back(condition);
    conditions_.push_back(source_->with_patches(with_condition, world));
  }
}

QualityChecks::~QualityChecks() = default;

void QualityChecks::start(const std::string& out_dir, uint32_t resumed_epoch) {
  out_dir_ = out_dir;
  best_.emplace(out_dir, resumed_epoch, metric_);
  // The scenario every check flies, every value resolved: the quality protocol in this training's world.
  pipeline::PolicyChoice choice;
  choice.name = "quality check";
  choice.path = std::filesystem::absolute(out_dir_ + "/quality_check.pt").lexically_normal().string();
  OutputFile file(out_dir_ + "/quality_scenario.toml");
  file.stream() << "# The quality check's scenario (train.quality_scenario in this training's world), resolved.\n"
                << toml::toml_formatter(resolved_with_plugin_configs(scenario_for(choice)),
                                         toml::toml_formatter::default_flags | toml::format_flags::relaxed_float_precision)
                << "\n";
  file.commit();
}

Scenario QualityChecks::scenario_for(const pipeline::PolicyChoice& policy) const {
  // The training's history, trigger and action scaling come with its world.
  return source_->for_policy(policy, episodes_);
}

QualityScore QualityChecks::check(uint32_t epoch, const std::function<void(const std::string& path)>& save_policy) {
  const std::string file =
      std::filesystem::absolute(out_dir_ + "/quality_check.pt").lexically_normal().string();
  save_policy(file);
  const QualityScore check = score(epoch, file);
  // Kept when it is the best check so far (policy.pt at the end), else removed.
  best_->offer(check, file);
  return check;
}

QualityScore QualityChecks::score(uint32_t epoch, const std::string& policy_file) const {
  pipeline::PolicyChoice choice;
  choice.name = "quality check";
  choice.source = pipeline::PolicySource::policy_file;
  choice.path = policy_file;
  const PolicyEvaluation run = evaluate_policy(scenario_for(choice), choice.name, {}, &registry_);
  QualityScore check;
  check.epoch = epoch;
  double sum = 0, norm_sum = 0, aim_sum = 0;
  uint32_t aimed = 0;
  for (const EpisodeMetrics& episode : run.episodes) {
    sum += episode.p_x;
    norm_sum += episode.p_norm;
    check.lost += episode.crashed ? 1u : 0u;
    if (std::isfinite(episode.aim_error_deg)) {
      aim_sum += episode.aim_error_deg;
      ++aimed;
      if (!(episode.aim_error_deg <= check.worst_aim_error_deg)) check.worst_aim_error_deg = episode.aim_error_deg;
    }
  }
  check.p_x_m = sum / static_cast<double>(run.episodes.size());
  check.p_norm_m = norm_sum / static_cast<double>(run.episodes.size());
  if (aimed > 0) check.aim_error_deg = aim_sum / aimed;
  check.off_aim = is_off_aim(check.aim_error_deg, check.worst_aim_error_deg, aim_limits_);
  std::vector<double> condition_p_norm_m;
  for (const pipeline::ScenarioSource& condition : conditions_) {
    const PolicyEvaluation flown = evaluate_policy(condition.for_policy(choice, episodes_), choice.name, {}, &registry_);
    double condition_norm_sum = 0;
    for (const EpisodeMetrics& episode : flown.episodes) {
      check.lost += episode.crashed ? 1u : 0u;
      condition_norm_sum += episode.p_norm;
    }
    condition_p_norm_m.push_back(condition_norm_sum / static_cast<double>(flown.episodes.size()));
  }
  if (targets_.any()) {
    const TargetRatio ratio = target_ratio(check, condition_p_norm_m, targets_, condition_names_);
    check.target_ratio = ratio.ratio;
    check.binding_target = ratio.binding;
  }
  return check;
}

std::optional<QualityScore> QualityChecks::best() const {
  if (!best_) return std::nullopt;
  return best_->best();
}

std::function<QualityScore(const std::string& policy_file, uint32_t epoch)> population_selection_flights(
    const Scenario& training, const TrainConfig& config, PluginRegistry& registry, uint32_t threads) {
  auto world = std::make_shared<Scenario>(training);
  world->threads = threads;  // 0: every core
  TrainConfig selection = config;
  selection.quality_episodes = config.population_selection_episodes;
  selection.quality_seed = config.population_selection_seed;
  auto flights = std::make_shared<QualityChecks>(*world, selection, registry);
  return [world, flights](const std::string& policy_file, uint32_t epoch) { return flights->score(epoch, policy_file); };
}

bool QualityChecks::ship(const std::string& policy_file) const { return best_ && best_->ship(policy_file); }

}  // namespace recoil::learning
