// train.initial_policy: a training that starts from a policy file's actor
// and observation statistics (fine-tuning) rather than from fresh weights.
#pragma once

#include <string>

#include "recoil/learning/networks.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/running_normalizer.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {

// The statistics of an initial policy count as this many observation rows,
// so the new scenario's observations move them over tens of epochs rather
// than at once (the actor reads them through the normaliser).
inline constexpr double kInitialPolicyObservationRows = 1e6;

// Copies train.initial_policy's actor weights into networks' actor (with
// train.rescale_initial_policy_actions its output rows scaled so that it
// commands the same physical values under `here`'s action scaling) and, with
// train.normalize_observation, restores its statistics into
// observation_stats; with train.initial_observation_statistics those
// statistics instead, the first layers compensated so the actor acts as
// before. A policy `here` cannot start (another observation, network, rate,
// ...) is a TrainError naming scenario_file and every problem.
void start_from_policy(const TrainConfig& config, const std::string& scenario_file, const PolicyDescription& here,
                       ActorCritic& networks, RunningNormalizer& observation_stats);

}  // namespace recoil::learning
