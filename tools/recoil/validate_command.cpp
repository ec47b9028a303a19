// `recoil validate FILE`: a scenario or a sweep file checked as the commands
// that use it would (core/src/pipeline/validation.cpp); the error printing
// every command shares.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/validation.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/train_config.hpp"
#endif

namespace recoil::cli {

void print_error(const std::string& command, const std::string& message) {
  // One line per problem, as compilers do, so editors can jump to file:line.
  size_t start = 0;
  while (start < message.size()) {
    const size_t end = std::min(message.find('\n', start), message.size());
    std::fprintf(stderr, "recoil %s: error: %s\n", command.c_str(), message.substr(start, end - start).c_str());
    start = end + 1;
  }
}

void print_warnings(const std::string& command, const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "recoil %s: warning: %s\n", command.c_str(), w.c_str());
}

void add_set_option(CLI::App& subcommand, std::vector<std::string>& overrides) {
  subcommand.add_option("--set", overrides, "Override a key: dotted.key=value")->take_all();
  // Defined after --set, so that it adds to what --set gave (the reader applies the world first).
  subcommand.add_option_function<std::string>(
      "--world", [&overrides](const std::string& file) { overrides.push_back(world_override(file)); },
      "Fly this world file (airframe, cannon, trigger, action, timing) instead of the scenario's");
}

namespace {

int validate(const ScenarioArgs& args) {
  try {
    pipeline::TrainSectionCheck check_train;
#ifdef RECOIL_WITH_TORCH
    // [train] is read as `recoil train` reads it: a key train would refuse fails here.
    check_train = [](const Scenario& scenario) { learning::read_train_config(scenario); };
#endif
    const std::string ok = pipeline::validate_file(args.file, args.overrides, check_train,
                                                   [](const auto& warnings) { print_warnings("validate", warnings); });
    std::printf("%s: %s\n", args.file.c_str(), ok.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("validate", e.what());
    return 1;
  }
}

}  // namespace

Command register_validate(CLI::App& app) {
  auto args = std::make_shared<ScenarioArgs>();
  auto* cmd = app.add_subcommand("validate", "Check a scenario and every plugin it names");
  cmd->add_option("file", args->file, "Scenario TOML file")->required();
  add_set_option(*cmd, args->overrides);
  return {cmd, [args] { return validate(*args); }};
}

}  // namespace recoil::cli
