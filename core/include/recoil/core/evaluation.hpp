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
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "recoil/core/rollout.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil {

// What one episode's metrics are computed from.
struct EpisodeTrace {
  double dt_s = 0.01;
  std::vector<std::array<double, 3>> position_m;  // e_p at the start of each step
  std::vector<std::array<double, 3>> action;      // normalised action of each step
  std::vector<double> pitch_rad;                  // at the start of each step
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
  double peak_m = 0;
  double recovery_s = 0;  // +inf if it never settled
  double pitch_at_shot_deg = 0;
  uint32_t steps = 0;
  bool crashed = false;
  bool diverged = false;
};

EpisodeMetrics episode_metrics(const EpisodeTrace& trace, double recovery_band_m = 0.1);

struct Spread {
  double mean = 0, std = 0;  // std: sample standard deviation (n − 1); 0 for one value
};
Spread spread(const std::vector<double>& values);
// The spread of the finite values only (recovery times: inf = never settled);
// {inf, 0} when there are none.
Spread finite_spread(const std::vector<double>& values);

// A policy to evaluate: a name for tables and how to load it.
struct PolicySpec {
  std::string name;
  std::vector<std::string> overrides;  // applied to the scenario: the policy slot, then the policy's own
  std::string policy_file;             // the policy.pt it flies, if any ("" for a plugin)
  // The policy's own overrides (history, trigger, ...) on top of the shared
  // scenario, as given: for the report.
  std::vector<std::string> own_overrides;
};
// Adds `key=value` to the policy's own overrides. A key that decides the
// episodes (scenario.*, initial.*, shot.*, disturbance.*) is refused: the
// policies would no longer meet the same episodes.
void add_policy_override(PolicySpec& spec, const std::string& key_value);
// "NAME=path/policy.pt" (mlp plugin), "NAME=plugin:position_hold[,key=value...]"
// (a policy plugin by name, with config keys), "NAME=path/policy_x.so" or
// "NAME=path/policy.toml" (a file holding only [policy] plugin = "<name>" and
// its [policy.config] keys: a tuned classical controller, scenarios/policies/).
PolicySpec parse_policy_spec(const std::string& text);

// A training curve for the figure: "NAME=path/train_log.csv".
struct TrainLogSpec {
  std::string name, path;
};
TrainLogSpec parse_train_log_spec(const std::string& text);

// What `recoil eval` checks before any work, so that a bad argument cannot
// cost an evaluation: policy names are unique, each train log names one of
// the policies and is a readable train_log.csv (columns samples and
// mean_return, at least one row of numbers). Throws std::invalid_argument.
void check_eval_inputs(const std::vector<PolicySpec>& policies, const std::vector<TrainLogSpec>& train_logs);

struct PolicyEvaluation {
  std::string name;
  std::vector<std::string> own_overrides;  // PolicySpec::own_overrides
  std::string trigger_plugin;              // the trigger this evaluation flew, after the overrides
  std::string trigger_config_toml;         // its resolved configuration
  std::string resolved_scenario_toml;      // the scenario this policy flew, every value resolved
  std::vector<PluginUse> plugins;          // the plugin files it flew with
  std::vector<EpisodeMetrics> episodes;
  std::vector<EpisodeTrace> traces;
  std::string timeseries_csv;  // rows with the rollout columns, policy name first
  std::vector<std::vector<TimeseriesRow>> rows;  // of the first `keep_rows` episodes, typed (the replay page)
};

// Flies `episodes` episodes of `scenario` with the policy. The scenario's
// episode count, environment count and thread count are set here.
// One line per diverged episode ("policy 'X': episode 3 diverged at t = 2.41 s (...)");
// `recoil eval` prints them and exits 3, as `recoil rollout` does.
std::vector<std::string> diverged_episodes(const std::vector<PolicyEvaluation>& runs);

PolicyEvaluation evaluate_policy(const std::string& scenario_file, const std::vector<std::string>& overrides,
                                 const PolicySpec& policy, uint32_t episodes, PluginRegistry* registry = nullptr,
                                 uint32_t keep_rows = 0);

}  // namespace recoil
