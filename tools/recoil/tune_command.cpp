// `recoil tune`: Nelder–Mead over a policy plugin's config keys, every
// candidate flown by the evaluation protocol (recoil/core/tuning.hpp); prints
// one line per candidate; the search's log, provenance.toml beside it.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/tuning.hpp"

namespace recoil::cli {

namespace {

struct TuneArgs {
  TuneOptions options;
  std::vector<std::string> parameters;  // key=initial,step,min,max
  std::vector<std::string> grid;        // key=v1,v2,...
  double max_aim_error_deg = 0;         // 0: no aim constraint
  std::string log;                      // the search's log (CSV)
};

int tune(TuneArgs& args) {
  try {
    TuneOptions& options = args.options;
    for (const auto& p : args.parameters) options.parameters.push_back(parse_tune_parameter(p));
    for (const auto& g : args.grid) options.grid.push_back(parse_tune_grid_axis(g));
    if (args.max_aim_error_deg > 0) options.max_aim_error_deg = args.max_aim_error_deg;
    check_tune_options(options);
    if (args.log.empty()) throw std::invalid_argument("--log: a file for the search's log is required");
    std::string plan = tune_plan(options);
    for (size_t at = 0; (at = plan.find('\n', at)) != std::string::npos; at += 14) plan.replace(at, 1, "\nrecoil tune: ");
    std::fprintf(stderr, "recoil tune: %s\n", plan.c_str());
    const TuneResult result = tune_with_log(options, args.log, [&](const TuneEvaluation& e) {
      std::fprintf(stderr, "  %s\n", tune_evaluation_line(options, e).c_str());
    });
    const TuneEvaluation& best = result.best;
    std::printf("best of %zu: objective %.4f, p_x %.4f m, ‖p‖ %.4f m, aim error mean %.2f max %.2f deg, lost %d\n",
                result.evaluations.size(), best.objective, best.p_x, best.p_norm, best.mean_aim_error_deg,
                best.max_aim_error_deg, best.lost);
    std::printf("%s\n", tune_policy_spec(options, best.values).c_str());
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
  cmd->add_option("--fix", o.fixed, "A key held fixed: key=value");
  cmd->add_option("--objective", o.objective, "p_x or p_norm (mean over episodes)")->capture_default_str();
  cmd->add_option("--episodes", o.episodes, "Episodes per candidate")->capture_default_str();
  cmd->add_option("--evaluations", o.max_evaluations, "At most this many candidates")->capture_default_str();
  cmd->add_option("--max-aim-error-deg", args->max_aim_error_deg,
                  "Aim constraint: at most this at the shot in every episode (0: none)");
  cmd->add_option("--aim-constraint", o.aim_constraint,
                  "What --max-aim-error-deg bounds: elevation (|elevation| of body x) or error (the full angle)")
      ->capture_default_str();
  cmd->add_option("--log", args->log, "The search's log (CSV)")->required();
  add_set_option(*cmd, o.overrides);
  return {cmd, [args] { return tune(*args); }, true};
}

}  // namespace recoil::cli
