// `recoil rollout`: run a scenario with its policy plugin and record every
// environment's trajectory.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil {

// The columns of timeseries.csv, in order. Row k of an episode holds the state
// at t = k·policy_dt (before the step), the action chosen from it, the trigger
// the policy saw, the mean disturbance force over the step (body frame) and
// the rotor speeds at the end of the step.
extern const char* const kTimeseriesColumns;

struct RolloutResult {
  uint64_t steps = 0;                      // policy steps taken (per env)
  std::vector<EpisodeSummary> episodes;    // every recorded episode
  std::vector<EpisodeSummary> diverged;    // those that ran away
};

// Writes out_dir/timeseries.csv and out_dir/scenario.toml (the resolved
// configuration). `progress` prints a line to stderr every few seconds.
RolloutResult run_rollout(const Scenario& scenario, PluginRegistry& registry, const std::string& out_dir,
                          bool progress = true);

// The scenario's resolved TOML with every plugin's configuration, defaults included.
toml::table resolved_scenario(VecEnv& env);

// Appends one timeseries row per recorded environment (state before the step).
class TimeseriesRecorder {
 public:
  explicit TimeseriesRecorder(const VecEnv& env);
  void before_step(const VecEnv& env, uint32_t episodes_to_record);  // snapshot t, state, action, trigger
  void after_step(const VecEnv& env, std::string& out);             // complete rows and format them

 private:
  std::vector<uint8_t> recording_;
  std::vector<double> rows_;  // per env: the columns known before the step
  std::vector<uint32_t> episode_, step_;
};

}  // namespace recoil
