// What the replay page and the recording show (ReplayData, recoil/core/replay.hpp),
// made from what the pipeline has: the evaluations just flown, or a finished
// run folder read back (`recoil replay DIR`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "recoil/core/replay.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/evaluation.hpp"

namespace recoil {

// The episodes `evaluate_policy` kept rows for (PolicyEvaluation::rows).
ReplayData replay_from_evaluations(const std::vector<PolicyEvaluation>& runs, const Scenario& scenario,
                                   uint64_t episodes_in_run, const std::string& command);

// Reads a finished run folder: timeseries.csv of `recoil eval` (a policy
// column first) or of `recoil rollout`, and episodes.csv and scenario.toml
// when there. Throws std::runtime_error on a folder without them or without
// rows. Keeps the first episodes that fit `max_samples`.
ReplayData read_run_folder(const std::string& dir, uint64_t max_samples = kReplayMaxSamples);

}  // namespace recoil
