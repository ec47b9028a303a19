// recoil — simulate aerial robots under large predictable disturbances.
#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace recoil::cli;
  CLI::App app{"recoil: quadrotors under large predictable disturbances (water-cannon recoil) and the RL "
               "controllers that anticipate them"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("recoil 0.1.0"));

  ScenarioArgs validate_args;
  auto* validate_cmd = app.add_subcommand("validate", "Check a scenario and every plugin it names");
  validate_cmd->add_option("file", validate_args.file, "Scenario TOML file")->required();
  validate_cmd->add_option("--set", validate_args.overrides, "Override a key: dotted.key=value")->take_all();

  std::vector<std::string> plugin_dirs;
  auto* plugins_cmd = app.add_subcommand("plugins", "List every plugin on the search path");
  plugins_cmd->add_option("--plugin-path", plugin_dirs, "Extra folders to search first");

  ScenarioArgs rollout_args;
  std::string rollout_out = "rollout";
  auto* rollout_cmd = app.add_subcommand("rollout", "Run a scenario and write DIR/timeseries.csv and DIR/scenario.toml");
  rollout_cmd->add_option("file", rollout_args.file, "Scenario TOML file")->required();
  rollout_cmd->add_option("--out", rollout_out, "Output folder")->capture_default_str();
  rollout_cmd->add_option("--set", rollout_args.overrides, "Override a key: dotted.key=value")->take_all();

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
#endif

  CLI11_PARSE(app, argc, argv);

  if (*validate_cmd) return validate(validate_args);
  if (*plugins_cmd) return list_plugins(plugin_dirs);
  if (*rollout_cmd) return rollout(rollout_args, rollout_out);
  if (*bench_cmd) return bench(bench_args);
#ifdef RECOIL_WITH_TORCH
  if (*train_cmd) return train(train_args);
#endif
  return 2;
}
