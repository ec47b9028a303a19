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

// A generous size of one timeseries.csv row (28 numbers in shortest
// round-trip form): the measured average on the shipped scenarios is below it.
inline constexpr uint64_t kTimeseriesBytesPerRow = 400;

// Throws std::runtime_error if the rollout's timeseries (at most envs ×
// episodes × episode_steps rows of kTimeseriesBytesPerRow) would not fit in
// the free space where out_dir is.
void check_rollout_output_fits(const Scenario& scenario, const std::string& out_dir);

// Writes out_dir/timeseries.csv and out_dir/scenario.toml (the resolved
// configuration), after check_rollout_output_fits(). `progress` prints a
// line to stderr every few seconds.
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
