// `recoil replay`: replay.html and episodes.mcap from a finished run folder.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/pipeline/replay_input.hpp"

namespace recoil::cli {

namespace {

struct ReplayArgs {
  std::string run_dir, out_file;  // out_file empty: DIR/replay.html
  bool mcap = false;
};

int replay(const ReplayArgs& args) {
  try {
    const ReplayData data = read_run_folder(args.run_dir);
    print_warnings("replay", data.warnings);
    const std::string page = args.out_file.empty() ? args.run_dir + "/replay.html" : args.out_file;
    OutputFile file(page);
    file.stream() << replay_page(data);
    std::unique_ptr<OutputFile> recording;
    if (args.mcap) {
      recording = std::make_unique<OutputFile>((std::filesystem::path(page).parent_path() / "episodes.mcap").string());
      write_episodes_mcap(data, *recording);
    }
    file.commit();
    if (recording) recording->commit();
    const std::string note = replay_decimation_note(data);
    if (!note.empty()) std::fprintf(stderr, "recoil replay: note: %s\n", note.c_str());
    std::printf("%s: %zu policies, %zu episodes -> %s%s\n", args.run_dir.c_str(), data.policies.size(),
                data.episodes.size(), page.c_str(), args.mcap ? " and episodes.mcap" : "");
    return 0;
  } catch (const std::exception& e) {
    print_error("replay", e.what());
    return 1;
  }
}

}  // namespace

Command register_replay(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  auto* cmd = app.add_subcommand("replay", "replay.html (and episodes.mcap) from a finished eval or rollout folder");
  cmd->add_option("dir", args->run_dir, "Run folder with timeseries.csv")->required();
  cmd->add_option("--out", args->out_file, "Page to write (default DIR/replay.html)");
  cmd->add_flag("--mcap", args->mcap, "Also write episodes.mcap beside the page");
  return {cmd, [args] { return replay(*args); }, false};
}

}  // namespace recoil::cli
