// Generalised advantage estimation (Schulman et al. 2016) on plain arrays,
// time-major: element [t * envs + e] is step t of environment e.
//
//   δ_t = r_t + γ V_{t+1} (1 − d_t) − V_t
//   A_t = δ_t + γ λ (1 − d_t) A_{t+1},     return_t = A_t + V_t
//
// d_t = 1 when the episode ended at step t (crash, divergence or time
// limit): nothing flows across an episode boundary. A time-limit end is a
// truncation, not a terminal state: the caller adds γ V(final observation)
// to r_t beforehand (the rl_games "value bootstrap"), so the return of a
// truncated episode still counts the future it did not get to see.
// V_{T} is `last_values`, the value of the observation after the last step.
#pragma once

#include <cstdint>
#include <span>

namespace recoil::learning {

struct GaeParams {
  double gamma = 0.99;
  double lambda = 0.95;
};

// rewards, values, episode_ended, advantages, returns: [steps * envs];
// last_values: [envs]. Accumulates in double.
void compute_gae(std::span<const float> rewards, std::span<const float> values, std::span<const uint8_t> episode_ended,
                 std::span<const float> last_values, uint32_t steps, uint32_t envs, GaeParams params,
                 std::span<float> advantages, std::span<float> returns);

}  // namespace recoil::learning
