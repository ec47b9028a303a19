// `recoil sitl`: recoil as PX4's simulator, in lockstep (core/src/px4/sitl.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/px4/sitl.hpp"

namespace recoil::cli {

namespace {

struct SitlArgs {
  ScenarioArgs scenario;
  int port = 4560;
  std::string out_dir;
  double connect_timeout_s = 300, reply_timeout_s = 10;
  int warning_udp_port = 0, offboard_udp_port = 0;
  bool ulog = false;
};

int sitl(const SitlArgs& args) {
  try {
    const Scenario scenario = load_scenario(args.scenario.file, args.scenario.overrides);
    print_warnings("sitl", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    px4::SitlOptions options;
    options.port = static_cast<uint16_t>(args.port);
    options.connect_timeout_s = args.connect_timeout_s;
    options.reply_timeout_s = args.reply_timeout_s;
    options.warning_udp_port = static_cast<uint16_t>(args.warning_udp_port);
    options.offboard_udp_port = static_cast<uint16_t>(args.offboard_udp_port);
    options.on_listening = [](uint16_t port) {
      std::printf("recoil sitl: listening on TCP port %u for PX4\n", port);
      std::fflush(stdout);
    };
    const auto recorders = [&](VecEnv& env) {
      std::vector<std::unique_ptr<px4::SitlRecorder>> list;
      if (!args.out_dir.empty()) list.push_back(px4::timeseries_recorder(env, args.out_dir, args.ulog));
      return list;
    };
    const px4::SitlResult r = px4::run_sitl(scenario, registry, options, recorders);
    std::printf("%s: %llu lockstep steps, %.3f s simulated in %.3f s (%.1fx real time); %llu frames sent, "
                "%llu received (%llu actuator outputs)%s%s\n",
                args.scenario.file.c_str(), static_cast<unsigned long long>(r.steps), r.simulated_s, r.wall_s,
                r.wall_s > 0 ? r.simulated_s / r.wall_s : 0.0, static_cast<unsigned long long>(r.frames_sent),
                static_cast<unsigned long long>(r.frames_received), static_cast<unsigned long long>(r.actuator_replies),
                args.out_dir.empty() ? "" : " -> ", args.out_dir.empty() ? "" : (args.out_dir + "/timeseries.csv").c_str());
    if (r.episode.end == EpisodeEnd::diverged) {
      std::fprintf(stderr, "recoil sitl: the flight diverged at t = %.3f s (%s)\n", r.episode.time_s,
                   r.episode.detail.c_str());
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("sitl", e.what());
    return 1;
  }
}

}  // namespace

Command register_sitl(CLI::App& app) {
  auto args = std::make_shared<SitlArgs>();
  auto* cmd = app.add_subcommand("sitl", "Be PX4's simulator (SITL, lockstep, MAVLink on TCP) for one episode");
  cmd->add_option("file", args->scenario.file, "Scenario TOML file")->required();
  cmd->add_option("--port", args->port, "TCP port PX4 connects to (0: a free one, printed)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--out", args->out_dir, "Also write DIR/timeseries.csv (one row per physics step) and DIR/scenario.toml");
  cmd->add_flag("--ulog", args->ulog, "Also write DIR/ulog/sitl_env0_episode0.ulg, the flight as a PX4 flight log")
      ->needs("--out");
  cmd->add_option("--connect-timeout", args->connect_timeout_s, "Seconds to wait for PX4 to connect")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--reply-timeout", args->reply_timeout_s, "Seconds to wait for each HIL_ACTUATOR_CONTROLS")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--warning-udp", args->warning_udp_port,
                  "Also send the warning to this UDP port on this machine (PX4's MAVLink module, e.g. 14580)")
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--offboard-udp", args->offboard_udp_port,
                  "Fly the scenario's policy on the companion-computer route: SET_ATTITUDE_TARGET to this UDP port (PX4: 14580)")
      ->check(CLI::Range(1, 65535));
  add_set_option(*cmd, args->scenario.overrides);
  return {cmd, [args] { return sitl(*args); }, true};
}

}  // namespace recoil::cli
