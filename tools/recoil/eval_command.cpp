// `recoil eval`: the arguments into an EvalConfig, the evaluation
// (core/src/pipeline/evaluation_run.cpp) and its table by evaluate() (run_command.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::cli {

namespace {

struct EvalArgs {
  ScenarioArgs scenario;
  std::vector<std::string> policies;     // NAME=path/policy.pt | NAME=plugin:<name> | NAME=path.so
  std::vector<std::string> train_logs;   // NAME=path/train_log.csv, for the training-curve figure
  std::vector<std::string> policy_sets;  // NAME:key=value, an override of that policy's scenario only
  unsigned episodes = 8;
  std::string out_dir;  // empty: runs/eval-<time>
  bool no_plots = false, mcap = false, ulog = false;
  double ulog_accelerometer_noise_m_s2 = 0;
  std::string suite;  // "" or a robustness suite file
};

int eval(const EvalArgs& args) {
  try {
    pipeline::EvalRequest request;
    request.config.episodes = args.episodes;
    request.figures = !args.no_plots;
    request.mcap = args.mcap;
    request.ulog = args.ulog;
    request.ulog_accelerometer_noise_m_s2 = args.ulog_accelerometer_noise_m_s2;
    request.config.robustness_suite = args.suite;
    for (const auto& text : args.policies) request.config.policies.push_back(pipeline::parse_policy_choice(text));
    for (const auto& text : args.policy_sets) pipeline::add_policy_setting(request.config.policies, text);
    for (const auto& text : args.train_logs) pipeline::add_train_log(request.config.policies, text);
    request.out_dir = args.out_dir.empty() ? pipeline::default_run_folder("eval") : args.out_dir;
    request.command = "recoil eval " + args.scenario.file;  // as typed, in the order typed
    for (const auto& o : args.scenario.overrides) request.command += " --set " + o;
    for (const auto& p : args.policies) request.command += " --policy " + p;
    for (const auto& p : args.policy_sets) request.command += " --policy-set " + p;
    request.command += " --episodes " + std::to_string(args.episodes);
    if (!args.suite.empty()) request.command += " --suite " + args.suite;
    return evaluate("eval", pipeline::ScenarioSource(args.scenario.file, args.scenario.overrides), std::move(request));
  } catch (const std::exception& e) {
    print_error("eval", e.what());
    return 1;
  }
}

}  // namespace

Command register_eval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "The paper's evaluation protocol: every policy on the same episodes");
  cmd->add_option("file", args->scenario.file, "Scenario TOML file")->required();
  cmd->add_option("--policy", args->policies, "NAME=path/policy.pt, NAME=plugin:<name> or NAME=path.so")->required();
  cmd->add_option("--episodes", args->episodes, "Episodes per policy")->capture_default_str()->check(CLI::Range(1u, 10000u));
  cmd->add_option("--out", args->out_dir, "Output folder (default runs/eval-<time>)");
  cmd->add_option("--policy-set", args->policy_sets,
                  "NAME:key=value, a setting of that policy only (observation.history_steps, trigger.*, ...); "
                  "wins over the action scaling and history its policy file records");
  cmd->add_option("--train-log", args->train_logs, "NAME=train_log.csv for the training-curve figure");
  cmd->add_flag("--no-plots", args->no_plots, "Skip the figures and replay.html");
  cmd->add_flag("--mcap", args->mcap, "Also write episodes.mcap (Foxglove)");
  cmd->add_flag("--ulog", args->ulog, "Also write ulog/<policy>_episode<N>.ulg, PX4 flight logs (docs/ulog.md)");
  cmd->add_option("--ulog-accel-noise", args->ulog_accelerometer_noise_m_s2,
                  "White noise on the logged accelerometer, sigma in m/s^2")->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--suite", args->suite, "Also fly a robustness suite (e.g. scenarios/robustness.toml)");
  add_set_option(*cmd, args->scenario.overrides);
  return {cmd, [args] { return eval(*args); }, true};
}

}  // namespace recoil::cli
