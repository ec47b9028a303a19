// train: PPO in libtorch (core/learning), with a clean stop on SIGINT/SIGTERM.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <unistd.h>

#include "commands.hpp"
#include "recoil/core/child_process.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/figures.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/learning/train_summary.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::cli {

namespace {

std::atomic<bool> stop_requested{false};

// Async-signal-safe: an atomic store and write(2). SA_RESETHAND makes a second
// Ctrl-C abort at once.
extern "C" void request_stop(int) {
  stop_requested.store(true);
  static const char message[] =
      "\nrecoil train: stopping after this epoch and writing a checkpoint (press Ctrl-C again to abort)\n";
  [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, message, sizeof(message) - 1);
}

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int train(const TrainArgs& args) {
  try {
    std::vector<std::string> overrides = args.scenario.overrides;
    if (!args.seed.empty()) overrides.push_back("scenario.seed=" + std::to_string(args.seed.front()));
    const Scenario scenario = load_scenario(args.scenario.file, overrides);
    print_warnings("train", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);

    install_stop_handlers();
    learning::TrainOptions options;
    options.out_dir = args.out_dir;
    options.resume = args.resume;
    options.stop_requested = &stop_requested;
    const learning::TrainSummary summary = learning::train(scenario, registry, options);

    if (summary.stopped) {
      std::fprintf(stderr,
                   "recoil train: interrupted after epoch %u: not finished (no policy.pt); checkpoint in "
                   "%s/checkpoint.pt\n"
                   "  continue with: recoil train %s --out %s --resume (and the same --seed/--set)\n",
                   summary.epochs_completed, args.out_dir.c_str(), args.scenario.file.c_str(), args.out_dir.c_str());
      return kExitInterrupted;
    } else if (!summary.epochs.empty()) {
      // The whole log (a resumed run included), by the documented definitions.
      const double kl_threshold = learning::read_train_config(scenario).kl_threshold;
      const learning::TrainingDigest digest = learning::digest_train_log(args.out_dir + "/train_log.csv", kl_threshold);
      OutputFile summary_md(args.out_dir + "/summary.md");
      summary_md.stream() << learning::training_summary_markdown(digest);
      summary_md.commit();
      try {
        pipeline::write_training_plot(args.out_dir, kl_threshold, learning::kKlSpikeFactor);
      } catch (const std::exception& e) {  // a figure that cannot be drawn costs no result
        std::fprintf(stderr, "recoil train: warning: no training.png: %s\n", e.what());
      }
      std::printf("%s: %u epochs, %llu samples in %.0f s, final return %.2f (mean of the last %u epochs; last epoch "
                  "%.2f)%s -> %s/policy.pt; summary.md, training.png\n",
                  args.scenario.file.c_str(), digest.epochs, static_cast<unsigned long long>(digest.samples),
                  digest.wall_s, digest.final_return, learning::kFinalReturnEpochs, digest.last_return,
                  digest.kl_spikes.empty() ? "" : (", " + std::to_string(digest.kl_spikes.size()) + " KL spikes").c_str(),
                  args.out_dir.c_str());
      if (std::isfinite(digest.best_eval_return))
        std::printf("  best mean-action evaluation %.2f at epoch %u -> %s/policy_best.pt\n", digest.best_eval_return,
                    digest.best_eval_epoch, args.out_dir.c_str());
    }
    return 0;
  } catch (const ScenarioError& e) {
    for (const auto& message : e.messages()) print_error("train", message);
    return 1;
  } catch (const std::exception& e) {
    print_error("train", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
