// A policy file's actor on raw observations, for tests that compare actions.
#pragma once

#include <cmath>
#include <cstdint>

#include <ATen/CPUGeneratorImpl.h>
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

// `rows` raw observations near the policy's own, drawn with `seed`: each entry
// uniform over width_sigma of its standard deviation, centred on its mean
// (3: ±1.5 σ).
inline torch::Tensor states_around(const PolicyFile& policy, uint64_t seed, int64_t rows, double width_sigma) {
  auto generator = at::make_generator<at::CPUGeneratorImpl>(seed);
  const int64_t size = static_cast<int64_t>(policy.observation_mean.size());
  torch::Tensor raw = torch::empty({rows, size});
  auto r = raw.accessor<float, 2>();
  const torch::Tensor u = torch::rand({rows, size}, generator);
  auto uu = u.accessor<float, 2>();
  for (int64_t row = 0; row < rows; ++row)
    for (int64_t k = 0; k < size; ++k)
      r[row][k] = static_cast<float>(policy.observation_mean[k] +
                                     width_sigma * (uu[row][k] - 0.5) * std::sqrt(policy.observation_variance[k]));
  return raw;
}

}  // namespace recoil::learning
