// A policy file's actor on raw observations, for tests that compare actions.
#pragma once

#include <torch/torch.h>

#include "recoil/learning/networks.hpp"
#include "recoil/learning/policy_file.hpp"

namespace recoil::learning {

// The actor's mean action for raw observations, through the file's own statistics.
inline torch::Tensor mean_action(const PolicyFile& policy, const torch::Tensor& raw) {
  const ObservationNormalization n =
      ObservationNormalization::from_statistics(policy.observation_mean, policy.observation_variance, 5.0);
  torch::Tensor normalised = torch::empty_like(raw);
  n.apply(raw, normalised);
  torch::NoGradGuard no_grad;
  Mlp actor = policy.actor;  // a holder of the same module, callable
  return actor->forward(normalised);
}

}  // namespace recoil::learning
