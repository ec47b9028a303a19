#include "recoil/learning/ppo_update.hpp"

#include <algorithm>
#include <vector>

#include <torch/nn/utils/clip_grad.h>
#include <torch/utils.h>

#include "recoil/learning/learning_rate_schedule.hpp"
#include "recoil/learning/ppo_loss.hpp"

namespace recoil::learning {

void set_learning_rate(torch::optim::Adam& optimizer, double learning_rate) {
  for (auto& group : optimizer.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
}

PpoUpdateLosses ppo_update(const TrainConfig& config, ActorCritic& networks, torch::optim::Adam& optimizer,
                           const PpoBatch& batch, bool critic_warmup, const PpoDistillation& distillation,
                           at::Generator& generator, double& learning_rate, double max_learning_rate) {
  const int64_t samples = batch.action.size(0);
  torch::Tensor advantage = batch.advantage;
  if (config.normalize_advantage) advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8);
  const torch::Tensor old_log_std = networks->log_std.detach().clone();
  const PpoCoefficients coefficients{config.clip_ratio,         config.clip_value_loss,
                                     config.critic_coefficient, config.entropy_coefficient,
                                     config.bounds_loss_coefficient, config.action_soft_bound};
  const AdaptiveLearningRate schedule{config.kl_threshold, std::min(config.min_learning_rate, max_learning_rate),
                                      max_learning_rate};
  const std::vector<torch::Tensor> parameters = networks->parameters();
  const int64_t minibatch = config.minibatch_size;
  const int64_t minibatches = samples / minibatch;
  const bool distilling = !critic_warmup && distillation.weight > 0;

  double policy_sum = 0, value_sum = 0, entropy_sum = 0, kl_sum = 0;
  for (uint32_t mini_epoch = 0; mini_epoch < config.mini_epochs; ++mini_epoch) {
    const torch::Tensor order = torch::randperm(samples, generator, torch::kLong);
    double epoch_kl = 0;
    for (int64_t m = 0; m < minibatches; ++m) {
      const torch::Tensor index = order.narrow(0, m * minibatch, minibatch);
      PpoSamples s;
      s.action = batch.action.index_select(0, index);
      s.old_neg_log_prob = batch.old_neg_log_prob.index_select(0, index);
      s.advantage = advantage.index_select(0, index);
      s.old_value = batch.old_value.index_select(0, index);
      s.value_target = batch.value_target.index_select(0, index);
      s.old_mean = batch.old_mean.index_select(0, index);
      s.old_log_std = old_log_std;
      const torch::Tensor observation = batch.observation.index_select(0, index);

      const torch::Tensor mean = networks->actor->forward(observation);
      const torch::Tensor critic_input =
          batch.privileged_facts.defined() ? torch::cat({observation, batch.privileged_facts.index_select(0, index)}, 1)
                                           : observation;
      const torch::Tensor value = networks->critic->forward(critic_input).select(1, 0);
      const PpoLoss loss = ppo_loss(mean, networks->log_std, value, s, coefficients);
      optimizer.zero_grad();
      if (critic_warmup) {
        loss.critic_total.backward();
      } else if (distilling) {
        const torch::Tensor distance = (mean - distillation.target.index_select(0, index)).square().sum(1);
        const torch::Tensor term = (distance * distillation.inside.index_select(0, index)).mean();
        (loss.total + distillation.weight * term).backward();
      } else {
        loss.total.backward();
      }
      torch::nn::utils::clip_grad_norm_(parameters, config.max_grad_norm);
      optimizer.step();

      policy_sum += loss.policy.item<double>();
      value_sum += loss.value.item<double>();
      entropy_sum += loss.entropy.item<double>();
      epoch_kl += loss.kl.item<double>();
    }
    epoch_kl /= static_cast<double>(minibatches);
    kl_sum += epoch_kl;
    if (config.schedule == LearningRateSchedule::adaptive && !critic_warmup) {
      learning_rate = schedule.next(learning_rate, epoch_kl);
      set_learning_rate(optimizer, learning_rate);
    }
  }
  const double updates = static_cast<double>(minibatches) * config.mini_epochs;
  PpoUpdateLosses losses;
  losses.policy_loss = policy_sum / updates;
  losses.value_loss = value_sum / updates;
  losses.entropy = entropy_sum / updates;
  losses.kl = kl_sum / config.mini_epochs;
  return losses;
}

void compensate_first_layers(ActorCritic& networks, int64_t observation_size, const ObservationNormalization& before,
                             const ObservationNormalization& after) {
  torch::NoGradGuard no_grad;
  const torch::Tensor shift = (after.mean - before.mean) * before.inv_std;  // [inputs]
  const torch::Tensor ratio =
      torch::where(after.inv_std > 0, before.inv_std / after.inv_std, torch::zeros_like(after.inv_std));
  for (Mlp* net : {&networks->actor, &networks->critic}) {
    // [outputs, inputs]; a privileged critic's facts come after the observation, unscaled.
    const torch::Tensor weight = (*net)->weight(0).narrow(1, 0, observation_size);
    const torch::Tensor& bias = (*net)->bias(0);
    bias.add_(torch::mv(weight, shift));  // with the old W
    weight.mul_(ratio.unsqueeze(0));
  }
}

}  // namespace recoil::learning
