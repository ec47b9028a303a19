// `recoil rollout`: run a scenario with its policy plugin and record every
// environment's trajectory.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "recoil/core/scenario.hpp"
#include "recoil/core/timeseries_row.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil {

// The columns of timeseries.csv, in order. Row k of an episode holds the state
// at t = k·policy_dt (before the step), the action chosen from it, the trigger
// the policy saw, the mean disturbance force over the step (body frame) and
// the rotor speeds at the end of the step.
// This is the quadrotor's header: rotor_1..rotor_4; timeseries_columns(N)
// gives any airframe's (rotor_1..rotor_N, N its rotor count).
extern const char* const kTimeseriesColumns;
std::string timeseries_columns(uint32_t rotor_count);
// The number of columns of a row before the rotor speeds (env … fd_z).
inline constexpr size_t kTimeseriesColumnsBeforeRotors = 24;

// Appends the row as timeseries.csv text (shortest round-trip numbers, '\n'
// included): its N rotor speeds, then `empty_rotor_cells` empty cells (an
// `eval` file whose policies fly airframes of more rotors than this one).
void append_timeseries_row(std::string& out, const TimeseriesRow& row, uint32_t empty_rotor_cells = 0);

struct RolloutResult {
  uint64_t steps = 0;                      // policy steps taken (per env)
  std::vector<EpisodeSummary> episodes;    // every recorded episode
  std::vector<EpisodeSummary> diverged;    // those that ran away
  std::string replay_note;                 // what the replay left out, if anything
};

struct RolloutOptions {
  bool progress = true;      // a line on stderr every few seconds
  bool replay_page = false;  // out_dir/replay.html (needs the page's files: replay.hpp)
  bool mcap = false;         // out_dir/episodes.mcap
  bool ulog = false;         // out_dir/ulog/<policy>_env<E>_episode<N>.ulg (docs/ulog.md)
  double ulog_accelerometer_noise_m_s2 = 0;  // σ of the logged accelerometer's white noise
};

// A generous size of one timeseries.csv row (28 numbers of a quadrotor in shortest
// round-trip form): the measured average on the shipped scenarios is below it.
inline constexpr uint64_t kTimeseriesBytesPerRow = 400;

// Throws std::runtime_error if the rollout's timeseries (at most envs ×
// episodes × episode_steps rows of kTimeseriesBytesPerRow) would not fit in
// the free space where out_dir is.
void check_rollout_output_fits(const Scenario& scenario, const std::string& out_dir);
// The same check for any count of rows (`rows_are` says how they were counted).
void check_timeseries_fits(const std::string& out_dir, uint64_t rows, const std::string& rows_are);

// Writes out_dir/timeseries.csv and out_dir/scenario.toml (the resolved
// configuration), and the replay page and recording if asked, after
// check_rollout_output_fits(). `progress` prints a line to stderr every few seconds.
RolloutResult run_rollout(const Scenario& scenario, PluginRegistry& registry, const std::string& out_dir,
                          const RolloutOptions& options = {});

// The scenario's resolved TOML with every plugin's configuration, defaults included.
toml::table resolved_scenario(VecEnv& env);

// Appends one timeseries row per recorded environment (state before the step).
class TimeseriesRecorder {
 public:
  explicit TimeseriesRecorder(const VecEnv& env);
  void before_step(const VecEnv& env, uint32_t episodes_to_record);  // snapshot t, state, action, trigger
  // Completes the rows and formats them into `out`; with `typed`, appends them there too.
  void after_step(const VecEnv& env, std::string& out, std::vector<TimeseriesRow>* typed = nullptr);

 private:
  std::vector<uint8_t> recording_;
  std::vector<TimeseriesRow> rows_;  // per env: the columns known before the step
};

}  // namespace recoil
