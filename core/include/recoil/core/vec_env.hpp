// The vector environment: N airframes in Bullet, with the scenario's
// disturbances (summed), trigger and controller plugins (and optionally its policy),
// stepped in lock-step one policy step at a time. Host-owned
// structure-of-arrays buffers; nothing is allocated per step.
//
// One step(): actions (normalised, clamped to [−1, 1]) → commands →
// physics sub-steps {disturbances, controller, rotors, Bullet} → reward,
// termination → automatic reset of ended environments → trigger →
// observations. Each worker thread owns one Bullet world and a contiguous
// range of environments; results do not depend on the thread count.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "recoil/core/airframe_params.hpp"
#include "recoil/core/bullet_world.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/task.hpp"
#include "recoil/core/thread_pool.hpp"

namespace recoil {

// What the host accepts from each kind of plugin (plugin_abi.h); anything
// else, NaN and infinities included, is a PluginError naming the plugin, the
// environment, the time and the value:
//   disturbance  finite force and torque (any size: a run-away state is a diverged episode)
//   trigger      |o_t| <= kMaxTrigger (its values enter the observation)
//   controller   rotor speeds in [0, max_rotor_speed], to kRotorSpeedRelativeTolerance × max
//   policy       actions in [-1, 1], to kActionTolerance
inline constexpr double kMaxTrigger = 1e6;
inline constexpr float kActionTolerance = 1e-6f;               // about 8 float ulps at 1
inline constexpr double kRotorSpeedRelativeTolerance = 1e-9;   // of airframe.max_rotor_speed_rad_s


// Per-environment arrays, row-major (index env * width + component).
struct EnvBuffers {
  // Episode clock and the shot schedule (docs/model.md §3).
  std::vector<double> time_s, fire_time_s, expected_shot_time_s, shot_time_s;
  // Privileged facts of the episode, summed over the disturbances at reset.
  std::vector<double> shot_impulse_body_n_s;   // [3] N s, body frame
  std::vector<double> shot_duration_s;         // [1] s, the longest first shot; 0 if none
  // A mission of several shots ([shot] shots_max > 1; empty otherwise): every
  // shot's fire, expected and landing time, +inf past the episode's count or
  // for a fault. fire_time_s, expected_shot_time_s and shot_time_s above then
  // hold the shot the plugins see now: the trigger the latest whose warning
  // has opened, the disturbances the latest that has landed (before either,
  // the first one with that time).
  std::vector<double> mission_fire_time_s, mission_expected_shot_time_s, mission_shot_time_s;  // [kMaxMissionShots]
  // The shot_time_s a privileged policy reads in a mission: the next shot not
  // yet over (landing + shot_duration_s ahead), else the latest landed.
  std::vector<double> privileged_shot_time_s;  // [1]
  // The water left in the tank ([payload]), kg; mass_kg drops with it.
  std::vector<double> water_mass_kg;
  std::vector<uint32_t> step_in_episode, episode_index;
  // The real airframe of the episode (scenario [variation]; the nominal one by default).
  std::vector<double> mass_kg, inertia_kg_m2;  // [1], [3] principal, body frame
  std::vector<double> thrust_coefficient;      // [1] c_f, N / (rad/s)²
  std::vector<double> rotor_lag_keep;          // [1] exp(−dt / τ) of the rotor lag per physics sub-step; 0: no lag
  // Action latency (action.latency_steps): this episode's k, and the last
  // k_max + 1 actions, the one of step s at row s mod (k_max + 1).
  std::vector<uint32_t> action_latency_steps;  // [1]
  std::vector<float> action_queue;             // [(k_max + 1) · 3]
  // Rigid-body state: position relative to the set point, world frame.
  std::vector<double> position_m, velocity_m_s, attitude_wxyz, body_rate_rad_s;
  std::vector<double> rotor_speed_rad_s, rotor_speed_cmd_rad_s;  // [rotor_count]
  std::vector<double> command;                 // [4] f_a N, ω_ref x,y,z rad/s
  std::vector<double> force_body_n, torque_body_nm;  // this sub-step's disturbances, summed
  std::vector<double> trigger;                 // o_t at time_s
  // Over the last policy step, kept across resets for logging.
  std::vector<double> step_force_body_n;       // [3] mean disturbance force
  std::vector<double> step_rotor_speed_rad_s;  // [rotor_count] rotor speeds at the end of the step
  // Learning interface.
  std::vector<float> observation;              // [observation_size]
  std::vector<float> action;                   // [3] in [−1, 1]
  std::vector<float> reward;
  std::vector<EpisodeEnd> ended;               // why the episode ended in the last step (running if not)
  std::vector<float> final_observation;        // [observation_size] the last observation of an ended episode
  std::vector<double> episode_return;          // running sum of rewards of the current episode
};

// Calls f(name, buffer) for every member of EnvBuffers, in the order a state
// snapshot stores them. A new buffer is one line here (vec_env_state.cpp
// refuses to compile while a member is missing).
template <class Buffers, class F>
constexpr void for_each_env_buffer(Buffers& b, F&& f) {
  f("time_s", b.time_s);
  f("fire_time_s", b.fire_time_s);
  f("expected_shot_time_s", b.expected_shot_time_s);
  f("shot_time_s", b.shot_time_s);
  f("shot_impulse_body_n_s", b.shot_impulse_body_n_s);
  f("shot_duration_s", b.shot_duration_s);
  f("mission_fire_time_s", b.mission_fire_time_s);
  f("mission_expected_shot_time_s", b.mission_expected_shot_time_s);
  f("mission_shot_time_s", b.mission_shot_time_s);
  f("privileged_shot_time_s", b.privileged_shot_time_s);
  f("water_mass_kg", b.water_mass_kg);
  f("step_in_episode", b.step_in_episode);
  f("episode_index", b.episode_index);
  f("mass_kg", b.mass_kg);
  f("inertia_kg_m2", b.inertia_kg_m2);
  f("thrust_coefficient", b.thrust_coefficient);
  f("rotor_lag_keep", b.rotor_lag_keep);
  f("action_latency_steps", b.action_latency_steps);
  f("action_queue", b.action_queue);
  f("position_m", b.position_m);
  f("velocity_m_s", b.velocity_m_s);
  f("attitude_wxyz", b.attitude_wxyz);
  f("body_rate_rad_s", b.body_rate_rad_s);
  f("rotor_speed_rad_s", b.rotor_speed_rad_s);
  f("rotor_speed_cmd_rad_s", b.rotor_speed_cmd_rad_s);
  f("command", b.command);
  f("force_body_n", b.force_body_n);
  f("torque_body_nm", b.torque_body_nm);
  f("trigger", b.trigger);
  f("step_force_body_n", b.step_force_body_n);
  f("step_rotor_speed_rad_s", b.step_rotor_speed_rad_s);
  f("observation", b.observation);
  f("action", b.action);
  f("reward", b.reward);
  f("ended", b.ended);
  f("final_observation", b.final_observation);
  f("episode_return", b.episode_return);
}


struct EpisodeSummary {
  uint32_t env, episode, steps;
  double return_sum;
  EpisodeEnd end;
  double time_s;
  std::string detail;  // for diverged: what ran away
};

class VecEnv {
 public:
  // Opens and creates the scenario's plugins. `load_policy` = false leaves the
  // policy slot empty (the trainer supplies actions).
  VecEnv(const Scenario& scenario, PluginRegistry& registry, bool load_policy = true);
  ~VecEnv();

  uint32_t num_envs() const { return num_envs_; }
  uint32_t observation_size() const { return observation_size_; }
  uint32_t rotor_count() const { return rotor_count_; }
  const Scenario& scenario() const { return scenario_; }
  const recoil_setup& setup() const { return setup_; }
  EnvBuffers& buffers() { return buffers_; }
  const EnvBuffers& buffers() const { return buffers_; }
  bool has_policy() const { return policy_ != nullptr; }
  // The plugin of a slot; for DISTURBANCE the first of the list.
  PluginInstance* plugin(recoil_plugin_kind kind);
  // Every disturbance, in scenario order.
  std::vector<PluginInstance*> disturbance_plugins();

  // Starts a new episode in every environment.
  void reset_all();
  // Fills buffers().action from the policy plugin.
  void act();
  // Advances every environment one policy step using buffers().action.
  void step();
  // With `on`, step() does not call the controller plugin: the host writes
  // buffers().rotor_speed_cmd_rad_s before each step (a simulator bridge
  // whose rate loop runs elsewhere, `recoil sitl`). Off by default.
  void set_host_rotor_commands(bool on) { host_rotor_commands_ = on; }
  // Episodes that ended in the last step().
  const std::vector<EpisodeSummary>& ended_episodes() const { return ended_; }

  // Each plugin's step alone, `calls` times on the whole batch as it stands,
  // on this thread, each call from the plugin state it started with: wall
  // time per environment and call, ns (`recoil bench`). The plugins' outputs
  // are overwritten: for measurements only.
  struct PluginCost {
    std::string label;  // "controller 'rate_pid'"
    double ns_per_env = 0;
  };
  std::vector<PluginCost> time_plugins(uint32_t calls);

  // ---- model and state (vec_env_state.cpp) ----
  // The model is what the constructor fixed: the resolved scenario (without
  // seed, thread count, episodes and name, which do not change what a state
  // means), num_envs, the observation size and every plugin slot's name,
  // version, state size and resolved configuration. The state is everything
  // a step changes: every EnvBuffers array, each plugin slot's state and
  // random streams, the initial-state and noise streams, what Bullet keeps
  // per body, the episodes that ended in the last step.
  //
  // The model as "key = value" lines, and their FNV-1a 64 hash.
  std::vector<std::string> model_description() const;
  uint64_t model_hash() const;
  // The state as bytes (format: state_snapshot.hpp), between steps. The same
  // state gives the same bytes.
  std::vector<uint8_t> snapshot() const;
  // Puts this environment in the saved state, after which it continues
  // exactly as the one that was saved (whatever either's seed or thread
  // count). Throws SnapshotError, before changing anything, for a snapshot of
  // another model (naming the differences), a truncated or corrupt one.
  void restore(std::span<const uint8_t> snapshot);
  // Moves every environment's episode clock to start_step[env] policy steps
  // into its episode (< episode_steps), e.g. right after reset_all() so that
  // episodes do not all end together. Only the clocks move: the shot
  // schedule, the state and the observation stay as drawn; the trigger sees
  // the new time from the next step on. Throws std::invalid_argument.
  void stagger_episode_clocks(const std::vector<uint32_t>& start_step);

  // The newest frame of env's observation (RECOIL_OBS_FRAME_SIZE floats) as
  // it would read without sensor noise: a privileged view of the true state,
  // for a teacher during training (train.teacher_policy), never for a policy.
  void noise_free_frame(uint32_t env, float* out) const;

 private:
  struct Chunk;
  struct PluginSlot;
  recoil_batch make_batch(uint32_t first, uint32_t count, double dt_s, PluginSlot& slot);
  void step_chunk(Chunk& chunk);
  void reset_envs(Chunk& chunk, const std::vector<uint32_t>& local_envs);
  void write_observation(uint32_t env, bool fill_history);
  void write_observations(uint32_t first, uint32_t count);
  void sample_initial_state(uint32_t env, RigidBodyState& state);
  // A mission's further shots (episode_draws.cpp), after the first shot's draws.
  void draw_mission(uint32_t env, uint64_t* rng, uint64_t* variation_rng, double first_fire_s);
  // The mission shot the trigger sees at each environment's time_s, and the one
  // the disturbances see over [time_s, time_s + dt_s).
  void show_fired_shots(uint32_t first, uint32_t count);
  void show_landed_shots(uint32_t first, uint32_t count, double dt_s);
  void show_next_shots(uint32_t first, uint32_t count);
  // The water this sub-step's shots expel, |F| dt / jet speed, leaves the tank and the body.
  void drain_tank(Chunk& chunk, double dt_s);
  void check_trigger(uint32_t first, uint32_t count) const;
  // The PluginErrors for an output outside its range (cold, out of the hot loop).
  [[noreturn]] void refuse_action(uint32_t env) const;
  [[noreturn]] void refuse_rotor_speed(uint32_t env) const;
  [[noreturn]] void refuse_disturbance(const PluginSlot& slot, const double* force_body_n,
                                       const double* torque_body_nm, uint32_t env) const;
  std::string slot_label(size_t slot) const;
  template <class Env, class F>
  static void for_each_state_array(Env& env, F&& f);

  Scenario scenario_;
  uint32_t num_envs_;
  uint32_t observation_size_;
  uint32_t rotor_count_;
  recoil_setup setup_{};
  Mixer mixer_;
  double rotor_speed_tolerance_;  // rad/s beyond [0, max_rotor_speed] a controller may command (rounding)
  EnvBuffers buffers_;
  std::vector<std::unique_ptr<PluginSlot>> slots_;
  std::vector<PluginSlot*> disturbances_;
  PluginSlot* trigger_ = nullptr;
  PluginSlot* controller_ = nullptr;
  PluginSlot* policy_ = nullptr;
  std::vector<uint64_t> initial_rng_, noise_rng_, episode_variation_rng_;
  // Rows of each environment's action_queue: k_max + 1, 1 without latency.
  uint32_t action_queue_rows() const { return scenario_.action.latency_max_steps + 1; }
  std::array<float, RECOIL_ACTION_SIZE> zero_action_{};
  std::vector<double> hover_rotor_speed_rad_s_;  // [rotor_count]
  std::vector<std::unique_ptr<Chunk>> chunks_;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<EpisodeSummary> ended_;
  bool host_rotor_commands_ = false;
  bool mission_ = false;  // [shot] shots_max > 1
  bool drains_ = false;   // [payload] water_mass_kg > 0
};

// Builds the recoil_setup handed to plugins; its rotor arrays point into
// scenario.airframe, which must outlive it.
recoil_setup make_setup(const Scenario& scenario);

// Opens a scenario's plugin for one slot and checks its configuration.
struct ResolvedPlugin {
  std::shared_ptr<PluginLibrary> library;
  PluginConfig config;
};
// For DISTURBANCE, the first of the list.
ResolvedPlugin resolve_plugin(const Scenario& scenario, PluginRegistry& registry, recoil_plugin_kind kind,
                              Diagnostics& diagnostics);
ResolvedPlugin resolve_plugin(const Scenario& scenario, PluginRegistry& registry, const PluginChoice& choice,
                              recoil_plugin_kind kind, Diagnostics& diagnostics);
// Every plugin of the scenario: the disturbances, trigger, controller and (if
// `with_policy`) policy, in that order, with their kinds.
std::vector<std::pair<recoil_plugin_kind, ResolvedPlugin>> resolve_plugins(const Scenario& scenario,
                                                                           PluginRegistry& registry, bool with_policy,
                                                                           Diagnostics& diagnostics);

// Seeds the stream of (scenario seed, slot, environment).
uint64_t stream_seed(uint64_t seed, uint32_t slot, uint32_t env);

}  // namespace recoil
