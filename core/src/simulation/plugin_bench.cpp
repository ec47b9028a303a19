// Each plugin's step alone, timed on the batch as it stands (`recoil bench`).
#include <algorithm>
#include <chrono>

#include "recoil/core/vec_env.hpp"
#include "vec_env_internal.hpp"

namespace recoil {

std::vector<VecEnv::PluginCost> VecEnv::time_plugins(uint32_t calls) {
  std::vector<PluginCost> costs;
  for (const auto& slot : slots_) {
    const bool policy = slot.get() == policy_;
    const recoil_batch batch = make_batch(0, num_envs_, policy || slot.get() == trigger_ ? scenario_.timing.policy_dt_s
                                                                                         : scenario_.timing.physics_dt_s(),
                                          *slot);
    // Every call from the same plugin state, so that each does the loop's
    // work (a controller's integrators would otherwise wind up call by call).
    const std::vector<double> state = slot->state;
    const std::vector<uint64_t> rng = slot->rng;
    double s = 0;
    for (uint32_t k = 0; k <= calls; ++k) {
      std::copy(state.begin(), state.end(), slot->state.begin());
      std::copy(rng.begin(), rng.end(), slot->rng.begin());
      const auto start = std::chrono::steady_clock::now();
      slot->instance->step(batch);
      if (k > 0) s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();  // the first warms up
    }
    costs.push_back({slot->instance->label(), 1e9 * s / (static_cast<double>(calls) * num_envs_)});
  }
  return costs;
}

}  // namespace recoil
