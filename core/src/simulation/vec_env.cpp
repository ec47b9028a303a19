#include "recoil/core/vec_env.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/rotation.hpp"
#include "vec_env_internal.hpp"

namespace recoil {

namespace {

// The step the policy acts at: the policy step, or on the SITL route (which
// steps at the physics rate) every history_every_steps of its steps.
double policy_step_s(const Scenario& scenario) {
  return scenario.timing.policy_dt_s * scenario.observation.history_every_steps;
}

}  // namespace

VecEnv::VecEnv(const Scenario& scenario, PluginRegistry& registry, bool load_policy)
    : scenario_(scenario),
      num_envs_(scenario.num_envs),
      observation_size_(scenario.observation_size()),
      rotor_count_(scenario.airframe.rotor_count()),
      setup_(make_setup(scenario_)),
      mixer_(scenario_.airframe.mixer()),
      rotor_speed_tolerance_(kRotorSpeedRelativeTolerance * scenario.airframe.max_rotor_speed_rad_s) {
  const uint32_t n = num_envs_;
  EnvBuffers& b = buffers_;
  b.time_s.assign(n, 0);
  b.fire_time_s.assign(n, kInfinity);
  b.expected_shot_time_s.assign(n, kInfinity);
  b.shot_time_s.assign(n, kInfinity);
  b.shot_impulse_body_n_s.assign(3 * n, 0);
  b.shot_duration_s.assign(n, 0);
  mission_ = scenario.shot.shots_max > 1;
  drains_ = scenario.payload.water_mass_kg > 0;
  if (mission_)
    for (auto* times : {&b.mission_fire_time_s, &b.mission_expected_shot_time_s, &b.mission_shot_time_s})
      times->assign(kMaxMissionShots * n, kInfinity);
  if (mission_) b.privileged_shot_time_s.assign(n, kInfinity);
  b.water_mass_kg.assign(n, scenario.payload.water_mass_kg);
  b.step_in_episode.assign(n, 0);
  b.episode_index.assign(n, 0);
  b.mass_kg.assign(n, scenario.airframe.mass_kg);
  b.inertia_kg_m2.resize(3 * n);
  for (uint32_t i = 0; i < n; ++i) std::copy_n(scenario.airframe.inertia_kg_m2.begin(), 3, &b.inertia_kg_m2[3 * i]);
  b.thrust_coefficient.assign(n, scenario.airframe.thrust_coefficient);
  b.rotor_lag_keep.assign(n, 0);
  b.action_latency_steps.assign(n, 0);
  b.action_queue.assign(static_cast<size_t>(action_queue_rows()) * RECOIL_ACTION_SIZE * n, 0.f);
  b.position_m.assign(3 * n, 0);
  b.velocity_m_s.assign(3 * n, 0);
  b.attitude_wxyz.assign(4 * n, 0);
  b.body_rate_rad_s.assign(3 * n, 0);
  const uint32_t rotors = rotor_count_;
  b.rotor_speed_rad_s.assign(rotors * n, 0);
  b.rotor_speed_cmd_rad_s.assign(rotors * n, 0);
  b.command.assign(4 * n, 0);
  b.force_body_n.assign(3 * n, 0);
  b.torque_body_nm.assign(3 * n, 0);
  b.trigger.assign(n, 0);
  b.step_force_body_n.assign(3 * n, 0);
  b.step_rotor_speed_rad_s.assign(rotors * n, 0);
  b.observation.assign(static_cast<size_t>(observation_size_) * n, 0.f);
  b.final_observation.assign(static_cast<size_t>(observation_size_) * n, 0.f);
  b.action.assign(RECOIL_ACTION_SIZE * n, 0.f);
  b.reward.assign(n, 0.f);
  b.ended.assign(n, EpisodeEnd::running);
  b.episode_return.assign(n, 0);

  initial_rng_.resize(n);
  noise_rng_.resize(n);
  episode_variation_rng_.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    initial_rng_[i] = stream_seed(scenario.seed, kInitialStream, i);
    noise_rng_[i] = stream_seed(scenario.seed, kNoiseStream, i);
    episode_variation_rng_[i] = stream_seed(scenario.seed, kEpisodeVariationStream, i);
  }
  for (uint32_t r = 0; r < rotors; ++r) hover_rotor_speed_rad_s_.push_back(scenario_.airframe.hover_rotor_speed_rad_s(r));

  Diagnostics diagnostics;
  auto resolved = resolve_plugins(scenario_, registry, load_policy, diagnostics);
  diagnostics.throw_if_any();
  for (auto& [kind, plugin] : resolved) {
    auto slot = std::make_unique<PluginSlot>();
    slot->state_size = plugin.library->descriptor().state_doubles_per_env;
    slot->state.assign(static_cast<size_t>(slot->state_size) * n, 0.0);
    slot->rng.resize(n);
    const uint32_t index = kind == RECOIL_KIND_DISTURBANCE ? static_cast<uint32_t>(disturbances_.size()) : 0;
    const uint32_t stream = index == 0 ? kPluginStreamBase + static_cast<uint32_t>(kind) : kExtraDisturbanceStreamBase + index;
    for (uint32_t i = 0; i < n; ++i) slot->rng[i] = stream_seed(scenario.seed, stream, i);
    try {
      // The policy is told the step it acts at: on the SITL route the
      // environment steps at the physics rate and the policy acts every
      // history_every_steps steps, and a trained policy refuses another rate.
      recoil_setup setup = setup_;
      if (kind == RECOIL_KIND_POLICY) setup.policy_dt_s = policy_step_s(scenario_);
      slot->instance = std::make_unique<PluginInstance>(plugin.library, std::move(plugin.config), setup);
    } catch (const PluginError& e) {
      // Of stacked disturbances, say which entry refused its settings.
      if (kind == RECOIL_KIND_DISTURBANCE && scenario_.disturbances.size() > 1)
        throw PluginError(scenario_.disturbances[index].slot + ": " + e.what());
      throw;
    }
    if (kind == RECOIL_KIND_DISTURBANCE) {
      slot->disturbance_index = index;
      if (index > 0) {
        slot->force_body_n.assign(3 * n, 0.0);
        slot->torque_body_nm.assign(3 * n, 0.0);
      }
      slot->shot_impulse_body_n_s.assign(3 * n, 0.0);
      slot->shot_duration_s.assign(n, 0.0);
      disturbances_.push_back(slot.get());
    } else {
      (kind == RECOIL_KIND_TRIGGER ? trigger_ : kind == RECOIL_KIND_CONTROLLER ? controller_ : policy_) = slot.get();
    }
    slots_.push_back(std::move(slot));
  }

  const uint32_t threads = std::min(resolve_thread_count(scenario.threads), n);
  pool_ = std::make_unique<ThreadPool>(threads);
  for (uint32_t t = 0; t < threads; ++t) {
    auto chunk = std::make_unique<Chunk>();
    chunk->first = static_cast<uint32_t>(static_cast<uint64_t>(n) * t / threads);
    chunk->count = static_cast<uint32_t>(static_cast<uint64_t>(n) * (t + 1) / threads) - chunk->first;
    chunk->world = std::make_unique<BulletWorld>(static_cast<int>(chunk->count), scenario.airframe.mass_kg,
                                                 scenario.airframe.inertia_kg_m2, scenario.airframe.gravity_m_s2);
    chunk->ended_local.reserve(chunk->count);
    chunk->rotor_thrust_n.assign(static_cast<size_t>(rotor_count_) * chunk->count, 0.0);
    chunk->force_world_n.assign(3 * static_cast<size_t>(chunk->count), 0.0);
    chunk->torque_world_nm.assign(3 * static_cast<size_t>(chunk->count), 0.0);
    chunk->ended.reserve(chunk->count);
    chunks_.push_back(std::move(chunk));
  }
  ended_.reserve(n);
}

VecEnv::~VecEnv() = default;

std::vector<PluginInstance*> VecEnv::disturbance_plugins() {
  std::vector<PluginInstance*> plugins;
  for (PluginSlot* slot : disturbances_) plugins.push_back(slot->instance.get());
  return plugins;
}

PluginInstance* VecEnv::plugin(recoil_plugin_kind kind) {
  PluginSlot* slot = kind == RECOIL_KIND_DISTURBANCE ? disturbances_.front()
                     : kind == RECOIL_KIND_TRIGGER   ? trigger_
                     : kind == RECOIL_KIND_CONTROLLER ? controller_
                                                      : policy_;
  return slot ? slot->instance.get() : nullptr;
}

recoil_batch VecEnv::make_batch(uint32_t first, uint32_t count, double dt_s, PluginSlot& slot) {
  EnvBuffers& b = buffers_;
  recoil_batch batch{};
  batch.struct_size = sizeof(recoil_batch);
  batch.count = count;
  batch.first_env = first;
  batch.observation_size = observation_size_;
  batch.dt_s = dt_s;
  batch.rotor_count = rotor_count_;
  batch.time_s = b.time_s.data() + first;
  batch.position_m = b.position_m.data() + 3 * first;
  batch.velocity_m_s = b.velocity_m_s.data() + 3 * first;
  batch.attitude_wxyz = b.attitude_wxyz.data() + 4 * first;
  batch.body_rate_rad_s = b.body_rate_rad_s.data() + 3 * first;
  batch.rotor_speed_rad_s = b.rotor_speed_rad_s.data() + static_cast<size_t>(rotor_count_) * first;
  batch.command = b.command.data() + 4 * first;
  batch.observation = b.observation.data() + static_cast<size_t>(observation_size_) * first;
  batch.state = slot.state.empty() ? nullptr : slot.state.data() + static_cast<size_t>(slot.state_size) * first;
  batch.rng = slot.rng.data() + first;
  // The shot times and facts go only where the ABI says (plugin_abi.h).
  const recoil_plugin_kind kind = slot.instance->descriptor().kind;
  if (kind == RECOIL_KIND_DISTURBANCE) {
    batch.shot_time_s = b.shot_time_s.data() + first;
    const bool first_slot = slot.disturbance_index == 0;
    batch.force_body_n = (first_slot ? b.force_body_n : slot.force_body_n).data() + 3 * first;
    batch.torque_body_nm = (first_slot ? b.torque_body_nm : slot.torque_body_nm).data() + 3 * first;
    batch.shot_impulse_body_n_s = slot.shot_impulse_body_n_s.data() + 3 * first;
    batch.shot_duration_s = slot.shot_duration_s.data() + first;
  } else if (kind == RECOIL_KIND_TRIGGER) {
    batch.fire_time_s = b.fire_time_s.data() + first;
    batch.expected_shot_time_s = b.expected_shot_time_s.data() + first;
    batch.trigger = b.trigger.data() + first;
  } else if (kind == RECOIL_KIND_CONTROLLER) {
    batch.rotor_speed_cmd_rad_s = b.rotor_speed_cmd_rad_s.data() + static_cast<size_t>(rotor_count_) * first;
  } else {
    batch.action = b.action.data() + RECOIL_ACTION_SIZE * first;
    if (slot.instance->descriptor().flags & RECOIL_FLAG_PRIVILEGED) {
      if (mission_) show_next_shots(first, count);
      batch.fire_time_s = b.fire_time_s.data() + first;
      batch.expected_shot_time_s = b.expected_shot_time_s.data() + first;
      batch.shot_time_s = (mission_ ? b.privileged_shot_time_s : b.shot_time_s).data() + first;
      batch.shot_impulse_body_n_s = b.shot_impulse_body_n_s.data() + 3 * first;
      batch.shot_duration_s = b.shot_duration_s.data() + first;
    }
  }
  return batch;
}

void VecEnv::reset_all() {
  pool_->run([this](uint32_t t) {
    Chunk& chunk = *chunks_[t];
    std::vector<uint32_t> all(chunk.count);
    for (uint32_t i = 0; i < chunk.count; ++i) all[i] = i;
    reset_envs(chunk, all);
    if (mission_) show_fired_shots(chunk.first, chunk.count);
    const recoil_batch batch = make_batch(chunk.first, chunk.count, scenario_.timing.policy_dt_s, *trigger_);
    trigger_->instance->step(batch);
    check_trigger(chunk.first, chunk.count);
    for (uint32_t i = 0; i < chunk.count; ++i) write_observation(chunk.first + i, true);
  });
  std::fill(buffers_.episode_index.begin(), buffers_.episode_index.end(), 0u);
  std::fill(buffers_.ended.begin(), buffers_.ended.end(), EpisodeEnd::running);
  if (policy_) {
    std::vector<uint32_t> all(num_envs_);
    for (uint32_t i = 0; i < num_envs_; ++i) all[i] = i;
    policy_->instance->reset(make_batch(0, num_envs_, policy_step_s(scenario_), *policy_), all.data(), num_envs_);
  }
  ended_.clear();
}

void VecEnv::act() {
  if (!policy_) throw PluginError("this environment was built without a policy plugin");
  auto run_policy = [this](uint32_t first, uint32_t count) {
    const recoil_batch batch = make_batch(first, count, policy_step_s(scenario_), *policy_);
    policy_->instance->step(batch);
    // The ABI's [-1, 1], to rounding (kActionTolerance); NaN fails the test too.
    const float* action = buffers_.action.data();
    for (uint32_t i = first * RECOIL_ACTION_SIZE; i < (first + count) * RECOIL_ACTION_SIZE; ++i)
      if (!(std::abs(action[i]) <= 1.0f + kActionTolerance)) refuse_action(i / RECOIL_ACTION_SIZE);
  };
  if (policy_->instance->descriptor().flags & RECOIL_FLAG_PARALLEL_POLICY)
    pool_->run([&](uint32_t t) { run_policy(chunks_[t]->first, chunks_[t]->count); });
  else
    run_policy(0, num_envs_);
}

// The hot loop: one policy step of a chunk of environments. The buffers'
// data pointers are taken once (reloading them from the vectors was ~60
// instructions per environment), and every loop over the chunk does one
// stage for all its environments.
void VecEnv::step_chunk(Chunk& chunk) {
  EnvBuffers& b = buffers_;
  const TimingParams& timing = scenario_.timing;
  const double dt_s = timing.physics_dt_s();
  const AirframeParams& air = scenario_.airframe;
  const ActionParams& act = scenario_.action;
  const RewardParams& reward = scenario_.reward;
  const uint32_t first = chunk.first, count = chunk.count;
  const uint32_t rotors = rotor_count_;

  float* const action = b.action.data();
  double* const command = b.command.data();
  double* const step_force_body_n = b.step_force_body_n.data();
  const uint32_t* const step_in_episode = b.step_in_episode.data();

  const uint32_t queue_rows = action_queue_rows();
  for (uint32_t e = first; e < first + count; ++e) {
    float* a = action + RECOIL_ACTION_SIZE * e;
    if (((a[0] - a[0]) + (a[1] - a[1])) + (a[2] - a[2]) != 0.f)  // x − x: 0 for a finite x, NaN otherwise
      throw PluginError("non-finite action for env " + std::to_string(e) + " at step " +
                        std::to_string(step_in_episode[e]));
    for (uint32_t k = 0; k < RECOIL_ACTION_SIZE; ++k) a[k] = std::clamp(a[k], -1.f, 1.f);
    if (queue_rows > 1) {  // action latency: the controller gets the action of k steps ago
      float* queue = &b.action_queue[static_cast<size_t>(queue_rows) * RECOIL_ACTION_SIZE * e];
      const uint32_t step = step_in_episode[e], k = b.action_latency_steps[e];
      std::copy_n(a, RECOIL_ACTION_SIZE, queue + RECOIL_ACTION_SIZE * (step % queue_rows));
      a = step >= k ? queue + RECOIL_ACTION_SIZE * ((step - k) % queue_rows) : zero_action_.data();
    }
    command[4 * e + 0] = act.thrust_command_n(a[0]);
    command[4 * e + 1] = act.body_rate_command_rad_s(a[1]);
    command[4 * e + 2] = act.body_rate_command_rad_s(a[2]);
    command[4 * e + 3] = act.yaw_rate_rad_s;
    for (int k = 0; k < 3; ++k) step_force_body_n[3 * e + k] = 0;
  }

  // First-order rotor lag (rotor_lag_keep), exact for a command held over the sub-step.
  const double max_speed = air.max_rotor_speed_rad_s;
  const double rotor_speed_tolerance = rotor_speed_tolerance_;
  const uint32_t substeps = timing.physics_substeps;
  const double* const rotor_speed_cmd = b.rotor_speed_cmd_rad_s.data();
  double* const rotor_speed = b.rotor_speed_rad_s.data();
  const double* const rotor_lag_keep = b.rotor_lag_keep.data();
  const double* const thrust_coefficient = b.thrust_coefficient.data();
  double* const force_body_n = b.force_body_n.data();
  double* const torque_body_nm = b.torque_body_nm.data();
  const double* const attitude_wxyz = b.attitude_wxyz.data();
  double* const force_world_n = chunk.force_world_n.data();
  double* const torque_world_nm = chunk.torque_world_nm.data();
  const bool one_disturbance = disturbances_.size() == 1;
  for (uint32_t sub = 0; sub < substeps; ++sub) {
    if (mission_) show_landed_shots(first, count, dt_s);
    for (PluginSlot* slot : disturbances_) {
      const recoil_batch disturbance = make_batch(first, count, dt_s, *slot);
      slot->instance->step(disturbance);
    }
    if (drains_) drain_tank(chunk, dt_s);
    if (!host_rotor_commands_) {
      const recoil_batch control = make_batch(first, count, dt_s, *controller_);
      controller_->instance->step(control);
    }
    // One rotor's lag and thrust; inlined twice below, so that the four
    // rotors of a quadrotor unroll.
    // The ABI's [0, max_speed] (to rounding), NaN and infinities included, in
    // one test per environment: the commands' summed distance from the range
    // is 0 inside it, positive outside it and NaN for a NaN.
    const auto spin_up = [&](uint32_t e, uint32_t rotor_count, double* thrust_n) {
      double outside = 0.0;
      for (uint32_t r = 0; r < rotor_count; ++r) {
        const double commanded = rotor_speed_cmd[rotor_count * e + r];
        const double target = std::clamp(commanded, 0.0, max_speed);
        outside += std::abs(commanded - target);
        double& speed = rotor_speed[rotor_count * e + r];
        speed = target + (speed - target) * rotor_lag_keep[e];
        thrust_n[r] = thrust_coefficient[e] * speed * speed;
      }
      if (!(outside <= rotor_speed_tolerance)) refuse_rotor_speed(e);
    };
    // In two passes (the rotors, then the wrench): one loop over both was one
    // long dependency chain per environment.
    double* const rotor_thrust_n = chunk.rotor_thrust_n.data();
    for (uint32_t local = 0; local < count; ++local) {
      if (rotors == 4)
        spin_up(first + local, 4, rotor_thrust_n + 4 * local);
      else
        spin_up(first + local, rotors, rotor_thrust_n + rotors * local);
    }
    for (uint32_t local = 0; local < count; ++local) {
      const uint32_t e = first + local;
      const double* thrust_n = rotor_thrust_n + rotors * local;
      double* fd = force_body_n + 3 * e;
      double* td = torque_body_nm + 3 * e;
      if (one_disturbance) {
        // x − x is 0 for a finite x and NaN otherwise: one test for all six.
        const double non_finite = ((fd[0] - fd[0]) + (fd[1] - fd[1]) + (fd[2] - fd[2])) +
                                  ((td[0] - td[0]) + (td[1] - td[1]) + (td[2] - td[2]));
        if (non_finite != 0.0) refuse_disturbance(*disturbances_.front(), fd, td, e);
      } else {
        for (PluginSlot* slot : disturbances_) {
          const bool first_slot = slot->disturbance_index == 0;
          const double* f = first_slot ? fd : &slot->force_body_n[3 * e];
          const double* t = first_slot ? td : &slot->torque_body_nm[3 * e];
          for (int k = 0; k < 3; ++k)
            if (!std::isfinite(f[k]) || !std::isfinite(t[k])) refuse_disturbance(*slot, f, t, e);
          if (!first_slot)
            for (int k = 0; k < 3; ++k) {
              fd[k] += f[k];
              td[k] += t[k];
            }
        }
      }
      const Wrench w = mixer_.wrench_from_thrusts(thrust_n);
      const double force_body[3] = {fd[0], fd[1], fd[2] + w.thrust_n};
      const double torque_body[3] = {w.torque_nm[0] + td[0], w.torque_nm[1] + td[1], w.torque_nm[2] + td[2]};
      rotate_by_quaternion(attitude_wxyz + 4 * e, force_body, force_world_n + 3 * local, torque_body,
                           torque_world_nm + 3 * local);
      // The step's mean disturbance force; x / 1 is x, so one sub-step skips the division.
      for (int k = 0; k < 3; ++k) step_force_body_n[3 * e + k] += substeps == 1 ? fd[k] : fd[k] / substeps;
    }
    chunk.world->apply_all(0, static_cast<int>(count), force_world_n, torque_world_nm);
    chunk.world->step(dt_s);
    chunk.world->read_states(0, static_cast<int>(count), &b.position_m[3 * first], &b.velocity_m_s[3 * first],
                             &b.attitude_wxyz[4 * first], &b.body_rate_rad_s[3 * first]);
    // From the step count, not by summing dt, so t stays on the grid.
    const double step_fraction = double(sub + 1) / substeps;
    double* const time_s = b.time_s.data();
    for (uint32_t e = first; e < first + count; ++e) time_s[e] = timing.policy_dt_s * (step_in_episode[e] + step_fraction);
  }

  // Termination and reward: the task (task.cpp, docs/model.md §4).
  chunk.ended_local.clear();
  chunk.ended.clear();
  {
    uint32_t* const steps_done = b.step_in_episode.data();
    double* const step_rotor_speed = b.step_rotor_speed_rad_s.data();
    const double* const position = b.position_m.data();
    const double* const velocity = b.velocity_m_s.data();
    const double* const body_rate = b.body_rate_rad_s.data();
    const double* const time_s = b.time_s.data();
    const double* const shot_time_s = b.shot_time_s.data();
    float* const step_reward_out = b.reward.data();
    double* const episode_return = b.episode_return.data();
    EpisodeEnd* const ended = b.ended.data();
    std::copy_n(rotor_speed + static_cast<size_t>(rotors) * first, static_cast<size_t>(rotors) * count,
                step_rotor_speed + static_cast<size_t>(rotors) * first);
    for (uint32_t local = 0; local < count; ++local) {
      const uint32_t e = first + local;
      steps_done[e] += 1;
      const double* p = position + 3 * e;
      const double* v = velocity + 3 * e;
      const double* w = body_rate + 3 * e;
      const EpisodeEnd end = episode_end(p, v, w, steps_done[e], timing.episode_steps, reward);
      const double r = step_reward(end, p, action + RECOIL_ACTION_SIZE * e, attitude_wxyz + 4 * e,
                                   time_s[e] - shot_time_s[e], timing.policy_dt_s, reward, scenario_.aim);
      step_reward_out[e] = static_cast<float>(r);
      episode_return[e] += r;
      ended[e] = end;
      if (end != EpisodeEnd::running) {
        chunk.ended_local.push_back(local);
        chunk.ended.push_back({e, b.episode_index[e], steps_done[e], episode_return[e], end, time_s[e],
                               end == EpisodeEnd::diverged ? divergence_detail(p, v, w) : std::string()});
      }
    }
  }

  // An ended episode keeps its last observation in final_observation (for
  // bootstrapping at a time limit; its o_t is the previous step's), then
  // restarts. The trigger runs once, at the new time, for every environment.
  for (uint32_t local : chunk.ended_local) {
    const uint32_t e = first + local;
    write_observation(e, false);
    const size_t offset = static_cast<size_t>(observation_size_) * e;
    std::copy_n(&b.observation[offset], observation_size_, &b.final_observation[offset]);
    b.episode_index[e] += 1;
  }
  reset_envs(chunk, chunk.ended_local);
  if (mission_) show_fired_shots(first, count);
  const recoil_batch trigger = make_batch(first, count, timing.policy_dt_s, *trigger_);
  trigger_->instance->step(trigger);
  check_trigger(first, count);
  write_observations(first, count);
}

void VecEnv::step() {
  pool_->run([this](uint32_t t) { step_chunk(*chunks_[t]); });
  ended_.clear();
  for (const auto& chunk : chunks_) ended_.insert(ended_.end(), chunk->ended.begin(), chunk->ended.end());
  if (policy_ && !ended_.empty()) {
    std::vector<uint32_t> envs;
    for (const auto& e : ended_) envs.push_back(e.env);
    policy_->instance->reset(make_batch(0, num_envs_, policy_step_s(scenario_), *policy_), envs.data(),
                             static_cast<uint32_t>(envs.size()));
  }
}

}  // namespace recoil
