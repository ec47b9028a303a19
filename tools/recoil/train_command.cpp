// `recoil train`: PPO in libtorch (core/learning), with a clean stop on SIGINT/SIGTERM.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/learning/train_summary.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/child_process.hpp"

namespace recoil::cli {

namespace {

struct TrainArgs {
  ScenarioArgs scenario;
  std::string out_dir;
  std::vector<uint64_t> seed;  // at most one: --seed N overrides [scenario] seed
  bool resume = false;
};

int train(const TrainArgs& args) {
  try {
    std::vector<std::string> overrides = args.scenario.overrides;
    if (!args.seed.empty()) overrides.push_back("scenario.seed=" + std::to_string(args.seed.front()));
    const Scenario scenario = load_scenario(args.scenario.file, overrides);
    print_warnings("train", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    learning::TrainOptions options;
    options.out_dir = args.out_dir;
    options.resume = args.resume;
    options.stop_requested = &stop_at_next_checkpoint_on_signals(
        "\nrecoil train: stopping after this epoch and writing a checkpoint (press Ctrl-C again to abort)\n");
    const learning::TrainSummary summary = learning::train(scenario, registry, options);

    if (summary.stopped) {
      std::fprintf(stderr,
                   "recoil train: interrupted after epoch %u: not finished (no policy.pt); checkpoint in "
                   "%s/checkpoint.pt\n"
                   "  continue with: recoil train %s --out %s --resume (and the same --seed/--set)\n",
                   summary.epochs_completed, args.out_dir.c_str(), args.scenario.file.c_str(), args.out_dir.c_str());
      return kExitInterrupted;
    } else if (!summary.epochs.empty()) {
      const learning::TrainingDigest digest = learning::write_training_summary(scenario, args.out_dir, [](const auto& w) {
        std::fprintf(stderr, "recoil train: warning: %s\n", w.c_str());
      });
      std::printf("%s\n", learning::describe_training(digest, args.scenario.file, args.out_dir).c_str());
    }
    return 0;
  } catch (const ScenarioError& e) {
    for (const auto& message : e.messages()) print_error("train", message);
    return 1;
  } catch (const learning::TrainDiverged& e) {
    print_error("train", e.what());
    return 3;
  } catch (const std::exception& e) {
    print_error("train", e.what());
    return 1;
  }
}

}  // namespace

Command register_train(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand(
      "train", "Train a PPO policy: DIR/train_log.csv, checkpoint.pt, policy.pt (for the mlp plugin), scenario.toml");
  cmd->add_option("file", args->scenario.file, "Training scenario TOML file")->required();
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  cmd->add_option("--seed", args->seed, "Seed (overrides [scenario] seed)")->expected(1);
  cmd->add_flag("--resume", args->resume, "Continue from DIR/checkpoint.pt");
  add_set_option(*cmd, args->scenario.overrides);
  return {cmd, [args] { return train(*args); }, false};
}

}  // namespace recoil::cli
