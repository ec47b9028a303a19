#include "recoil/learning/rollout_buffer.hpp"

namespace recoil::learning {

RolloutBuffer::RolloutBuffer(uint32_t steps_, uint32_t envs_, uint32_t observation_size_, uint32_t action_size_)
    : steps(steps_), envs(envs_), observation_size(observation_size_), action_size(action_size_) {
  const size_t n = samples();
  observation.assign(n * observation_size, 0.f);
  action.assign(n * action_size, 0.f);
  action_mean.assign(n * action_size, 0.f);
  neg_log_prob.assign(n, 0.f);
  value.assign(n, 0.f);
  reward.assign(n, 0.f);
  episode_ended.assign(n, 0);
  last_value.assign(envs, 0.f);
  advantage.assign(n, 0.f);
  value_target.assign(n, 0.f);
}

}  // namespace recoil::learning
