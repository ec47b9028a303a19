// recoil — simulate aerial robots under large predictable disturbances.
// Each subcommand declares its options in its own file (register_<command>).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/plugin_crash.hpp"
#include "recoil/core/provenance.hpp"

int main(int argc, char** argv) {
  using namespace recoil::cli;
  recoil::report_plugin_crashes();  // a crash names the plugin that was running
  CLI::App app{"recoil: quadrotors under large predictable disturbances (water-cannon recoil) and the RL "
               "controllers that anticipate them"};
  app.require_subcommand(1);
  recoil::record_command_line(argc, argv);
  app.set_version_flag("--version", "recoil " + recoil::recoil_version() + " (commit " + recoil::recoil_commit() + ")");

  std::vector<Command> commands = {register_validate(app), register_tune(app), register_plugins(app),
                                   register_rollout(app), register_bench(app)};
#ifdef RECOIL_WITH_TORCH
  commands.push_back(register_train(app));
  commands.push_back(register_export(app));
  commands.push_back(register_trim(app));
#endif
  for (auto* add : {register_eval, register_run, register_replay, register_sweep, register_report, register_sitl,
                    register_identify, register_bound})
    commands.push_back(add(app));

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

  for (const Command& command : commands) {
    if (!*command.subcommand) continue;
    if (command.remove_partial_outputs)
      recoil::remove_partial_outputs_on_stop_signals(command.subcommand->get_name());
    return command.run();
  }
  return 2;
}
