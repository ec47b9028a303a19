// `recoil train`: PPO in libtorch (core/learning), with a clean stop on SIGINT/SIGTERM.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/thread_pool.hpp"
#include "recoil/learning/population.hpp"
#include "recoil/learning/quality_checks.hpp"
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

// train.population > 1: the members are child trainings (population.hpp).
int train_population(const TrainArgs& args, const Scenario& scenario, const learning::TrainConfig& config) {
  learning::PopulationRequest request;
  request.recoil = std::filesystem::read_symlink("/proc/self/exe").string();
  request.scenario_file = args.scenario.file;
  request.overrides = args.scenario.overrides;
  request.out_dir = args.out_dir;
  request.seed = scenario.seed;
  request.members = config.population;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  request.parallel = config.population_parallel
                         ? config.population_parallel
                         : std::max(1u, cores / std::max(1u, resolve_thread_count(config.threads)));
  request.metric = config.quality_metric;
  request.resume = args.resume;
  request.epochs = config.epochs;
  std::optional<PluginRegistry> registry;  // the final ranking's plugins; outlives request.fly_again
  if (config.population_selection_episodes > 0) {
    // Read before any member trains, so that a bad quality scenario fails now; on the
    // cores the members had between them (a sweep job's share stays its share).
    registry.emplace(scenario.plugin_search_path);
    const uint32_t threads = std::min(cores, std::min(request.parallel, request.members) *
                                                 std::max(1u, resolve_thread_count(config.threads)));
    request.fly_again = learning::population_selection_flights(scenario, config, *registry, threads);
    request.fly_again_label = std::to_string(config.population_selection_episodes) + " episodes of seed " +
                              std::to_string(config.population_selection_seed) + " and each quality condition";
  }
  std::fprintf(stderr, "recoil train: a population of %u members, %u at a time, in %s\n", request.members,
               request.parallel, args.out_dir.c_str());
  const learning::PopulationResult result = learning::train_population(
      request, [](const std::string& line) { std::fprintf(stderr, "recoil train: %s\n", line.c_str()); });
  if (result.interrupted) {
    std::fprintf(stderr,
                 "recoil train: population interrupted: not finished (no policy.pt); the members keep their "
                 "checkpoints\n  continue with: recoil train %s --out %s --resume (and the same --seed/--set)\n",
                 args.scenario.file.c_str(), args.out_dir.c_str());
    return kExitInterrupted;
  }
  std::printf("%s\n", learning::describe_population(result, args.out_dir).c_str());
  const auto failed = std::count_if(result.members.begin(), result.members.end(), [](const auto& m) {
    return m.outcome == learning::MemberOutcome::failed;
  });
  if (failed > 0)
    std::fprintf(stderr, "recoil train: warning: %ld of %zu members failed (population.csv); the choice is among the rest\n",
                 static_cast<long>(failed), result.members.size());
  return 0;
}

int train(const TrainArgs& args) {
  try {
    std::vector<std::string> overrides = args.scenario.overrides;
    if (!args.seed.empty()) overrides.push_back("scenario.seed=" + std::to_string(args.seed.front()));
    const Scenario scenario = load_scenario(args.scenario.file, overrides);
    print_warnings("train", scenario.warnings);
    const learning::TrainConfig config = learning::read_train_config(scenario);
    if (config.population > 1) return train_population(args, scenario, config);
    PluginRegistry registry(scenario.plugin_search_path);
    learning::TrainOptions options;
    options.out_dir = args.out_dir;
    options.resume = args.resume;
    options.stop_requested = &stop_at_next_checkpoint_on_signals(
        "\nrecoil train: stopping after this epoch and writing a checkpoint (press Ctrl-C again to abort)\n");
    const learning::TrainSummary summary = learning::train(scenario, config, registry, options);

    if (summary.stopped) {
      std::fprintf(stderr,
                   "recoil train: interrupted after epoch %u: not finished (no policy.pt); checkpoint in "
                   "%s/checkpoint.pt\n"
                   "  continue with: recoil train %s --out %s --resume (and the same --seed/--set)\n",
                   summary.epochs_completed, args.out_dir.c_str(), args.scenario.file.c_str(), args.out_dir.c_str());
      return kExitInterrupted;
    } else if (!summary.epochs.empty()) {
      const learning::TrainingDigest digest = learning::write_training_summary(config, args.out_dir, [](const auto& w) {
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
