// One epoch of experience: horizon_steps policy steps of every environment,
// time-major ([t][env][component]). Plain arrays allocated once; the trainer
// views them as tensors (torch::from_blob) without copying.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace recoil::learning {

struct RolloutBuffer {
  RolloutBuffer(uint32_t steps, uint32_t envs, uint32_t observation_size, uint32_t action_size);

  uint32_t steps, envs, observation_size, action_size;
  std::vector<float> observation;         // [T][N][obs] raw, as the environment gave it
  std::vector<float> action;              // [T][N][A] the unclipped Gaussian sample
  std::vector<float> action_mean;         // [T][N][A] the policy mean it was drawn around
  std::vector<float> neg_log_prob;        // [T][N] −log π(action), of the unclipped sample
  std::vector<float> value;               // [T][N] V(observation), in return units
  std::vector<float> reward;              // [T][N] plus γ V(final observation) at a time limit
  std::vector<uint8_t> episode_ended;     // [T][N] the episode ended at this step
  std::vector<float> last_value;          // [N] V of the observation after the last step
  std::vector<float> advantage, value_target;  // [T][N] from GAE

  size_t samples() const { return static_cast<size_t>(steps) * envs; }
  float* observation_at(uint32_t t) { return observation.data() + static_cast<size_t>(t) * envs * observation_size; }
  float* action_at(uint32_t t) { return action.data() + static_cast<size_t>(t) * envs * action_size; }
};

}  // namespace recoil::learning
