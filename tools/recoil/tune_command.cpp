// `recoil tune`: Nelder–Mead over a policy plugin's config keys, every
// candidate flown by the evaluation protocol (recoil/pipeline/tuning.hpp); prints
// one line per candidate; writes the search's log, provenance.toml beside it,
// and the tuned controller as a policy file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/pipeline/tuning.hpp"

namespace recoil::cli {

namespace {

struct TuneArgs {
  TuneOptions options;
  std::vector<std::string> parameters;   // key=initial,step,min,max
  std::vector<std::string> grid;         // key=v1,v2,...
  std::vector<std::string> fixed;        // key=value
  std::vector<std::string> constraints;  // metric<=max
  double max_aim_error_deg = 0;          // 0: no aim penalty
  TuneFiles files;
};

int tune(TuneArgs& args) {
  try {
    TuneOptions& options = args.options;
    for (const auto& p : args.parameters) options.parameters.push_back(parse_tune_parameter(p));
    for (const auto& g : args.grid) options.grid.push_back(parse_tune_grid_axis(g));
    for (const auto& f : args.fixed) options.fixed.push_back(parse_tune_fixed(f));
    for (const auto& c : args.constraints) options.constraints.push_back(parse_tune_constraint(c));
    if (args.max_aim_error_deg > 0) options.max_aim_error_deg = args.max_aim_error_deg;
    check_tune_options(options);
    if (args.files.log.empty()) throw std::invalid_argument("--log: a file for the search's log is required");
    std::string plan = tune_plan(options);
    for (size_t at = 0; (at = plan.find('\n', at)) != std::string::npos; at += 14) plan.replace(at, 1, "\nrecoil tune: ");
    std::fprintf(stderr, "recoil tune: %s\n", plan.c_str());
    const TuneResult result = tune_with_log(options, args.files, [&](const TuneEvaluation& e) {
      std::fprintf(stderr, "  %s\n", tune_evaluation_line(options, e).c_str());
    });
    const TuneEvaluation& best = result.best;
    std::printf("%s of %zu: objective %.4f, p_x %.4f m, p_z %.4f m, ‖p‖ %.4f m, aim error mean %.2f max %.2f deg, "
                "lost %d\n",
                result.feasible() ? "best" : "least infeasible", result.evaluations.size(), best.objective, best.p_x,
                best.p_z, best.p_norm, best.mean_aim_error_deg, best.max_aim_error_deg, best.lost);
    for (const auto& line : tune_constraint_report(options, best)) std::printf("  constraint %s\n", line.c_str());
    std::printf("%s\n", tune_policy_spec(options, best.values).c_str());
    if (!result.feasible()) {
      print_error("tune", "no candidate of " + std::to_string(result.evaluations.size()) +
                              " kept every --constraint (the least infeasible is above; no policy file written)");
      return 1;
    }
    std::fprintf(stderr, "recoil tune: the tuned policy: %s\n", args.files.policy_file().c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("tune", e.what());
    return 1;
  }
}

}  // namespace

Command register_tune(CLI::App& app) {
  auto args = std::make_shared<TuneArgs>();
  TuneOptions& o = args->options;
  auto* cmd = app.add_subcommand("tune", "Nelder–Mead over a policy plugin's config keys, by the evaluation protocol");
  cmd->add_option("file", o.scenario_file, "Scenario TOML file (its episodes and seed)")->required();
  cmd->add_option("--plugin", o.plugin, "Policy plugin")->required();
  cmd->add_option("--param", args->parameters, "A key to tune: key=initial,step,min,max")->required();
  cmd->add_option("--grid", args->grid,
                  "A coarse grid start: key=v1,v2,... (a --param key); every combination is flown first, the best starts "
                  "Nelder–Mead");
  cmd->add_option("--restarts", o.restarts,
                  "Nelder–Mead runs again from the best point with a fresh simplex, after a run converges")
      ->capture_default_str();
  cmd->add_option("--fix", args->fixed, "A key held fixed: key=value");
  cmd->add_option("--objective", o.objective, "p_x, p_y, p_z or p_norm (mean over episodes)")->capture_default_str();
  cmd->add_option("--constraint", args->constraints,
                  "A hard constraint, metric<=max: p_x, p_y, p_z, p_norm (m), aim, elevation (deg, the worst episode at "
                  "the shot) or lost; a candidate that breaks one never beats one that keeps them all");
  cmd->add_option("--episodes", o.episodes, "Episodes per candidate")->capture_default_str();
  cmd->add_option("--evaluations", o.max_evaluations, "At most this many candidates")->capture_default_str();
  cmd->add_option("--max-aim-error-deg", args->max_aim_error_deg,
                  "Aim penalty: 0.1 m per degree above this at the shot in the worst episode (0: none)");
  cmd->add_option("--aim-constraint", o.aim_constraint,
                  "What --max-aim-error-deg bounds: elevation (|elevation| of body x) or error (the full angle)")
      ->capture_default_str();
  cmd->add_option("--log", args->files.log, "The search's log (CSV); its folder is made if missing")->required();
  cmd->add_option("--out", args->files.policy, "The tuned policy file (default: policy.toml beside the log)");
  add_set_option(*cmd, o.overrides);
  return {cmd, [args] { return tune(*args); }, true};
}

}  // namespace recoil::cli
