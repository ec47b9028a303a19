// `recoil rollout` (a scenario flown into a run folder) and `recoil replay`
// (replay.html and episodes.mcap from a finished run folder).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/replay.hpp"
#include "recoil/core/rollout.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil::cli {

int rollout(const ScenarioArgs& args, const std::string& out_dir, bool mcap) {
  try {
    const Scenario scenario = load_scenario(args.file, args.overrides);
    print_warnings("rollout", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    const RolloutResult result = run_rollout(scenario, registry, out_dir, {.replay_page = true, .mcap = mcap});
    if (!result.replay_note.empty()) std::fprintf(stderr, "recoil rollout: note: %s\n", result.replay_note.c_str());
    double mean_return = 0;
    for (const auto& episode : result.episodes) mean_return += episode.return_sum / result.episodes.size();
    std::printf("%s: %zu episodes, %llu steps, mean return %.2f -> %s/timeseries.csv\n", args.file.c_str(),
                result.episodes.size(), static_cast<unsigned long long>(result.steps), mean_return, out_dir.c_str());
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

int replay(const std::string& run_dir, const std::string& out_file, bool mcap) {
  try {
    const ReplayData data = read_run_folder(run_dir);
    const std::string page = out_file.empty() ? run_dir + "/replay.html" : out_file;
    OutputFile file(page);
    file.stream() << replay_page(data);
    std::unique_ptr<OutputFile> recording;
    if (mcap) {
      recording = std::make_unique<OutputFile>((std::filesystem::path(page).parent_path() / "episodes.mcap").string());
      write_episodes_mcap(data, recording->stream());
    }
    file.commit();
    if (recording) recording->commit();
    const std::string note = replay_decimation_note(data);
    if (!note.empty()) std::fprintf(stderr, "recoil replay: note: %s\n", note.c_str());
    std::printf("%s: %zu policies, %zu episodes -> %s%s\n", run_dir.c_str(), data.policies.size(), data.episodes.size(),
                page.c_str(), mcap ? " and episodes.mcap" : "");
    return 0;
  } catch (const std::exception& e) {
    print_error("replay", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
