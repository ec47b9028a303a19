// checkpoint.pt: everything needed to continue a training bit for bit.
//
// The environments are stored as their state snapshot (VecEnv::snapshot:
// buffers, plugin state, random streams, Bullet's bodies), which --resume
// restores into freshly built ones: nothing is replayed, and the file does not
// grow with the epochs. A run stopped and resumed therefore follows the same
// path as one that never stopped, whether it stopped on a periodic checkpoint
// or on Ctrl-C in between (same seed, same thread count).
//
// Contents: format/version, the identity of the training (the resolved
// scenario and [train] section, so a checkpoint from another network,
// observation size or seed is refused), epoch, samples, wall time, learning
// rate, actor/critic/log-std weights, Adam's state, both running normalisers,
// the torch generator state, the environments' snapshot and reporting state,
// the epoch at which a quality check ended the training (train.stop_at_p_x_m).
// Format versions 1 (which stored the actions since the last environment
// rebuild, to replay them) and 2 (without the quality stop) are refused with
// a message saying so.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <ATen/core/Generator.h>
#include <toml++/toml.h>
#include <torch/optim/adam.h>

#include "recoil/learning/networks.hpp"
#include "recoil/learning/running_normalizer.hpp"

namespace recoil::learning {

inline constexpr int64_t kCheckpointFormatVersion = 3;
inline constexpr const char* kCheckpointFormat = "recoil-ppo-checkpoint";

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The trainer's progress that is not a tensor.
struct TrainingProgress {
  uint32_t epoch = 0;     // epochs completed
  uint64_t samples = 0;   // environment steps taken in training
  double wall_s = 0;      // training wall time so far, over every run
  double learning_rate = 0;
  uint32_t env_seed_epoch = 0;                // epoch at which the environments were last rebuilt
  std::vector<uint8_t> environment_snapshot;  // VecEnv::snapshot() at this epoch
  double mean_return = std::numeric_limits<double>::quiet_NaN();  // last reported, carried over empty epochs
  double mean_episode_length = std::numeric_limits<double>::quiet_NaN();
  uint32_t quality_met_epoch = 0;  // > 0: a quality check met train.stop_at_p_x_m there (the training is over)
};

// Views of the trainer's state, read by save and written by load.
struct CheckpointState {
  std::vector<std::string> identity;  // "key = value" lines; see training_identity()
  // "key = value" lines of keys at their defaults (training_identity() of
  // default_training_document(), train_config.hpp):
  // a key the checkpoint lacks, because it was added to recoil after the
  // checkpoint was written, is no difference when this run has it at its
  // default, since a key's default is the behaviour from before it existed.
  std::vector<std::string> identity_defaults;
  ActorCritic networks{nullptr};
  torch::optim::Adam* optimizer = nullptr;
  RunningNormalizer* observation_stats = nullptr;
  RunningNormalizer* value_stats = nullptr;
  at::Generator generator;
  TrainingProgress* progress = nullptr;
  // train.quality_actor_average_epochs > 0: the actor's weight average the
  // checks fly (saved, and required on load, only when set).
  Mlp averaged_actor{nullptr};
};

// The resolved scenario as sorted "dotted.key = value" lines, without what may
// change between runs of one training: train.epochs, train.checkpoint_every,
// the policy slot (training ignores it) and scenario.episodes.
std::vector<std::string> training_identity(const toml::table& resolved_scenario);

// Written atomically (temporary file, then rename).
void save_checkpoint(const std::string& path, const CheckpointState& state);

// Checks format, version and identity before touching `state`; a corrupt
// file, or one from another training, throws CheckpointError saying why.
// Differences in thread counts only warn (returned), since the run still
// continues correctly, just not bit-identically.
std::vector<std::string> load_checkpoint(const std::string& path, CheckpointState& state);

// The identity lines of the training a checkpoint belongs to (tools, the fuzz target).
std::vector<std::string> checkpoint_identity(const std::string& path);

// Only the weights (tools, tests): `networks` must have the checkpoint's shape.
void load_checkpoint_networks(const std::string& path, ActorCritic& networks);

}  // namespace recoil::learning
