// `recoil rollout`: a scenario flown into a run folder (core/src/pipeline/rollout.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/pipeline/rollout.hpp"

namespace recoil::cli {

namespace {

struct RolloutArgs {
  ScenarioArgs scenario;
  std::string out_dir = "rollout";
  bool mcap = false, ulog = false;
  double ulog_accelerometer_noise_m_s2 = 0;
};

int rollout(const RolloutArgs& args) {
  try {
    const Scenario scenario = load_scenario(args.scenario.file, args.scenario.overrides);
    print_warnings("rollout", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    const RolloutResult result = run_rollout(scenario, registry, args.out_dir, {.replay_page = true,
                                                                              .mcap = args.mcap,
                                                                              .ulog = args.ulog,
                                                                              .ulog_accelerometer_noise_m_s2 =
                                                                                  args.ulog_accelerometer_noise_m_s2});
    if (!result.replay_note.empty()) std::fprintf(stderr, "recoil rollout: note: %s\n", result.replay_note.c_str());
    double mean_return = 0;
    for (const auto& episode : result.episodes) mean_return += episode.return_sum / result.episodes.size();
    std::printf("%s: %zu episodes, %llu steps, mean return %.2f -> %s/timeseries.csv\n", args.scenario.file.c_str(),
                result.episodes.size(), static_cast<unsigned long long>(result.steps), mean_return,
                args.out_dir.c_str());
    for (const auto& d : result.diverged)
      std::fprintf(stderr, "recoil rollout: env %u episode %u diverged at t = %.2f s (%s)\n", d.env, d.episode,
                   d.time_s, d.detail.c_str());
    if (!result.diverged.empty()) {
      std::fprintf(stderr, "recoil rollout: %zu episodes diverged; the trajectories are kept for inspection\n",
                   result.diverged.size());
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("rollout", e.what());
    return 1;
  }
}

}  // namespace

Command register_rollout(CLI::App& app) {
  auto args = std::make_shared<RolloutArgs>();
  auto* cmd = app.add_subcommand("rollout", "Run a scenario and write DIR/timeseries.csv and DIR/scenario.toml");
  cmd->add_option("file", args->scenario.file, "Scenario TOML file")->required();
  cmd->add_option("--out", args->out_dir, "Output folder")->capture_default_str();
  add_set_option(*cmd, args->scenario.overrides);
  cmd->add_flag("--mcap", args->mcap, "Also write DIR/episodes.mcap (Foxglove)");
  cmd->add_flag("--ulog", args->ulog, "Also write DIR/ulog/*.ulg, PX4 flight logs (docs/ulog.md)");
  cmd->add_option("--ulog-accel-noise", args->ulog_accelerometer_noise_m_s2,
                  "White noise on the logged accelerometer, sigma in m/s^2")
      ->check(CLI::Range(0.0, 100.0));
  return {cmd, [args] { return rollout(*args); }, true};
}

}  // namespace recoil::cli
