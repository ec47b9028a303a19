// The vector environment: N airframes in Bullet, with the scenario's
// disturbance, trigger and controller plugins (and optionally its policy),
// stepped in lock-step one policy step at a time. Host-owned
// structure-of-arrays buffers; nothing is allocated per step.
//
// One step(): actions (normalised, clamped to [−1, 1]) → commands →
// physics sub-steps {disturbance, controller, rotors, Bullet} → reward,
// termination → automatic reset of ended environments → trigger →
// observations. Each worker thread owns one Bullet world and a contiguous
// range of environments; results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "recoil/core/airframe.hpp"
#include "recoil/core/bullet_world.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/thread_pool.hpp"

namespace recoil {

// The largest |o_t| a trigger plugin may return (its values enter the observation).
inline constexpr double kMaxTrigger = 1e6;

enum class EpisodeEnd : uint8_t { running = 0, time_limit = 1, crashed = 2, diverged = 3 };
const char* episode_end_name(EpisodeEnd end);

// Per-environment arrays, row-major (index env * width + component).
struct EnvBuffers {
  // Episode clock and the shot schedule (docs/model.md §3).
  std::vector<double> time_s, fire_time_s, expected_shot_time_s, shot_time_s;
  // What the disturbance says, in reset(), its shots will deliver (privileged facts).
  std::vector<double> shot_impulse_body_n_s, shot_duration_s;  // [3], [1]
  std::vector<uint32_t> step_in_episode, episode_index;
  // Rigid-body state: position relative to the set point, world frame.
  std::vector<double> position_m, velocity_m_s, attitude_wxyz, body_rate_rad_s;
  std::vector<double> rotor_speed_rad_s, rotor_speed_cmd_rad_s;
  std::vector<double> command;                 // [4] f_a N, ω_ref x,y,z rad/s
  std::vector<double> force_body_n, torque_body_nm;  // this sub-step's disturbance
  std::vector<double> trigger;                 // o_t at time_s
  // Over the last policy step, kept across resets for logging.
  std::vector<double> step_force_body_n;       // [3] mean disturbance force
  std::vector<double> step_rotor_speed_rad_s;  // [4] rotor speeds at the end of the step
  // Learning interface.
  std::vector<float> observation;              // [observation_size]
  std::vector<float> action;                   // [3] in [−1, 1]
  std::vector<float> reward;
  std::vector<EpisodeEnd> ended;               // why the episode ended in the last step (running if not)
  std::vector<float> final_observation;        // [observation_size] the last observation of an ended episode
  std::vector<double> episode_return;          // running sum of rewards of the current episode
};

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
  const Scenario& scenario() const { return scenario_; }
  const recoil_setup& setup() const { return setup_; }
  EnvBuffers& buffers() { return buffers_; }
  const EnvBuffers& buffers() const { return buffers_; }
  bool has_policy() const { return policy_ != nullptr; }
  PluginInstance* plugin(recoil_plugin_kind kind);

  // Starts a new episode in every environment.
  void reset_all();
  // Fills buffers().action from the policy plugin.
  void act();
  // Advances every environment one policy step using buffers().action.
  void step();
  // Episodes that ended in the last step().
  const std::vector<EpisodeSummary>& ended_episodes() const { return ended_; }

 private:
  struct Chunk;
  struct PluginSlot;
  recoil_batch make_batch(uint32_t first, uint32_t count, double dt_s, PluginSlot& slot);
  void step_chunk(Chunk& chunk);
  void reset_envs(Chunk& chunk, const std::vector<uint32_t>& local_envs);
  void write_observation(uint32_t env, bool fill_history);
  void sample_initial_state(uint32_t env, RigidBodyState& state);
  void check_trigger(uint32_t first, uint32_t count) const;

  Scenario scenario_;
  uint32_t num_envs_;
  uint32_t observation_size_;
  recoil_setup setup_{};
  Mixer mixer_;
  EnvBuffers buffers_;
  std::vector<std::unique_ptr<PluginSlot>> slots_;
  PluginSlot* disturbance_ = nullptr;
  PluginSlot* trigger_ = nullptr;
  PluginSlot* controller_ = nullptr;
  PluginSlot* policy_ = nullptr;
  std::vector<uint64_t> initial_rng_, noise_rng_;
  std::vector<std::unique_ptr<Chunk>> chunks_;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<EpisodeSummary> ended_;
};

// Builds the recoil_setup handed to plugins.
recoil_setup make_setup(const Scenario& scenario);

// Opens a scenario's plugin for one slot and checks its configuration.
struct ResolvedPlugin {
  std::shared_ptr<PluginLibrary> library;
  PluginConfig config;
};
ResolvedPlugin resolve_plugin(const Scenario& scenario, PluginRegistry& registry, recoil_plugin_kind kind,
                              Diagnostics& diagnostics);

// Seeds the stream of (scenario seed, slot, environment).
uint64_t stream_seed(uint64_t seed, uint32_t slot, uint32_t env);

}  // namespace recoil
