// The evaluation protocol of docs/model.md §5 and its metrics.
//
// Every policy flies the same episodes: one environment per episode, the
// same scenario and seed, so the same initial states, fire times, δ and shot
// forces (the streams of docs/scenarios.md do not depend on the policy).
// Metrics per episode, over its policy steps k = 0 … M−1:
//   p_j        = sqrt(mean_k e_j(k)²), the true RMSE per axis (the paper's
//                printed formula sums square roots: a typo)
//   p_norm     = |(p_x, p_y, p_z)|
//   effort     = Σ_k |u(k)|, u the normalised action in [−1, 1]³
//   peak_m     = max_k |e_p(k)| after the shot
//   recovery_s = time from the shot until |e_p| is back within the band for good;
//                +inf (never settled) for an episode that lost the airframe,
//                whether before or after the shot; 0 if no shot landed in it
//   pitch_at_shot_deg = pitch just before the shot lands (positive: nose down,
//                thrust tilted towards +x, against the recoil along −x)
//   aim_error_deg = angle between body x (the cannon) and aim.direction at the
//                instant the shot lands: attitude slerped (position lerped)
//                between the states at the start and the end of the policy
//                step containing shot_time_s (that step's start if the
//                episode ended in it); NaN if no shot landed in the
//                episode (no shot, or lost before it)
//   aim_elevation_deg, aim_azimuth_deg = its split: elevation of body x above
//                the world horizontal minus that of the aim (> 0: cannon above
//                the aim); azimuth about world z minus that of the aim
//                (> 0: counter-clockwise seen from above), in (−180, 180]
//   miss_m     = where a straight jet along body x from the airframe's position
//                at the shot crosses the plane perpendicular to the aim at the
//                target (set point + target_distance_m · aim), its distance
//                from the target; D tan(aim error) at the set point; +inf if
//                the jet never reaches that plane
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "recoil/core/provenance.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/pipeline/rollout.hpp"

namespace recoil {

// What one episode's metrics are computed from.
struct EpisodeTrace {
  double dt_s = 0.01;
  std::vector<std::array<double, 3>> position_m;  // e_p at the start of each step
  std::vector<std::array<double, 3>> action;      // normalised action of each step
  std::vector<double> pitch_rad;                  // at the start of each step
  std::vector<std::array<double, 4>> attitude_wxyz;  // body → world, at the start of each step
  std::array<double, 3> aim_direction{1, 0, 0};   // unit, world frame (aim.direction)
  double aim_target_distance_m = 10;              // aim.target_distance_m
  // The [action] scaling this policy flew with: action × these = N, rad/s
  // (a policy may fly with its own, `set` in its [[eval.policy]]).
  double max_collective_thrust_n = 30, max_body_rate_rad_s = 3;
  std::vector<double> trigger;                    // o_t the policy saw at each step
  double fire_time_s = 0, shot_time_s = 0;        // +inf: no shot
  double impulse_body_x_n_s = 0;                  // Σ fd_x dt: the shot as delivered
  bool crashed = false;                           // ended beyond e_m (or diverged) before the time limit
  bool diverged = false;                          // the integration ran away (rollout's exit code 3)
  double end_time_s = 0;                          // when the episode ended
  std::string end_detail;                         // for diverged: what ran away
};

struct EpisodeMetrics {
  double p_x = 0, p_y = 0, p_z = 0, p_norm = 0;
  double effort = 0;
  // After the shot / at the instant it lands; NaN if no shot landed in the
  // episode (a false alarm, shots = 0), recovery +inf if it never settled
  // (lost, before or after the shot, included).
  double peak_m = NAN;
  double recovery_s = NAN;
  double pitch_at_shot_deg = NAN;
  double aim_error_deg = NAN, aim_elevation_deg = NAN, aim_azimuth_deg = NAN, miss_m = NAN;
  uint32_t steps = 0;
  bool crashed = false;
  bool diverged = false;
};

EpisodeMetrics episode_metrics(const EpisodeTrace& trace, double recovery_band_m = 0.1);

// Recording a flight into traces, one per environment (episode 0 of each), as
// evaluate_policy does; shared by every command that scores a flight.
// After reset_all: the scenario's step and limits, each episode's shot times.
void start_episode_traces(const Scenario& scenario, const EnvBuffers& buffers, std::vector<EpisodeTrace>& traces);
// Before a step: environment e's position, pitch, attitude and trigger (the caller records the action).
void record_trace_state(const EnvBuffers& buffers, uint32_t e, EpisodeTrace& trace);
// After a step: each running episode's body-x impulse of that step, then the
// episodes that ended (done[e] set, remaining counted down).
void record_trace_step_end(const VecEnv& env, double policy_dt_s, std::vector<uint8_t>& done, uint32_t& remaining,
                           std::vector<EpisodeTrace>& traces);

// The aim of the cannon (body x of the attitude q, body → world) at position
// e_p (relative to the set point) against a target at the set point +
// distance · direction (unit): the aim metrics of EpisodeMetrics, from one state.
struct AimAtShot {
  double error_deg = NAN, elevation_deg = NAN, azimuth_deg = NAN, miss_m = NAN;
};
AimAtShot aim_at_shot(const std::array<double, 4>& q_wxyz, const std::array<double, 3>& position_m,
                      const std::array<double, 3>& direction, double target_distance_m);

// The aim error (deg) of a policy's episodes against time from the shot, on
// the policy-step grid: sample k of an episode is at k·dt − shot_time_s,
// rounded to the nearest multiple of dt. Per grid time in [−before_s, after_s]:
// mean and sample standard deviation over the episodes that have a sample
// there (episodes without a shot, and steps after a loss, have none).
struct AimWindowCurve {
  std::vector<double> time_from_shot_s, mean_deg, std_deg;
  std::vector<uint32_t> episodes;
};
AimWindowCurve aim_error_around_shot(const std::vector<EpisodeTrace>& traces, double before_s, double after_s);

struct Spread {
  double mean = 0, std = 0;  // std: sample standard deviation (n − 1); 0 for one value
};
Spread spread(const std::vector<double>& values);
// The spread of the finite values only (recovery times: inf = never settled,
// NaN = no shot); {inf, 0} when none is finite and one is inf, {NaN, NaN} when all are NaN.
Spread finite_spread(const std::vector<double>& values);
// The spread of the values that are not NaN (aim metrics: NaN = no shot landed);
// {NaN, NaN} when there are none. An inf (a miss that never reaches the target plane) is kept.
Spread spread_without_nan(const std::vector<double>& values);

struct PolicyEvaluation {
  std::string name;
  std::vector<std::string> own_overrides;  // the policy's own settings as given, for the report
  std::string trigger_plugin;              // the trigger this evaluation flew, after the overrides
  std::string trigger_config_toml;         // its resolved configuration
  std::string resolved_scenario_toml;      // the scenario this policy flew, every value resolved
  toml::table world;                       // its world sections (pipeline/policy_world.hpp world_of)
  std::vector<PluginUse> plugins;          // the plugin files it flew with
  std::vector<EpisodeMetrics> episodes;
  std::vector<EpisodeTrace> traces;
  std::string timeseries_csv;  // rows with the rollout columns, policy name first
  uint32_t rotor_count = 4;    // of the airframe flown: the rotor cells of each row
  AirframeParams airframe;     // the airframe flown (the replay draws its rotors)
  std::vector<std::vector<TimeseriesRow>> rows;  // of the first `keep_rows` episodes, typed (the replay page)
};

// One line per diverged episode ("policy 'X': episode 3 diverged at t = 2.41 s (...)");
// `recoil eval` prints them and exits 3, as `recoil rollout` does.
std::vector<std::string> diverged_episodes(const std::vector<PolicyEvaluation>& runs);

// Flies the policy of a scenario already resolved for it (its slot and own
// settings applied, scenario.envs = the episode count, scenario.episodes = 1:
// pipeline::ScenarioSource::for_policy), one environment per episode.
PolicyEvaluation evaluate_policy(const Scenario& policy_scenario, const std::string& name,
                                 const std::vector<std::string>& own_overrides, PluginRegistry* registry = nullptr,
                                 uint32_t keep_rows = 0);

}  // namespace recoil
