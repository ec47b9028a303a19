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
  double first_fire_s = kInfinity;  // pressed, announced or not: a mission's further shots follow it
  if (shot.enabled) {
    const double fire = recoil_rng_range(rng, shot.fire_time_min_s, shot.fire_time_max_s);
    first_fire_s = fire;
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
  b.water_mass_kg[env] = scenario_.payload.water_mass_kg;  // a full tank, within mass_kg
  if (mission_) draw_mission(env, rng, variation_rng, first_fire_s);
}

namespace {

// Of a mission's times (+inf: none), the latest before `time_s` (at or
// before, with `inclusive`), else the earliest; kMaxMissionShots if none.
// The finite times are in increasing order ([shot] gap_min_s sees to it).
uint32_t mission_shot(const double* times, double time_s, bool inclusive) {
  uint32_t latest = kMaxMissionShots, earliest = kMaxMissionShots;
  for (uint32_t k = 0; k < kMaxMissionShots; ++k) {
    if (!(times[k] < kInfinity)) continue;
    if (earliest == kMaxMissionShots) earliest = k;
    if (inclusive ? times[k] <= time_s : times[k] < time_s) latest = k;
  }
  return latest != kMaxMissionShots ? latest : earliest;
}

}  // namespace

// After every draw of the single shot, so that a mission's first shot is the
// shot the scenario always drew. The count first (only when it can vary), then
// for each further shot k = 1 .. shots_max − 1, whatever the count (so that the
// count changes no other draw): its fault and lead error from the variation
// stream, its gap since shot k − 1's press and its jitter from the initial stream.
void VecEnv::draw_mission(uint32_t env, uint64_t* rng, uint64_t* variation_rng, double first_fire_s) {
  const ShotParams& shot = scenario_.shot;
  EnvBuffers& b = buffers_;
  const size_t row = static_cast<size_t>(kMaxMissionShots) * env;
  double* fire = &b.mission_fire_time_s[row];
  double* expected = &b.mission_expected_shot_time_s[row];
  double* landing = &b.mission_shot_time_s[row];
  std::fill_n(fire, kMaxMissionShots, kInfinity);
  std::fill_n(expected, kMaxMissionShots, kInfinity);
  std::fill_n(landing, kMaxMissionShots, kInfinity);
  fire[0] = b.fire_time_s[env];
  expected[0] = b.expected_shot_time_s[env];
  landing[0] = b.shot_time_s[env];
  uint32_t count = shot.shots_min;
  if (shot.enabled && shot.shots_max > shot.shots_min)
    count = std::min(shot.shots_max, shot.shots_min + static_cast<uint32_t>(recoil_rng_uniform(rng) *
                                                                            (shot.shots_max - shot.shots_min + 1)));
  double nominal_fire_s = first_fire_s;
  for (uint32_t k = 1; k < shot.shots_max; ++k) {
    const double fault = recoil_rng_uniform(variation_rng);
    const double lead_error_s = recoil_rng_range(variation_rng, shot.lead_error_s.min, shot.lead_error_s.max);
    if (!shot.enabled) continue;
    nominal_fire_s += recoil_rng_range(rng, shot.gap_min_s, shot.gap_max_s);
    const double delta = recoil_rng_range(rng, -shot.jitter_s, shot.jitter_s);
    if (k >= count) continue;
    // Each shot's own fault, as the single shot's (ShotParams).
    const bool false_alarm = fault < shot.false_alarm_probability;
    const bool unannounced = !false_alarm && fault < shot.false_alarm_probability + shot.unannounced_probability;
    fire[k] = unannounced ? kInfinity : nominal_fire_s;
    expected[k] = unannounced ? kInfinity : nominal_fire_s + shot.lead_time_s;
    landing[k] = false_alarm ? kInfinity : nominal_fire_s + shot.lead_time_s - delta + lead_error_s;
  }
  // What the plugins see as the episode starts (time_s is set to 0 after the draws).
  const uint32_t announced = mission_shot(fire, 0.0, true);
  b.fire_time_s[env] = announced < kMaxMissionShots ? fire[announced] : kInfinity;
  b.expected_shot_time_s[env] = announced < kMaxMissionShots ? expected[announced] : kInfinity;
  const uint32_t lands = mission_shot(landing, scenario_.timing.physics_dt_s(), false);
  b.shot_time_s[env] = lands < kMaxMissionShots ? landing[lands] : kInfinity;
}


// The trigger is evaluated at time_s: it sees the shot whose warning opened
// last, so each warning runs its own window [fire, expected).
void VecEnv::show_fired_shots(uint32_t first, uint32_t count) {
  EnvBuffers& b = buffers_;
  for (uint32_t e = first; e < first + count; ++e) {
    const size_t row = static_cast<size_t>(kMaxMissionShots) * e;
    const uint32_t k = mission_shot(&b.mission_fire_time_s[row], b.time_s[e], true);
    b.fire_time_s[e] = k < kMaxMissionShots ? b.mission_fire_time_s[row + k] : kInfinity;
    b.expected_shot_time_s[e] = k < kMaxMissionShots ? b.mission_expected_shot_time_s[row + k] : kInfinity;
  }
}

// A disturbance sees a shot from the sub-step it lands in until the next one
// lands: the whole of a burst that ends before the next shot lands.
void VecEnv::show_landed_shots(uint32_t first, uint32_t count, double dt_s) {
  EnvBuffers& b = buffers_;
  for (uint32_t e = first; e < first + count; ++e) {
    const size_t row = static_cast<size_t>(kMaxMissionShots) * e;
    const uint32_t k = mission_shot(&b.mission_shot_time_s[row], b.time_s[e] + dt_s, false);
    b.shot_time_s[e] = k < kMaxMissionShots ? b.mission_shot_time_s[row + k] : kInfinity;
  }
}

// A privileged policy prepares for the next shot: the first whose landing
// plus its duration is still ahead of time_s, else the latest landed (the
// disturbances' view), so that an oracle previews every shot of a mission.
void VecEnv::show_next_shots(uint32_t first, uint32_t count) {
  EnvBuffers& b = buffers_;
  for (uint32_t e = first; e < first + count; ++e) {
    const double* landing = &b.mission_shot_time_s[static_cast<size_t>(kMaxMissionShots) * e];
    double shown = b.shot_time_s[e];
    for (uint32_t k = 0; k < kMaxMissionShots; ++k)
      if (landing[k] < kInfinity && landing[k] + b.shot_duration_s[e] > b.time_s[e]) {
        shown = landing[k];
        break;
      }
    b.privileged_shot_time_s[e] = shown;
  }
}

// The water leaves with the jet: a shot of impulse J expels J / v_jet. J is
// the force of the disturbances that state a shot this episode (a non-zero
// shot_impulse_body_n_s at reset; a wind states none), integrated sub-step by
// sub-step: |F| dt, F the sub-step's average force, exact for any step. A
// shot is its water: when less is left than the sub-step expels, the shot's
// force and torque shrink to what the rest carries (water × v_jet), and an
// empty tank's shots push nothing. The real body gets lighter at once; the
// controller and the policy keep the nominal mass.
void VecEnv::drain_tank(Chunk& chunk, double dt_s) {
  EnvBuffers& b = buffers_;
  const double jet_speed_m_s = scenario_.payload.jet_speed_m_s;
  const auto shot_slot = [](const PluginSlot& slot, uint32_t e) {
    const double* stated = &slot.shot_impulse_body_n_s[3 * e];
    return stated[0] != 0.0 || stated[1] != 0.0 || stated[2] != 0.0;
  };
  const auto output = [&](PluginSlot& slot, std::vector<double>& host, std::vector<double>& own, uint32_t e) {
    return slot.disturbance_index == 0 ? &host[3 * e] : &own[3 * e];
  };
  for (uint32_t local = 0; local < chunk.count; ++local) {
    const uint32_t e = chunk.first + local;
    double force_n[3] = {0.0, 0.0, 0.0};
    for (PluginSlot* slot : disturbances_) {
      if (!shot_slot(*slot, e)) continue;
      const double* f = output(*slot, b.force_body_n, slot->force_body_n, e);
      for (int k = 0; k < 3; ++k) force_n[k] += f[k];
    }
    const double impulse_n_s =
        std::sqrt(force_n[0] * force_n[0] + force_n[1] * force_n[1] + force_n[2] * force_n[2]) * dt_s;
    if (!(impulse_n_s > 0.0)) continue;  // no shot now (NaN too: the force check refuses it next)
    const double needed_kg = impulse_n_s / jet_speed_m_s;
    const double water_out_kg = std::min(b.water_mass_kg[e], needed_kg);
    if (water_out_kg < needed_kg) {
      const double carried = water_out_kg / needed_kg;  // in [0, 1)
      for (PluginSlot* slot : disturbances_) {
        if (!shot_slot(*slot, e)) continue;
        double* f = output(*slot, b.force_body_n, slot->force_body_n, e);
        double* t = output(*slot, b.torque_body_nm, slot->torque_body_nm, e);
        for (int k = 0; k < 3; ++k) {
          f[k] *= carried;
          t[k] *= carried;
        }
      }
    }
    if (!(water_out_kg > 0.0)) continue;
    b.water_mass_kg[e] -= water_out_kg;
    b.mass_kg[e] -= water_out_kg;
    chunk.world->set_mass_properties(static_cast<int>(local), b.mass_kg[e], &b.inertia_kg_m2[3 * e]);
  }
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
