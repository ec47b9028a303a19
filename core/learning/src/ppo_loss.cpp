#include "recoil/learning/ppo_loss.hpp"

#include <cmath>

#include <ATen/ATen.h>
#include <torch/utils.h>

namespace recoil::learning {

namespace {
const double kHalfLogTwoPi = 0.5 * std::log(2.0 * M_PI);
}

torch::Tensor gaussian_neg_log_prob(const torch::Tensor& action, const torch::Tensor& mean,
                                    const torch::Tensor& log_std) {
  const torch::Tensor z = (action - mean) * torch::exp(-log_std);
  return (0.5 * z.square() + log_std + kHalfLogTwoPi).sum(-1);
}

torch::Tensor gaussian_entropy(const torch::Tensor& log_std) { return (log_std + (0.5 + kHalfLogTwoPi)).sum(); }

torch::Tensor gaussian_kl(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& old_mean,
                          const torch::Tensor& old_log_std) {
  const torch::Tensor variance_ratio = torch::exp(2.0 * (log_std - old_log_std));
  const torch::Tensor mean_term = (mean - old_mean).square() * torch::exp(-2.0 * old_log_std);
  return ((old_log_std - log_std) + 0.5 * (variance_ratio + mean_term) - 0.5).sum(-1).mean();
}

PpoLoss ppo_loss(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& value,
                 const PpoSamples& s, const PpoCoefficients& c) {
  const torch::Tensor neg_log_prob = gaussian_neg_log_prob(s.action, mean, log_std);
  const torch::Tensor ratio = torch::exp(s.old_neg_log_prob - neg_log_prob);
  const torch::Tensor surrogate = s.advantage * ratio;
  const torch::Tensor clipped_surrogate = s.advantage * torch::clamp(ratio, 1.0 - c.clip_ratio, 1.0 + c.clip_ratio);
  const torch::Tensor policy = torch::max(-surrogate, -clipped_surrogate).mean();

  torch::Tensor value_loss = (value - s.value_target).square();
  if (c.clip_value_loss) {
    const torch::Tensor clipped_value = s.old_value + torch::clamp(value - s.old_value, -c.clip_ratio, c.clip_ratio);
    value_loss = torch::max(value_loss, (clipped_value - s.value_target).square());
  }
  value_loss = value_loss.mean();

  const torch::Tensor entropy = gaussian_entropy(log_std);
  const torch::Tensor bounds = (torch::relu(mean - c.action_soft_bound).square() +
                                torch::relu(-c.action_soft_bound - mean).square())
                                   .sum(-1)
                                   .mean();

  PpoLoss loss;
  loss.total = policy + 0.5 * c.critic_coefficient * value_loss - c.entropy_coefficient * entropy +
               c.bounds_loss_coefficient * bounds;
  loss.critic_total = 0.5 * c.critic_coefficient * value_loss;
  loss.policy = policy.detach();
  loss.value = value_loss.detach();
  loss.entropy = entropy.detach();
  loss.bounds = bounds.detach();
  {
    torch::NoGradGuard no_grad;
    loss.kl = gaussian_kl(mean.detach(), log_std.detach(), s.old_mean, s.old_log_std);
  }
  return loss;
}

}  // namespace recoil::learning
