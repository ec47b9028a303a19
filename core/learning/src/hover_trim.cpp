#include "recoil/learning/hover_trim.hpp"

#include <cstdio>

#include <torch/torch.h>

namespace recoil::learning {

std::array<float, RECOIL_OBS_FRAME_SIZE> hover_frame() {
  std::array<float, RECOIL_OBS_FRAME_SIZE> frame{};
  frame[6] = frame[10] = frame[14] = 1.0f;  // R = I, row-major from entry 6
  return frame;
}

std::array<double, RECOIL_ACTION_SIZE> hover_action(const PolicyFile& policy) {
  torch::NoGradGuard no_grad;
  const int64_t size = policy.description.observation_size;
  const std::array<float, RECOIL_OBS_FRAME_SIZE> frame = hover_frame();
  torch::Tensor raw = torch::empty({1, size});
  for (int64_t k = 0; k < size; ++k) raw[0][k] = frame[k % RECOIL_OBS_FRAME_SIZE];
  torch::Tensor normalized = torch::empty({1, size});
  policy_normalization(policy).apply(raw, normalized);
  Mlp actor = policy.actor;  // a handle: forward() is not const
  const torch::Tensor mean = actor->forward(normalized).to(torch::kDouble);
  std::array<double, RECOIL_ACTION_SIZE> action{};
  for (int64_t k = 0; k < static_cast<int64_t>(RECOIL_ACTION_SIZE); ++k) action[k] = mean[0][k].item<double>();
  return action;
}

PolicyFile trimmed_at_hover(const PolicyFile& policy) {
  torch::NoGradGuard no_grad;
  const PolicyDescription& d = policy.description;
  PolicyFile trimmed{d, copy_of(policy.actor), policy.observation_mean, policy.observation_variance};
  const std::array<double, RECOIL_ACTION_SIZE> offset = hover_action(policy);
  char note[160];
  std::snprintf(note, sizeof note, "; trimmed at hover by (%.6g, %.6g, %.6g)", -offset[0], -offset[1], -offset[2]);
  trimmed.description.trained_on += note;
  const torch::Tensor& bias = trimmed.actor->bias(trimmed.actor->layers() - 1);
  for (int64_t k = 0; k < static_cast<int64_t>(RECOIL_ACTION_SIZE); ++k)
    bias[k].sub_(static_cast<float>(offset[k]));
  return trimmed;
}

}  // namespace recoil::learning
