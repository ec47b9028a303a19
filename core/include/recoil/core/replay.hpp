// What a run looks like: the replay page (replay.html, one self-contained
// file with three.js and uPlot inlined, opened from disk) and the recording
// for Foxglove (episodes.mcap). `recoil eval`, `run` and `rollout` write them
// beside their results; `recoil replay DIR` makes them from a run folder.
// docs/replay.md describes both. What they show comes in as ReplayData:
// recoil/pipeline/replay_input.hpp makes it from evaluations or a run folder.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/airframe_params.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/timeseries_row.hpp"

namespace recoil {

// One policy flying one episode: a row per policy step, in step order.
struct ReplayTrack {
  uint32_t policy = 0;   // index into ReplayData::policies
  uint32_t episode = 0;  // index into ReplayData::episodes
  std::vector<TimeseriesRow> rows;
  bool lost = false;      // ended beyond the error bound before the time limit
  bool diverged = false;  // lost because the simulation ran away (a rollout knows; eval counts it as lost)
};

// The rotors an airframe is drawn with (airframe.rotors): body-frame
// positions and spins, s = ±1 (yaw reaction torque s c_q f on the body, so
// the rotor itself turns about −s z: s = +1 clockwise seen from above).
struct ReplayAirframe {
  std::vector<double> rotor_position_m;  // [3 N]
  std::vector<double> rotor_spin;        // [N]
  uint32_t rotor_count() const { return static_cast<uint32_t>(rotor_spin.size()); }
};
ReplayAirframe replay_airframe(const AirframeParams& airframe);
// An airframe known only by its rotor count and arm: quad_x for 4, hex_x for
// 6, else N rotors evenly round from 0° with alternating spins.
ReplayAirframe replay_airframe(uint32_t rotor_count, double arm_length_m);
// The rotors of a resolved scenario's [airframe] (a layout name or a list of
// { position_m, spin }); none (the rows' count decides) when it has no rotors key.
ReplayAirframe replay_airframe(const toml::table& resolved_scenario, double arm_length_m);

struct ReplayData {
  std::string title;    // the scenario's name
  std::string command;  // what made the run
  double dt_s = 0.01;   // policy step
  double arm_length_m = 0.28;
  double max_error_m = 3.0;           // e_m: a lost airframe left this sphere around the set point
  std::vector<std::string> policies;  // in table order
  std::vector<ReplayAirframe> airframes;  // per policy; a policy without one is drawn as replay_airframe(N, arm)
  std::vector<std::string> episodes;  // labels of the episodes kept ("episode 3", "env 2 episode 0")
  uint64_t episodes_in_run = 0;       // episodes per policy in the run; more than episodes.size() when decimated
  std::vector<ReplayTrack> tracks;
  // What the reader left out, for the command to print: an episode whose
  // positions stop being finite is drawn up to the row before ("file: policy
  // X episode 3: position not finite from step 120 ...").
  std::vector<std::string> warnings;
};

// A page holds at most this many samples (policies × episodes × steps): the
// paper's run has 24 000. At 50 bytes a sample (docs/replay.md) this keeps a
// page under 5 MB.
constexpr uint64_t kReplayMaxSamples = 50000;

// How many episodes of each policy a page keeps: all of them when they fit,
// else the first ones that do; 0 when not even one does.
uint64_t replay_episodes_that_fit(uint64_t policies, uint64_t episodes, uint64_t steps_per_episode,
                                  uint64_t max_samples = kReplayMaxSamples);

// "shows the first 16 of 1000 episodes ..." when episodes were left out, else "".
std::string replay_decimation_note(const ReplayData& data);

// The folder of the page's template and scripts: <prefix>/share/recoil/replay
// beside <prefix>/bin/recoil, in the build tree and in an install alike.
std::string replay_asset_dir();
// Throws std::runtime_error naming the folder if the page's files are missing.
void check_replay_assets();

// The page, one HTML text with everything inlined. Throws on no tracks.
std::string replay_page(const ReplayData& data);

// The recording: one set of topics per policy and episode with Foxglove's
// well-known JSON schemas (docs/replay.md lists them); log times are the
// simulation clock.
void write_episodes_mcap(const ReplayData& data, std::ostream& out);
// The same into `file`; a failed write names the file and the reason.
void write_episodes_mcap(const ReplayData& data, OutputFile& file);

// Policy p's airframe: airframes[p], else one of its rows' rotor count.
ReplayAirframe airframe_of_policy(const ReplayData& data, uint32_t policy);
// The most rotors any row holds (the aux channels rotor_1..rotor_N of the page).
uint32_t replay_rotor_channels(const ReplayData& data);
// ,"airframes":[{"rotors":[[x, y, z, spin], ...]}, ...] one per policy.
void append_airframes_json(std::string& json, const ReplayData& data);

// DIR/replay.html and DIR/episodes.mcap as temporary files, for the caller to
// commit with its other results.
struct ReplayOutputs {
  std::unique_ptr<OutputFile> page, recording;
  void commit();
};
ReplayOutputs write_replay_outputs(const ReplayData& data, const std::string& dir, bool page, bool mcap);

}  // namespace recoil
