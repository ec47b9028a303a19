// VecEnv's private parts, shared by vec_env.cpp (the step) and
// vec_env_state.cpp (snapshots and episode clocks).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "recoil/core/vec_env.hpp"

namespace recoil {

struct VecEnv::PluginSlot {
  std::unique_ptr<PluginInstance> instance;
  uint32_t state_size = 0;
  std::vector<double> state;
  std::vector<uint64_t> rng;
};

struct VecEnv::Chunk {
  uint32_t first = 0, count = 0;
  std::unique_ptr<BulletWorld> world;
  std::vector<uint32_t> ended_local;  // scratch, reserved once
  std::vector<EpisodeSummary> ended;
};

}  // namespace recoil
