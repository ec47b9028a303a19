// The random schedule of each episode: the initial state, the shot schedule
// (fire, jitter, faults, lead error), the real airframe and the action
// latency (docs/scenarios.md), and the start of an episode: the plugins'
// resets and the privileged facts they state.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "recoil/core/vec_env.hpp"
#include "vec_env_internal.hpp"

namespace recoil {

uint64_t stream_seed(uint64_t seed, uint32_t slot, uint32_t env) {
  uint64_t s = seed * 0x9E3779B97F4A7C15ull;
  recoil_rng_next(&s);
  s ^= (static_cast<uint64_t>(slot) << 32) ^ env;
  recoil_rng_next(&s);
  return recoil_rng_next(&s);
}

void VecEnv::sample_initial_state(uint32_t env, RigidBodyState& s) {
  uint64_t* rng = &initial_rng_[env];
  const InitialStateParams& init = scenario_.initial;
  for (int k = 0; k < 3; ++k) s.position_m[k] = recoil_rng_range(rng, -init.position_m[k], init.position_m[k]);
  for (int k = 0; k < 3; ++k) s.velocity_m_s[k] = recoil_rng_range(rng, -init.velocity_m_s[k], init.velocity_m_s[k]);
  double euler[3];
  for (int k = 0; k < 3; ++k) euler[k] = recoil_rng_range(rng, -init.attitude_rad[k], init.attitude_rad[k]);
  const Eigen::Quaterniond q = Eigen::AngleAxisd(euler[2], Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(euler[1], Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(euler[0], Eigen::Vector3d::UnitX());
  s.attitude_wxyz = {q.w(), q.x(), q.y(), q.z()};
  for (int k = 0; k < 3; ++k)
    s.body_rate_rad_s[k] = recoil_rng_range(rng, -init.body_rate_rad_s[k], init.body_rate_rad_s[k]);

  EnvBuffers& b = buffers_;
  const ShotParams& shot = scenario_.shot;
  // The faults and the real airframe come from a stream of their own, the
  // same number of draws every episode, so that turning one on changes
  // neither the initial states nor the other draws.
  uint64_t* variation_rng = &episode_variation_rng_[env];
  const double fault = recoil_rng_uniform(variation_rng);
  const double lead_error_s = recoil_rng_range(variation_rng, shot.lead_error_s.min, shot.lead_error_s.max);
  if (shot.enabled) {
    const double fire = recoil_rng_range(rng, shot.fire_time_min_s, shot.fire_time_max_s);
    const double delta = recoil_rng_range(rng, -shot.jitter_s, shot.jitter_s);
    const bool false_alarm = fault < shot.false_alarm_probability;
    const bool unannounced = !false_alarm && fault < shot.false_alarm_probability + shot.unannounced_probability;
    b.fire_time_s[env] = unannounced ? kInfinity : fire;
    b.expected_shot_time_s[env] = unannounced ? kInfinity : fire + shot.lead_time_s;
    b.shot_time_s[env] = false_alarm ? kInfinity : fire + shot.lead_time_s - delta + lead_error_s;
  } else {
    b.fire_time_s[env] = b.expected_shot_time_s[env] = b.shot_time_s[env] = kInfinity;
  }

  const VariationParams& var = scenario_.variation;
  const AirframeParams& air = scenario_.airframe;
  auto draw = [&](const DrawRange& range) { return recoil_rng_range(variation_rng, range.min, range.max); };
  const double mass_scale = draw(var.mass_scale), inertia_scale = draw(var.inertia_scale);
  const double thrust_scale = draw(var.thrust_coefficient_scale);
  const double rotor_time_constant_s = air.rotor_time_constant_s + draw(var.extra_rotor_time_constant_s);
  const ActionParams& act = scenario_.action;
  const double latency = recoil_rng_range(variation_rng, act.latency_min_steps, act.latency_max_steps + 1.0);
  // A factor of exactly 1 keeps the nominal value bit for bit.
  b.mass_kg[env] = mass_scale == 1.0 ? air.mass_kg : air.mass_kg * mass_scale;
  for (int k = 0; k < 3; ++k)
    b.inertia_kg_m2[3 * env + k] = inertia_scale == 1.0 ? air.inertia_kg_m2[k] : air.inertia_kg_m2[k] * inertia_scale;
  b.thrust_coefficient[env] = thrust_scale == 1.0 ? air.thrust_coefficient : air.thrust_coefficient * thrust_scale;
  b.rotor_lag_keep[env] = rotor_time_constant_s > 0 ? std::exp(-scenario_.timing.physics_dt_s() / rotor_time_constant_s) : 0.0;
  b.action_latency_steps[env] = std::min(act.latency_max_steps, static_cast<uint32_t>(latency));
  std::fill_n(&b.action_queue[static_cast<size_t>(action_queue_rows()) * RECOIL_ACTION_SIZE * env],
              action_queue_rows() * RECOIL_ACTION_SIZE, 0.f);
}

void VecEnv::reset_envs(Chunk& chunk, const std::vector<uint32_t>& local_envs) {
  if (local_envs.empty()) return;
  EnvBuffers& b = buffers_;
  const uint32_t rotors = rotor_count_;
  for (uint32_t local : local_envs) {
    const uint32_t env = chunk.first + local;
    RigidBodyState s;
    sample_initial_state(env, s);
    chunk.world->set_mass_properties(static_cast<int>(local), b.mass_kg[env], &b.inertia_kg_m2[3 * env]);
    chunk.world->set_state(static_cast<int>(local), s);
    std::copy(s.position_m.begin(), s.position_m.end(), &b.position_m[3 * env]);
    std::copy(s.velocity_m_s.begin(), s.velocity_m_s.end(), &b.velocity_m_s[3 * env]);
    std::copy(s.attitude_wxyz.begin(), s.attitude_wxyz.end(), &b.attitude_wxyz[4 * env]);
    std::copy(s.body_rate_rad_s.begin(), s.body_rate_rad_s.end(), &b.body_rate_rad_s[3 * env]);
    for (uint32_t r = 0; r < rotors; ++r)
      b.rotor_speed_rad_s[rotors * env + r] = b.rotor_speed_cmd_rad_s[rotors * env + r] = hover_rotor_speed_rad_s_[r];
    b.time_s[env] = 0;
    b.step_in_episode[env] = 0;
    b.episode_return[env] = 0;
  }
  // Each disturbance states its shot's impulse and duration for the new
  // episode (0 unless it writes them); the host sums them for an oracle.
  for (uint32_t local : local_envs) {
    const uint32_t env = chunk.first + local;
    for (PluginSlot* slot : disturbances_) {
      std::fill_n(&slot->shot_impulse_body_n_s[3 * env], 3, 0.0);
      slot->shot_duration_s[env] = 0.0;
    }
  }
  for (PluginSlot* slot : disturbances_) {
    const recoil_batch batch = make_batch(chunk.first, chunk.count, scenario_.timing.physics_dt_s(), *slot);
    slot->instance->reset(batch, local_envs.data(), static_cast<uint32_t>(local_envs.size()));
  }
  for (uint32_t local : local_envs) {
    const uint32_t env = chunk.first + local;
    double impulse[3] = {0, 0, 0}, duration = 0;
    for (PluginSlot* slot : disturbances_) {
      for (int k = 0; k < 3; ++k) impulse[k] += slot->shot_impulse_body_n_s[3 * env + k];
      duration = std::max(duration, slot->shot_duration_s[env]);
    }
    std::copy_n(impulse, 3, &b.shot_impulse_body_n_s[3 * env]);
    b.shot_duration_s[env] = duration;
  }
  for (PluginSlot* slot : {trigger_, controller_}) {
    const recoil_batch batch = make_batch(chunk.first, chunk.count, scenario_.timing.physics_dt_s(), *slot);
    slot->instance->reset(batch, local_envs.data(), static_cast<uint32_t>(local_envs.size()));
  }
}

}  // namespace recoil
