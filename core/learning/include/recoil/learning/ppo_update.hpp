// PPO proper: one epoch's update of the actor, the critic and the log std
// from the samples the rollout recorded (ppo_loss.hpp for the objective).
// train.mini_epochs passes over the samples, each in random minibatches of
// train.minibatch_size drawn from the training's torch generator; after every
// minibatch the gradients are clipped to train.max_grad_norm and Adam steps;
// after every pass the adaptive schedule (learning_rate_schedule.hpp) sets
// the learning rate from that pass's mean KL.
#pragma once

#include <cstdint>

#include <ATen/core/Generator.h>
#include <torch/optim/adam.h>
#include <torch/types.h>

#include "recoil/learning/networks.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {

// An epoch's samples as the update reads them; values in critic units.
struct PpoBatch {
  torch::Tensor observation;       // [S, obs] normalised as the rollout normalised them
  torch::Tensor privileged_facts;  // [S, facts] after the observation in the critic's input; undefined: none
  torch::Tensor action;            // [S, A] the unclipped samples
  torch::Tensor old_mean;          // [S, A] the means they were drawn around
  torch::Tensor old_neg_log_prob;  // [S]
  torch::Tensor advantage;         // [S] from GAE, normalised here with train.normalize_advantage
  torch::Tensor old_value;         // [S] the rollout's critic values
  torch::Tensor value_target;      // [S]
};

// The distillation term of the actor's loss (distillation.hpp); weight 0: none.
struct PpoDistillation {
  double weight = 0;
  torch::Tensor target;  // [S, A] the teacher's clamped mean action
  torch::Tensor inside;  // [S] 1 where it teaches, else 0
};

struct PpoUpdateLosses {
  double policy_loss = 0, value_loss = 0, entropy = 0;  // means over every minibatch
  double kl = 0;                                        // mean over the passes of each pass's mean
};

// critic_warmup (train.critic_warmup_epochs): only the critic's loss is
// followed, the learning rate stays, and there is no distillation.
// learning_rate: the optimiser's, updated by the adaptive schedule, which
// keeps it at most max_learning_rate (config.max_learning_rate, or its
// annealed value late in a training: learning_rate_schedule.hpp).
PpoUpdateLosses ppo_update(const TrainConfig& config, ActorCritic& networks, torch::optim::Adam& optimizer,
                           const PpoBatch& batch, bool critic_warmup, const PpoDistillation& distillation,
                           at::Generator& generator, double& learning_rate, double max_learning_rate);

// Sets every parameter group's learning rate.
void set_learning_rate(torch::optim::Adam& optimizer, double learning_rate);

// train.compensate_statistics_updates: with z = (x − μ) s the normalised
// input and y = W z + b the first layer, W' = W diag(s / s') and
// b' = b + W diag(s) (μ' − μ) give W' z' + b' = W z + b for every x, in the
// actor and the critic (a privileged critic's facts, after the observation,
// are unscaled). Inputs the old statistics clipped now reach the networks
// unclipped, which is the point: a policy trained on narrow episodes sees them.
void compensate_first_layers(ActorCritic& networks, int64_t observation_size, const ObservationNormalization& before,
                             const ObservationNormalization& after);

}  // namespace recoil::learning
