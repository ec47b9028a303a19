#include "recoil/learning/gae.hpp"

#include <stdexcept>
#include <vector>

namespace recoil::learning {

void compute_gae(std::span<const float> rewards, std::span<const float> values, std::span<const uint8_t> episode_ended,
                 std::span<const float> last_values, uint32_t steps, uint32_t envs, GaeParams params,
                 std::span<float> advantages, std::span<float> returns) {
  const size_t n = static_cast<size_t>(steps) * envs;
  if (rewards.size() != n || values.size() != n || episode_ended.size() != n || advantages.size() != n ||
      returns.size() != n || last_values.size() != envs)
    throw std::invalid_argument("compute_gae: array sizes do not match steps * envs");
  std::vector<double> next_advantage(envs, 0.0);
  for (uint32_t t = steps; t-- > 0;) {
    for (uint32_t e = 0; e < envs; ++e) {
      const size_t i = static_cast<size_t>(t) * envs + e;
      const double next_value = t + 1 < steps ? values[i + envs] : last_values[e];
      const double continues = episode_ended[i] ? 0.0 : 1.0;
      const double delta = rewards[i] + params.gamma * next_value * continues - values[i];
      const double advantage = delta + params.gamma * params.lambda * continues * next_advantage[e];
      next_advantage[e] = advantage;
      advantages[i] = static_cast<float>(advantage);
      returns[i] = static_cast<float>(advantage + values[i]);
    }
  }
}

}  // namespace recoil::learning
