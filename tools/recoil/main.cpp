// recoil — simulate aerial robots under large predictable disturbances.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/provenance.hpp"

int main(int argc, char** argv) {
  using namespace recoil::cli;
  CLI::App app{"recoil: quadrotors under large predictable disturbances (water-cannon recoil) and the RL "
               "controllers that anticipate them"};
  app.require_subcommand(1);
  recoil::record_command_line(argc, argv);
  app.set_version_flag("--version", "recoil " + recoil::recoil_version() + " (commit " + recoil::recoil_commit() + ")");

  ScenarioArgs validate_args;
  auto* validate_cmd = app.add_subcommand("validate", "Check a scenario and every plugin it names");
  validate_cmd->add_option("file", validate_args.file, "Scenario TOML file")->required();
  validate_cmd->add_option("--set", validate_args.overrides, "Override a key: dotted.key=value")->take_all();

  TuneArgs tune_args;
  auto* tune_cmd = app.add_subcommand("tune", "Nelder–Mead over a policy plugin's config keys, by the evaluation protocol");
  tune_cmd->add_option("file", tune_args.scenario.file, "Scenario TOML file (its episodes and seed)")->required();
  tune_cmd->add_option("--plugin", tune_args.plugin, "Policy plugin")->required();
  tune_cmd->add_option("--param", tune_args.parameters, "A key to tune: key=initial,step,min,max")->required();
  tune_cmd->add_option("--fix", tune_args.fixed, "A key held fixed: key=value");
  tune_cmd->add_option("--objective", tune_args.objective, "p_x or p_norm (mean over episodes)")->capture_default_str();
  tune_cmd->add_option("--episodes", tune_args.episodes, "Episodes per candidate")->capture_default_str();
  tune_cmd->add_option("--evaluations", tune_args.evaluations, "At most this many candidates")->capture_default_str();
  tune_cmd->add_option("--max-aim-error-deg", tune_args.max_aim_error_deg,
                       "Aim constraint: at most this at the shot in every episode (0: none)");
  tune_cmd->add_option("--aim-constraint", tune_args.aim_constraint,
                       "What --max-aim-error-deg bounds: elevation (|elevation| of body x) or error (the full angle)")
      ->capture_default_str();
  tune_cmd->add_option("--log", tune_args.log, "The search's log (CSV)")->required();
  tune_cmd->add_option("--set", tune_args.scenario.overrides, "Override a key: dotted.key=value")->take_all();

  std::vector<std::string> plugin_dirs;
  auto* plugins_cmd = app.add_subcommand("plugins", "List every plugin on the search path");
  plugins_cmd->add_option("--plugin-path", plugin_dirs, "Extra folders to search first");

  ScenarioArgs rollout_args;
  std::string rollout_out = "rollout";
  auto* rollout_cmd = app.add_subcommand("rollout", "Run a scenario and write DIR/timeseries.csv and DIR/scenario.toml");
  rollout_cmd->add_option("file", rollout_args.file, "Scenario TOML file")->required();
  rollout_cmd->add_option("--out", rollout_out, "Output folder")->capture_default_str();
  rollout_cmd->add_option("--set", rollout_args.overrides, "Override a key: dotted.key=value")->take_all();
  bool rollout_mcap = false;
  rollout_cmd->add_flag("--mcap", rollout_mcap, "Also write DIR/episodes.mcap (Foxglove)");

  BenchArgs bench_args;
  auto* bench_cmd = app.add_subcommand("bench", "Environment steps per second: whole stack vs raw Bullet vs a plain integrator");
  bench_cmd->add_option("file", bench_args.scenario.file, "Scenario (default: built-in defaults)");
  bench_cmd->add_option("--envs", bench_args.envs, "Environments")->capture_default_str();
  bench_cmd->add_option("--steps", bench_args.steps, "Policy steps to time")->capture_default_str();
  bench_cmd->add_option("--threads", bench_args.threads, "Threads (0 = all cores)")->capture_default_str();
  bench_cmd->add_option("--set", bench_args.scenario.overrides, "Override a key: dotted.key=value")->take_all();

#ifdef RECOIL_WITH_TORCH
  TrainArgs train_args;
  auto* train_cmd = app.add_subcommand(
      "train", "Train a PPO policy: DIR/train_log.csv, checkpoint.pt, policy.pt (for the mlp plugin), scenario.toml");
  train_cmd->add_option("file", train_args.scenario.file, "Training scenario TOML file")->required();
  train_cmd->add_option("--out", train_args.out_dir, "Output folder")->required();
  train_cmd->add_option("--seed", train_args.seed, "Seed (overrides [scenario] seed)")->expected(1);
  train_cmd->add_flag("--resume", train_args.resume, "Continue from DIR/checkpoint.pt");
  train_cmd->add_option("--set", train_args.scenario.overrides, "Override a key: dotted.key=value")->take_all();

  ExportArgs export_args;
  auto* export_cmd = app.add_subcommand(
      "export", "Export a policy.pt as C99 (recoil_policy.h/.c, plugin, CMakeLists.txt) and as ONNX (policy.onnx)");
  export_cmd->add_option("policy", export_args.policy_file, "Policy file written by recoil train")->required();
  export_cmd->add_option("--out", export_args.out_dir, "Output folder")->required();
  export_cmd->add_option("--format", export_args.formats, "c or onnx, repeatable (default: both)");
  export_cmd->add_option("--name", export_args.plugin_name, "Plugin name (default: the policy file's stem)");
#endif

  EvalArgs eval_args;
  auto* eval_cmd = app.add_subcommand("eval", "The paper's evaluation protocol: every policy on the same episodes");
  eval_cmd->add_option("file", eval_args.scenario.file, "Scenario TOML file")->required();
  eval_cmd->add_option("--policy", eval_args.policies, "NAME=path/policy.pt, NAME=plugin:<name> or NAME=path.so")
      ->required();
  eval_cmd->add_option("--episodes", eval_args.episodes, "Episodes per policy")
      ->capture_default_str()
      ->check(CLI::Range(1u, 10000u));
  eval_cmd->add_option("--out", eval_args.out_dir, "Output folder (default runs/eval-<time>)");
  eval_cmd->add_option("--policy-set", eval_args.policy_sets,
                       "NAME:key=value, a setting of that policy only (observation.history_steps, trigger.*, ...)");
  eval_cmd->add_option("--train-log", eval_args.train_logs, "NAME=train_log.csv for the training-curve figure");
  eval_cmd->add_flag("--no-plots", eval_args.no_plots, "Skip the figures and replay.html");
  eval_cmd->add_flag("--mcap", eval_args.mcap, "Also write episodes.mcap (Foxglove)");
  eval_cmd->add_option("--suite", eval_args.suite, "Also fly a robustness suite (e.g. scenarios/robustness.toml)");
  eval_cmd->add_option("--set", eval_args.scenario.overrides, "Override a key: dotted.key=value")->take_all();

  ScenarioArgs run_args{"scenarios/paper.toml", {}};
  std::string run_out;
  auto* run_cmd = app.add_subcommand(
      "run", "The main job: evaluate the shipped policies under the paper's protocol; table and figures in runs/");
  run_cmd->add_option("file", run_args.file, "Scenario with an [eval] section")->capture_default_str();
  run_cmd->add_option("--out", run_out, "Output folder (default runs/<scenario>-<time>)");
  run_cmd->add_option("--set", run_args.overrides, "Override a key: dotted.key=value")->take_all();
  bool run_mcap = false;
  run_cmd->add_flag("--mcap", run_mcap, "Also write episodes.mcap (Foxglove)");

  std::string replay_dir, replay_out;
  bool replay_mcap = false;
  auto* replay_cmd = app.add_subcommand("replay", "replay.html (and episodes.mcap) from a finished eval or rollout folder");
  replay_cmd->add_option("dir", replay_dir, "Run folder with timeseries.csv")->required();
  replay_cmd->add_option("--out", replay_out, "Page to write (default DIR/replay.html)");
  replay_cmd->add_flag("--mcap", replay_mcap, "Also write episodes.mcap beside the page");

  SweepArgs sweep_args;
  auto* sweep_cmd = app.add_subcommand("sweep", "Train and evaluate a grid of jobs (kind × seed, H × T_t × seed)");
  sweep_cmd->add_option("file", sweep_args.file, "Sweep TOML file")->required();
  sweep_cmd->add_option("--out", sweep_args.out_dir, "Sweep folder (default runs/<name>)");
  sweep_cmd->add_option("--shard", sweep_args.shard, "Run share I of N (I/N): job index % N == I");
  sweep_cmd->add_option("--parallel", sweep_args.parallel, "Processes at once (default: the sweep file's)");
  sweep_cmd->add_flag("--emit-slurm", sweep_args.emit_slurm, "Write DIR/sweep.sbatch, one array task per job");
  sweep_cmd->add_flag("--dry-run", sweep_args.dry_run, "List the commands of the jobs still to run");

  std::string report_dir;
  bool require_complete = false;
  auto* report_cmd = app.add_subcommand("report", "Tables (mean ± std over seeds) of a finished sweep");
  report_cmd->add_option("dir", report_dir, "Sweep folder")->required();
  std::string report_out;
  report_cmd->add_option("--out", report_out, "Folder for report.md, summary.csv, p_norm.png (default: DIR)");
  report_cmd->add_flag("--require-complete", require_complete,
                       "Exit 1 unless every job of DIR/jobs.csv is finished and readable");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // A usage error is bad input like any other: one line, exit 1.
    std::string command;
    for (const CLI::App* sub : app.get_subcommands()) command = sub->get_name();
    if (command.empty() && argc > 1) command = argv[1];
    std::fprintf(stderr, "recoil%s%s: error: %s (see recoil %s--help)\n", command.empty() ? "" : " ", command.c_str(),
                 e.what(), command.empty() ? "" : (command + " ").c_str());
    return 1;
  }

  // Commands without a clean stop of their own: Ctrl-C leaves no *.partial.* file behind.
  if (*rollout_cmd || *eval_cmd || *run_cmd || *report_cmd || *tune_cmd) recoil::remove_partial_outputs_on_stop_signals();
  if (*validate_cmd) return validate(validate_args);
  if (*plugins_cmd) return list_plugins(plugin_dirs);
  if (*rollout_cmd) return rollout(rollout_args, rollout_out, rollout_mcap);
  if (*bench_cmd) return bench(bench_args);
  if (*tune_cmd) return tune(tune_args);
  if (*eval_cmd) return eval(eval_args);
  if (*run_cmd) return run(run_args, run_out, run_mcap);
  if (*replay_cmd) return replay(replay_dir, replay_out, replay_mcap);
  if (*sweep_cmd) return sweep(sweep_args);
  if (*report_cmd) return report(report_dir, report_out, require_complete);
#ifdef RECOIL_WITH_TORCH
  if (*train_cmd) return train(train_args);
  if (*export_cmd) return export_policy(export_args);
#endif
  return 2;
}
