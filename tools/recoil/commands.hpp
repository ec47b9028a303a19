// The subcommands of the `recoil` tool. Each command file declares its own
// subcommand and options on the app (register_<command>) and returns what
// runs it. A run returns the process exit code: 0 success, 1 bad input
// (scenario, plugin), 3 a simulation diverged, 4 interrupted (SIGINT/SIGTERM)
// with the work left resumable (kExitInterrupted).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}
namespace recoil::pipeline {
class ScenarioSource;
struct EvalRequest;
}

namespace recoil::cli {

struct Command {
  CLI::App* subcommand = nullptr;
  std::function<int()> run;          // called after a successful parse when the subcommand was given
  bool remove_partial_outputs = false;  // no clean stop of its own: Ctrl-C leaves no *.partial.* file behind
};

// In the order `recoil --help` lists them.
Command register_validate(CLI::App& app);
Command register_tune(CLI::App& app);
Command register_plugins(CLI::App& app);
Command register_rollout(CLI::App& app);
Command register_bench(CLI::App& app);
Command register_train(CLI::App& app);   // only in builds with RECOIL_WITH_TORCH
Command register_export(CLI::App& app);  // only in builds with RECOIL_WITH_TORCH
Command register_trim(CLI::App& app);    // only in builds with RECOIL_WITH_TORCH
Command register_eval(CLI::App& app);
Command register_run(CLI::App& app);
Command register_replay(CLI::App& app);
Command register_sweep(CLI::App& app);
Command register_report(CLI::App& app);
Command register_sitl(CLI::App& app);
Command register_identify(CLI::App& app);
Command register_bound(CLI::App& app);

struct ScenarioArgs {
  std::string file;
  std::vector<std::string> overrides;  // --set key=value
};
// --set key=value, repeatable: an override of the scenario's keys.
void add_set_option(CLI::App& subcommand, std::vector<std::string>& overrides);

// `recoil eval` and `recoil run`: the evaluation run, its table printed, the
// diverged episodes reported (exit code 3).
int evaluate(const char* command, const pipeline::ScenarioSource& source, pipeline::EvalRequest request);

// Prints a one-line error per problem to stderr, "recoil <command>: ..." style.
void print_error(const std::string& command, const std::string& message);
// "recoil <command>: warning: ..." for each of a scenario's warnings.
void print_warnings(const std::string& command, const std::vector<std::string>& warnings);

}  // namespace recoil::cli
