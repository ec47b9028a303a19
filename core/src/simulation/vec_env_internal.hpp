// VecEnv's private parts, shared by vec_env.cpp (the step), episode_draws.cpp
// (each episode's random schedule), vec_env_observation.cpp, plugin_bench.cpp
// and vec_env_state.cpp (snapshots and episode clocks).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "recoil/core/vec_env.hpp"

namespace recoil {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Plugin slot k's stream is kPluginStreamBase + kind; the disturbances after
// the first take kExtraDisturbanceStreamBase + index (the first keeps its
// stream, so a scenario with one disturbance draws what it always drew).
enum StreamSlot : uint32_t {
  kInitialStream = 0,
  kNoiseStream = 1,
  kPluginStreamBase = 2,
  kExtraDisturbanceStreamBase = 64,
  kEpisodeVariationStream = 1024  // faults, the real airframe, the latency: docs/scenarios.md
};

struct VecEnv::PluginSlot {
  std::unique_ptr<PluginInstance> instance;
  uint32_t state_size = 0;
  std::vector<double> state;
  std::vector<uint64_t> rng;
  // A disturbance's own outputs: the first writes straight into the host's
  // force and torque; the others here, added to them.
  uint32_t disturbance_index = 0;
  std::vector<double> force_body_n, torque_body_nm;   // [3] each, disturbances after the first
  std::vector<double> shot_impulse_body_n_s, shot_duration_s;  // [3], [1] every disturbance, written at reset
};

struct VecEnv::Chunk {
  uint32_t first = 0, count = 0;
  std::unique_ptr<BulletWorld> world;
  std::vector<uint32_t> ended_local;  // scratch, reserved once
  std::vector<EpisodeSummary> ended;
  // Scratch of the step: each rotor's thrust (N), and what the step applies to each body (world frame).
  std::vector<double> rotor_thrust_n, force_world_n, torque_world_nm;
};

}  // namespace recoil
