// `recoil bound`: per episode of a protocol (and per condition of a
// robustness suite), the best flight found with perfect knowledge of the
// episode: the true shot times and forces, the real airframe, the wind and the
// faults, within the real limits (the actions' range and scaling, the rate
// controller, the rotor speeds), by Levenberg–Marquardt over the actions
// flown in the real simulator (docs/bound.md). Starts: the controllers' own
// flights (lq_oracle's, the episode's best controller's) and hover. The bound
// reported is the flight of the chosen actions through a fresh simulator, on
// the same episodes as `recoil eval` with the same seed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "recoil/bound/levenberg_marquardt.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/policy_world.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::bound {

struct BoundOptions {
  bool p_x = false;             // the objective: p_x, else ‖p‖
  double aim_limit_deg = -1;    // ≥ 0: aim error at the shot at most this (a penalty of 1 m per degree beyond)
  uint32_t starts = 3;          // 1: lq_oracle's flight (warned: timed for the earliest, middle, latest landing); 2: + the episode's best controller's; 3: + hover
  int max_iterations = 8;       // Levenberg–Marquardt iterations per start
  double step = 1e-3;           // forward-difference step, normalised action units
  // > 0: the warned bound. The flight may know everything of the episode but
  // where in the warning's jitter (±shot.jitter_s) the shot lands: it flies
  // this many landing times at once (the middles of equal parts of the
  // jitter), acts from the warning on, with one set of actions until a shot
  // lands and each landing's own after (docs/bound.md, "What a warning allows").
  uint32_t landings = 0;
  std::function<void(const std::string&)> progress;
};

struct StartResult {
  std::string start;           // "lq_oracle", "best: it_robust", "hover"
  double initial_m = 0, optimised_m = 0;  // the objective (RMSE, m) before and after, in the optimiser's flights
  int iterations = 0;
};

struct EpisodeBound {
  std::vector<StartResult> starts;
  size_t chosen = 0;           // the start whose result is the bound
  double validated_m = 0;      // the objective of the bound's flight through a fresh simulator
};

struct ConditionBound {
  std::string condition;                      // "" for the scenario's own protocol
  std::vector<PolicyEvaluation> controllers;  // every policy, on the same episodes
  PolicyEvaluation bound;                     // the validated flights, named "bound"
  std::vector<EpisodeBound> episodes;
  // With an aim limit: the bound's flights whose aim error at the shot is
  // beyond it (by more than 0.01°: the penalty is not a hard constraint).
  size_t aim_misses = 0;
  std::vector<std::string> beaten;            // every episode where a controller did better: a bug to find
                                              // (not checked for the warned bound: see landings)
  // The warned bound's landings, s after the expected shot (empty: perfect
  // knowledge). Then `bound` holds each landing's flights, landing after
  // landing (episodes × landings), and an episode's validated_m is the mean
  // over its landings. A controller flies one landing per episode, and may
  // have a better one than the bound's mean: no episode is checked.
  std::vector<double> landings;
  double seconds = 0;                         // wall time of the optimisation and validation
};

// The bound of one scenario (a protocol or a suite condition) on `episodes` episodes.
ConditionBound bound_condition(const pipeline::ScenarioSource& source, const std::vector<pipeline::PolicyChoice>& policies,
                               uint32_t episodes, const BoundOptions& options, PluginRegistry& registry,
                               const std::string& condition = "");

// Throws std::invalid_argument, naming `what`, for a scenario the warned
// bound does not cover: a lead error beyond the jitter, a mission of several
// shots, unannounced shots.
void check_warned_scenario(const Scenario& scenario, const std::string& what);

// Flies every episode's actions (normalised, one per step) through a fresh
// simulator of `scenario` (scenario.num_envs = the episode count, one each)
// and scores them as `recoil eval` does.
PolicyEvaluation fly_actions(const Scenario& scenario, const std::vector<std::vector<std::array<float, 3>>>& actions,
                             PluginRegistry& registry, const std::string& name);

struct BoundRequest {
  std::string out_dir;
  std::string suite_file;  // "": the scenario's protocol; else every condition of the suite
  uint32_t episodes = 0;   // 0: the scenario's [eval] episodes (the suite's with a suite)
  BoundOptions options;
  // Controllers beside the scenario's [[eval.policy]] ones (`--policy`), and
  // "NAME:key=value" settings of any of them (`--policy-set`).
  std::vector<pipeline::PolicyChoice> more_policies;
  std::vector<std::string> policy_settings;
  std::string command;     // the command line, for bound.md
  // Reads a policy file's record, so that each flies with the action scaling
  // and history it was trained with, as `recoil eval` flies it (null: none read).
  pipeline::PolicyRecordReader read_record;
};

// Writes OUT/bound.md, bound.csv (per episode and start), metrics.csv and
// episodes.csv (eval's columns, the controllers and a "bound" row), with a
// suite robustness.csv / .md / .png with a bound column, and
// bound_ratio.png (each controller's ‖p‖ or p_x over the bound's, per
// condition). Returns the summary table printed by the command.
std::string run_bound(const pipeline::ScenarioSource& source, const BoundRequest& request);

}  // namespace recoil::bound
