// Rollout collection: one epoch of experience from the training
// environments, the actions sampled around the actor's mean, and the
// mean-action evaluation on fixed episodes (train.eval_every).
//
// Per step: a = μ + σ ε with ε ~ N(0, 1) from the training's torch generator;
// −log π(a) = ½ Σ ε² + Σ log σ + k ½ log 2π, of the unclipped a (the
// environment clamps to [−1, 1]); V in return units. A time limit truncates
// its episode: that step's reward gains γ V(final observation) (gae.hpp).
#pragma once

#include <cstdint>
#include <memory>

#include <ATen/core/Generator.h>
#include <torch/types.h>

#include "recoil/core/airframe.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/networks.hpp"
#include "recoil/learning/rollout_buffer.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {

// The episodes that ended during a rollout and count for the reported return.
struct RolloutEpisodes {
  uint32_t episodes = 0;  // after a rebuild with staggered starts the first, partial, episodes are not counted
  double return_sum = 0, length_sum = 0;  // of the counted episodes; length in steps
};

// How the critic's output maps to returns: V = value_mean + value_std · output.
struct ValueScale {
  float mean = 0, std = 1;
};

class RolloutCollector {
 public:
  // For `envs` environments of the networks' observation size; with
  // train.privileged_critic the critic also reads the facts of `nominal` (privileged_facts.hpp).
  RolloutCollector(const TrainConfig& config, ActorCritic networks, const AirframeParams& nominal, uint32_t envs,
                   int64_t observation_size);
  ~RolloutCollector();

  // train.horizon_steps steps of every environment of `env`: fills `buffer`
  // (up to advantage and value_target), normalized_observations() and
  // privileged_facts(), and with `clean_observations` non-null also those
  // [T·N, obs] with the observations without sensor noise (a teacher's).
  // A diverged episode is TrainDiverged naming epoch `epoch` (the one being
  // collected) before anything is learnt. `sim_s` gains the time in env.step().
  RolloutEpisodes collect(VecEnv& env, RolloutBuffer& buffer, const ObservationNormalization& normalization,
                          ValueScale value_scale, at::Generator& generator, float* clean_observations, uint32_t epoch,
                          double& sim_s);

  const torch::Tensor& normalized_observations() const { return normalized_observations_; }  // [T·N, obs]
  const torch::Tensor& privileged_facts() const { return privileged_facts_; }  // [T·N, facts]; undefined: none

 private:
  void write_facts(const VecEnv& env, torch::Tensor& out) const;
  const torch::Tensor& critic_input(const torch::Tensor& normalized, const torch::Tensor& facts);
  void bootstrap_truncated(const VecEnv& env, const std::vector<int64_t>& envs, float* reward, ValueScale value_scale,
                           const ObservationNormalization& normalization, const torch::Tensor& facts);

  const TrainConfig& config_;
  ActorCritic networks_;
  AirframeParams nominal_;
  uint32_t envs_;
  int64_t observation_size_;
  std::unique_ptr<MlpInference> actor_inference_, critic_inference_;
  torch::Tensor normalized_observations_, last_normalized_;  // [T·N, obs], [N, obs]
  // train.privileged_critic: the facts of every sample [T·N, facts], of the
  // state after the rollout [N, facts], and the critic's input [N, obs + facts].
  torch::Tensor privileged_facts_, last_privileged_facts_, critic_input_;
  torch::Tensor noise_, noise_squared_;  // [N, A]
};

// The actor's mean action, clamped to [−1, 1], on `episodes` fixed episodes:
// their own environments (one per episode, built from `fixed` with its
// seed), the same at every evaluation. Touches neither the training
// environments nor the torch generator, so a run with evaluations trains
// exactly as one without.
class MeanActionEvaluation {
 public:
  MeanActionEvaluation(const Scenario& fixed, PluginRegistry& registry, Mlp actor);
  ~MeanActionEvaluation();
  // The episodes' mean return, with the observations normalised by `normalization`.
  double run(const ObservationNormalization& normalization);

 private:
  uint32_t episodes_;
  int64_t observation_size_;
  std::unique_ptr<VecEnv> env_;
  std::unique_ptr<MlpInference> inference_;
  torch::Tensor normalized_;
};

}  // namespace recoil::learning
