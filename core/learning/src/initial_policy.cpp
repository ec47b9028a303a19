#include "recoil/learning/initial_policy.hpp"

#include <vector>

#include <torch/utils.h>

#include "recoil/learning/distillation.hpp"
#include "recoil/learning/ppo_update.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/plugin_abi.h"

namespace recoil::learning {

void start_from_policy(const TrainConfig& config, const std::string& scenario_file, const PolicyDescription& here,
                       ActorCritic& networks, RunningNormalizer& observation_stats) {
  const std::string& path = config.initial_policy_path;
  const PolicyFile policy = load_policy_file(path);
  const PolicyDescription& d = policy.description;
  std::vector<std::string> problems = policy_incompatibilities(d, here, config.rescale_initial_policy_actions);
  if (d.hidden_sizes != here.hidden_sizes || d.activation != here.activation)
    problems.push_back("another network than train.hidden_sizes / train.activation");
  if (!problems.empty()) {
    std::string message = scenario_file + ": train.initial_policy: " + path + " cannot start this training:";
    for (const auto& p : problems) message += "\n  " + p;
    throw TrainError(message);
  }
  {
    torch::NoGradGuard no_grad;
    copy_weights_into(networks->actor, policy.actor);
    if (config.rescale_initial_policy_actions) {
      // The mean action is the output layer's y = W h + b: row k scaled by
      // old / new commands the same physical value under the new scaling.
      const double ratios[RECOIL_ACTION_SIZE] = {d.max_collective_thrust_n / here.max_collective_thrust_n,
                                                 d.max_body_rate_rad_s / here.max_body_rate_rad_s,
                                                 d.max_body_rate_rad_s / here.max_body_rate_rad_s};
      const size_t out = networks->actor->layers() - 1;
      for (int64_t k = 0; k < RECOIL_ACTION_SIZE; ++k) {
        networks->actor->weight(out)[k].mul_(ratios[k]);
        networks->actor->bias(out)[k].mul_(ratios[k]);
      }
    }
  }
  if (!config.normalize_observation) return;
  auto restore = [&](const std::vector<double>& mean, const std::vector<double>& variance) {
    std::vector<double> squared_deviations(variance);
    for (double& v : squared_deviations) v *= kInitialPolicyObservationRows;
    observation_stats.restore(kInitialPolicyObservationRows, mean, std::move(squared_deviations));
    return ObservationNormalization::from_statistics(observation_stats.mean(), observation_stats.variance(),
                                                     config.observation_clip);
  };
  const ObservationNormalization initial = restore(policy.observation_mean, policy.observation_variance);
  if (config.initial_observation_statistics_path.empty()) return;
  const PolicyFile wider = load_policy_file(config.initial_observation_statistics_path);
  if (wider.observation_mean.size() != policy.observation_mean.size())
    throw TrainError(scenario_file + ": train.initial_observation_statistics: " +
                     config.initial_observation_statistics_path + ": observation size " +
                     std::to_string(wider.observation_mean.size()) + ", the initial policy's is " +
                     std::to_string(policy.observation_mean.size()));
  const ObservationNormalization widened = restore(wider.observation_mean, wider.observation_variance);
  compensate_first_layers(networks, here.observation_size, initial, widened);
}

}  // namespace recoil::learning
