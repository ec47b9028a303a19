// Parameter search for policy plugins with recoil itself: Nelder–Mead over
// some of a policy plugin's config keys, each candidate flown by the
// evaluation protocol (evaluate_policy: the same episodes for every candidate)
// on a scenario, scored by an objective from its episode metrics and ranked
// feasible first under hard constraints on other metrics.
//
// Objective of a candidate (lower is better), over its episodes:
//   mean p_x, p_y, p_z or ‖p‖ (objective "p_x", "p_y", "p_z", "p_norm"; ‖p‖
//   is the one that cannot trade one axis for another)
//   + lost_penalty_m · (episodes lost) / episodes
//   + aim_penalty_m_per_deg · max(0, max_e a_e − max_aim_error_deg)
// with a_e, at the start of the step in which episode e's shot lands (the
// attitude the rollout recorded there), either the aim error (the angle
// between body x and the aim direction, world +x, level; aim_constraint
// "error") or |elevation| of body x (aim_constraint "elevation", the default:
// the part a policy controls; no policy steers yaw, ω_ref z comes from the
// mission, so under a scenario that randomises the initial yaw, as the
// training scenarios do by ±0.2 rad, the full error cannot be held to 3°).
//
// Constraints ("p_z<=0.05", "aim<=3": metric ≤ limit, see TuneConstraint) are
// hard: a candidate that breaks one is never ranked above one that keeps them
// all. Its violation is Σ over the broken constraints of (value − limit) /
// limit (value − limit for a limit ≤ 0); the search minimises the score
//   objective                          every constraint kept
//   kInfeasibleScore + violation       some broken (violation capped at 1e5)
//   kRefusedObjective                  the plugin refused the candidate
// so feasible candidates rank by objective, infeasible ones by how far they
// are from feasible, and Nelder–Mead is driven back into the feasible set.
// Nelder–Mead works on the parameters scaled by their steps; a candidate
// outside a parameter's [min, max] is clipped onto it before it is flown (the
// clipped value is what is logged).
//
// The search, in up to three phases, all within max_evaluations:
//   grid      (optional, `grid`): every combination of the listed values of
//             some parameters, the others at their initial values; the best
//             combination is the start of the next phase (a coarse look over
//             the space, so that Nelder–Mead does not begin in a poor basin)
//   search    Nelder–Mead from the start (the initial point without a grid)
//   restarts  (optional, `restarts`): Nelder–Mead again from the best point
//             so far with a fresh simplex of the initial steps, after a run
//             that converged (a collapsed simplex, e.g. against a parameter
//             bound or the aim penalty's edge, stops looking elsewhere)
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "recoil/core/provenance.hpp"
#include "recoil/pipeline/eval_config.hpp"

namespace recoil {

// Nelder–Mead (reflection 1, expansion 2, contraction 0.5, shrink 0.5) from x0
// with initial simplex x0 + step_i e_i. Stops after max_evaluations or when
// the simplex's values and points have converged (spread below f_tolerance and
// every vertex within x_tolerance of the best, in units of step).
struct NelderMeadResult {
  std::vector<double> x;
  double value = 0;
  int evaluations = 0;
};
NelderMeadResult nelder_mead(const std::function<double(const std::vector<double>&)>& f, const std::vector<double>& x0,
                             const std::vector<double>& step, int max_evaluations, double f_tolerance = 1e-6,
                             double x_tolerance = 1e-3);

// The angle (deg) between body x (attitude body→world, w x y z) and world +x;
// elevation: positive when body x points above the horizon.
struct AimAngles {
  double error_deg = 0, elevation_deg = 0, azimuth_deg = 0;
};
AimAngles aim_angles(const std::array<double, 4>& attitude_wxyz);

struct TuneParameter {
  std::string key;  // a config key of the policy plugin
  double initial = 0, step = 0, min = 0, max = 0;
};
// "key=initial,step,min,max"; throws std::invalid_argument naming the text.
TuneParameter parse_tune_parameter(const std::string& text);

// A coarse grid start: these values of one --param key.
struct TuneGridAxis {
  std::string key;
  std::vector<double> values;
};
// "key=v1,v2,..."; throws std::invalid_argument naming the text.
TuneGridAxis parse_tune_grid_axis(const std::string& text);

// A hard constraint on a metric of a candidate: metric ≤ max.
//   p_x, p_y, p_z, p_norm  mean over the episodes, m
//   aim                    the largest aim error at the shot, deg (the full angle)
//   elevation              the largest |elevation| of body x at the shot, deg
//   lost                   episodes lost
struct TuneConstraint {
  std::string metric;
  double max = 0;
};
// The metrics a constraint may name, in the order above.
const std::vector<std::string>& tune_constraint_metrics();
// "metric<=max" (spaces allowed); throws std::invalid_argument naming the text.
TuneConstraint parse_tune_constraint(const std::string& text);

// "key=value" of `--fix`: a config key of the plugin held fixed, typed as
// `--set` types it; messages about it name "recoil tune --fix key=value".
pipeline::Setting parse_tune_fixed(const std::string& text);

// A candidate's value as it flies: a whole number is a TOML integer (a
// plugin's integer keys take only those; its number keys take them as well),
// any other a float.
bool tune_value_is_integer(double v);
pipeline::Setting::Value tune_value(double v);
// A value as candidates are shown, "%.6g": each is rounded to these 6 significant digits before it flies.
std::string tune_number_text(double v);

struct TuneOptions {
  std::string scenario_file;
  std::vector<std::string> overrides;  // --set, on the scenario
  std::string plugin;                  // policy plugin name
  std::vector<pipeline::Setting> fixed;  // config keys held fixed (parse_tune_fixed)
  std::vector<TuneParameter> parameters;
  std::string objective = "p_x";       // "p_x", "p_y", "p_z" or "p_norm"
  uint32_t episodes = 64;
  int max_evaluations = 60;
  double max_aim_error_deg = std::numeric_limits<double>::infinity();
  std::string aim_constraint = "elevation";  // or "error"
  double aim_penalty_m_per_deg = 0.1;
  double lost_penalty_m = 10.0;
  std::vector<TuneGridAxis> grid;  // the grid phase's axes (keys among parameters)
  int restarts = 0;                // Nelder–Mead runs after the first
  std::vector<TuneConstraint> constraints;  // hard: ranked feasible first
};
// The number of candidates of the grid phase (1 without a grid: the initial point).
size_t tune_grid_size(const TuneOptions& options);
// Throws std::invalid_argument on a bad option (naming it), before any work.
void check_tune_options(const TuneOptions& options);

struct TuneEvaluation {
  int index = 0;
  std::vector<double> values;  // the parameters flown, clipped
  double objective = 0;
  double p_x = 0, p_y = 0, p_z = 0, p_norm = 0;  // means over the episodes
  double mean_aim_error_deg = 0, max_aim_error_deg = 0, mean_pitch_at_shot_deg = 0;
  double max_abs_elevation_deg = 0;  // of body x at the shot
  int lost = 0;
  double violation = 0;  // by how much it breaks the constraints (0: keeps them all); set by tune
  std::string refused;  // non-empty: the plugin refused this combination (objective kRefusedObjective)
  std::string phase;    // "grid", "search" or "restart N" (set by tune)
  std::vector<PluginUse> plugins;  // the plugin files it flew with (none when refused)
};
// The objective of a candidate the plugin refuses (after the starting point,
// which must fly): worse than any flight.
inline constexpr double kRefusedObjective = 1e6;
// The score of a candidate that breaks a constraint, before its violation:
// above any objective of a flight (a mean error below e_m, the lost and aim
// penalties: tens of metres at most), below a refused one.
inline constexpr double kInfeasibleScore = 1e3;
// A metric of a flown candidate by its constraint name (tune_constraint_metrics).
double tune_metric(const TuneEvaluation& e, const std::string& metric);
// Σ over the constraints it breaks of (value − max) / max (value − max for max ≤ 0); 0 when it keeps them all.
double tune_violation(const TuneOptions& options, const TuneEvaluation& e);
// What the search minimises (the header above): the objective, or worse for a
// candidate that breaks a constraint or was refused.
double tune_score(const TuneEvaluation& e);
// The policy spec of a candidate, for people: "plugin:<name>,k=v,...".
std::string tune_policy_spec(const TuneOptions& options, const std::vector<double>& values);
// For people: what the search will do (one or two lines), and one candidate's line.
std::string tune_plan(const TuneOptions& options);
std::string tune_evaluation_line(const TuneOptions& options, const TuneEvaluation& e);
// Flies one candidate (reading the scenario; tune reads it once for all).
TuneEvaluation evaluate_candidate(const TuneOptions& options, const std::vector<double>& values);

struct TuneResult {
  std::vector<TuneEvaluation> evaluations;
  TuneEvaluation best;  // the lowest score
  // The best keeps every constraint (always true without constraints).
  bool feasible() const { return best.refused.empty() && best.violation == 0; }
};
// on_evaluation is called after every candidate (progress, the log).
TuneResult tune(const TuneOptions& options, const std::function<void(const TuneEvaluation&)>& on_evaluation);
// The same search with the candidates flown by fly (values already clipped
// and rounded as logged; it fills the metrics and objective): the search
// without the simulation, for tests.
using TuneFlight = std::function<TuneEvaluation(const std::vector<double>& values)>;
TuneResult tune(const TuneOptions& options, const TuneFlight& fly,
                const std::function<void(const TuneEvaluation&)>& on_evaluation);

// The search's log (CSV): the header, and one row per candidate.
std::string tune_log_header(const TuneOptions& options);
std::string tune_log_row(const TuneEvaluation& evaluation);
// The constraints and the best's value of each, for people:
// "p_z ≤ 0.05: 0.031 (kept)", one per constraint.
std::vector<std::string> tune_constraint_report(const TuneOptions& options, const TuneEvaluation& e);

// The tuned controller as a policy file (scenarios/policies/*.toml): comment
// lines saying how it was found and how it flew, then [policy] plugin and
// [policy.config] with the --fix keys and the candidate's values, as flown.
std::string tuned_policy_toml(const TuneOptions& options, const TuneEvaluation& best, const std::string& log_file);

struct TuneFiles {
  std::string log;     // the search's log (CSV); its folder is made if missing
  std::string policy;  // the tuned policy file; "": policy.toml beside the log
  std::string policy_file() const;
};
// tune() writing its log (in place only when the search ends), provenance.toml
// beside it (the build, the command line, the plugin files of the starting
// point) and, when the best keeps every constraint, the tuned policy file.
TuneResult tune_with_log(const TuneOptions& options, const TuneFiles& files,
                         const std::function<void(const TuneEvaluation&)>& on_evaluation);

}  // namespace recoil
