#include "recoil/learning/distillation.hpp"

#include <algorithm>
#include <cmath>

#include <torch/utils.h>

#include "recoil/learning/trainer.hpp"
#include "recoil/plugin_abi.h"

namespace recoil::learning {

std::vector<std::string> policy_incompatibilities(const PolicyDescription& d, const PolicyDescription& here,
                                                  bool rescaled_actions) {
  std::vector<std::string> problems;
  if (d.observation_size != here.observation_size || d.history_steps != here.history_steps)
    problems.push_back("observation size " + std::to_string(d.observation_size) + " (history " +
                       std::to_string(d.history_steps) + "), this scenario's is " +
                       std::to_string(here.observation_size) + " (history " + std::to_string(here.history_steps) + ")");
  if (d.normalize_observation != here.normalize_observation)
    problems.push_back("normalize_observation differs from train.normalize_observation");
  if (d.observes_trigger != here.observes_trigger)
    problems.push_back(std::string(d.observes_trigger ? "observes" : "never observed") + " a trigger, this scenario " +
                       (here.observes_trigger ? "has one" : "has none"));
  if (d.policy_dt_s != here.policy_dt_s) problems.push_back("another policy rate than this scenario's [timing]");
  if (!rescaled_actions &&
      (d.max_collective_thrust_n != here.max_collective_thrust_n || d.max_body_rate_rad_s != here.max_body_rate_rad_s))
    problems.push_back("another action scaling than this scenario's [action] (for an initial policy: "
                       "train.rescale_initial_policy_actions = true scales its actor to it)");
  return problems;
}

ObservationNormalization normalization_of(const PolicyFile& policy, int64_t observation_size) {
  return policy.description.normalize_observation
             ? ObservationNormalization::from_statistics(policy.observation_mean, policy.observation_variance,
                                                         policy.description.observation_clip)
             : ObservationNormalization::identity(observation_size);
}

torch::Tensor inside_clip_range(const torch::Tensor& raw, const ObservationNormalization& n) {
  if (!std::isfinite(n.clip)) return torch::ones({raw.size(0)});
  return (((raw - n.mean) * n.inv_std).abs() <= n.clip).all(1).to(torch::kFloat);
}

double teacher_weight_at(const TrainConfig& config, uint32_t epochs_done) {
  if (!config.teacher_fade) return config.teacher_weight;
  const double first = config.critic_warmup_epochs, last = config.epochs;
  return config.teacher_weight * std::max(0.0, (last - epochs_done) / std::max(1.0, last - first));
}

torch::Tensor Teacher::act(const torch::Tensor& raw) {
  torch::Tensor z = (raw - normalization.mean) * normalization.inv_std;
  if (std::isfinite(normalization.clip)) z.clamp_(-normalization.clip, normalization.clip);
  return actor->forward(z).clamp(-1.0, 1.0);
}

namespace {

// train.teacher_policy or fallback_teacher_policy (named by `key`): its actor and its own normalisation.
Teacher load_teacher(const std::string& path, const std::string& key, const std::string& scenario_file,
                     const PolicyDescription& here) {
  PolicyFile policy = load_policy_file(path);
  const std::vector<std::string> problems = policy_incompatibilities(policy.description, here);
  if (!problems.empty()) {
    std::string message = scenario_file + ": train." + key + ": " + path + " cannot teach this training:";
    for (const auto& p : problems) message += "\n  " + p;
    throw TrainError(message);
  }
  if (policy.description.history_steps != 0)
    throw TrainError(scenario_file + ": train." + key + ": " + path +
                     ": a teacher reads the true state of the present step, so it must have no history "
                     "(observation.history_steps = 0)");
  return {policy.actor, normalization_of(policy, here.observation_size)};
}

}  // namespace

Distillation::Distillation(const TrainConfig& config, const std::string& scenario_file, const PolicyDescription& here,
                           int64_t samples)
    : config_(config), samples_(samples), observation_size_(here.observation_size) {
  teacher_ = load_teacher(config.teacher_policy_path, "teacher_policy", scenario_file, here);
  if (!config.fallback_teacher_policy_path.empty())
    fallback_ = load_teacher(config.fallback_teacher_policy_path, "fallback_teacher_policy", scenario_file, here);
  if (config.teacher_range == TrainConfig::TeacherRange::outside_initial_policy)
    initial_normalization_ = normalization_of(load_policy_file(config.initial_policy_path), observation_size_);
  observations_.assign(static_cast<size_t>(samples) * observation_size_, 0.0f);
}

void Distillation::targets(torch::Tensor& target, torch::Tensor& inside) {
  torch::NoGradGuard no_grad;
  const torch::Tensor raw = torch::from_blob(observations_.data(), {samples_, observation_size_});
  if (config_.teacher_range == TrainConfig::TeacherRange::outside_initial_policy) {
    inside = 1.0f - inside_clip_range(raw, initial_normalization_);
  } else {
    inside = inside_clip_range(raw, teacher_.normalization);
  }
  if (config_.teacher_range == TrainConfig::TeacherRange::teacher_during_warning)  // o_t, the frame's last entry
    inside.mul_((raw.select(1, RECOIL_OBS_FRAME_SIZE - 1) != 0).to(torch::kFloat));
  target = teacher_.act(raw);
  if (fallback_.actor) {
    target = torch::where(inside.unsqueeze(1) > 0, target, fallback_.act(raw));
    inside_share_ = inside.mean().item<double>();
    inside = torch::ones_like(inside);
  } else {
    inside_share_ = inside.mean().item<double>();
  }
}

}  // namespace recoil::learning
