// Teacher distillation beside PPO (train.teacher_policy): the actor's loss
// gains teacher_weight · mean(‖μ − clamp(μ_teacher, ±1)‖² · inside) over a
// minibatch, where `inside` is 1 on the samples train.teacher_range selects.
// The teacher reads each sample's true state (the observation without sensor
// noise), which the rollout stores in Distillation::observations().
// Also what a policy file must share with a training to teach it or start it
// (train.initial_policy, initial_policy.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/types.h>

#include "recoil/learning/networks.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {

// What keeps a policy file's actor (`policy`) from reading the observations
// of the training described by `here` and commanding its actions (the
// network may differ): one line per problem, none when it can.
// rescaled_actions: the action scaling may differ (train.rescale_initial_policy_actions).
std::vector<std::string> policy_incompatibilities(const PolicyDescription& policy, const PolicyDescription& here,
                                                  bool rescaled_actions = false);

// A policy's own normalisation (identity when it reads raw observations).
ObservationNormalization normalization_of(const PolicyFile& policy, int64_t observation_size);

// 1 for each row of raw [rows, inputs] whose every normalised entry lies inside n's clip range, else 0: [rows].
torch::Tensor inside_clip_range(const torch::Tensor& raw, const ObservationNormalization& n);

// The distillation weight at the update after `epochs_done` epochs:
// train.teacher_weight, or with train.teacher_fade falling linearly from it
// at train.critic_warmup_epochs to 0 at train.epochs.
double teacher_weight_at(const TrainConfig& config, uint32_t epochs_done);

// A policy whose mean action the actor is pulled toward.
struct Teacher {
  Mlp actor{nullptr};
  ObservationNormalization normalization;  // its own statistics and clip
  // Its clamped mean action for raw observations [rows, observation_size].
  torch::Tensor act(const torch::Tensor& raw);
};

class Distillation {
 public:
  // Reads train.teacher_policy, train.fallback_teacher_policy (if any) and,
  // for teacher_range = outside_initial_policy, the initial policy's
  // normalisation, each once. A teacher `here` cannot read or that has a
  // history is a TrainError naming scenario_file and the key.
  Distillation(const TrainConfig& config, const std::string& scenario_file, const PolicyDescription& here,
               int64_t samples);

  // [samples, observation_size]: the rollout's observations without sensor noise, filled by the rollout.
  std::vector<float>& observations() { return observations_; }

  double weight(uint32_t epochs_done) const { return teacher_weight_at(config_, epochs_done); }

  // The teacher's clamped mean action on every sample [samples, A], and
  // `inside` [samples]: 1 where train.teacher_range selects the sample, else 0.
  // With a fallback teacher, the fallback's action on the samples the range
  // leaves out, and 1 on every sample.
  void targets(torch::Tensor& target, torch::Tensor& inside);

  // The share of the last targets' samples inside the range; < 0 before the first.
  double inside_share() const { return inside_share_; }

 private:
  const TrainConfig& config_;
  int64_t samples_, observation_size_;
  Teacher teacher_, fallback_;                      // fallback_: null actor without one
  ObservationNormalization initial_normalization_;  // teacher_range = outside_initial_policy
  std::vector<float> observations_;
  double inside_share_ = -1;
};

}  // namespace recoil::learning
