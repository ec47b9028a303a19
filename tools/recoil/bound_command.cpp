// `recoil bound SCENARIO [--suite FILE] [--episodes N] [--objective p_x|p_norm]
// [--aim DEG] [--warned [--landings N]] --out DIR`: per episode, the best
// flight found with perfect knowledge (or knowing only the warning), beside
// the controllers (core/src/bound/, docs/bound.md).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/bound/bound.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/policy_trigger.hpp"
#endif

namespace recoil::cli {

namespace {

struct BoundArgs {
  ScenarioArgs scenario;
  std::string suite, out, objective = "p_norm";
  std::vector<std::string> policies, policy_sets;
  uint32_t episodes = 0, starts = 3, landings = 5;
  bool warned = false;
  int iterations = 8;
  double aim_deg = -1;
};

int bound(const BoundArgs& args) {
  try {
    const pipeline::ScenarioSource source(args.scenario.file, args.scenario.overrides);
    print_warnings("bound", source.shared().warnings);
    bound::BoundRequest request;
    request.out_dir = args.out;
    request.suite_file = args.suite;
    request.episodes = args.episodes;
    request.options.p_x = args.objective == "p_x";
    request.options.aim_limit_deg = args.aim_deg;
    request.options.starts = args.starts;
    request.options.max_iterations = args.iterations;
    request.options.landings = args.warned ? args.landings : 0;
    for (const auto& text : args.policies) request.more_policies.push_back(pipeline::parse_policy_choice(text));
    request.policy_settings = args.policy_sets;
    request.options.progress = [](const std::string& line) { std::fprintf(stderr, "recoil bound: %s\n", line.c_str()); };
#ifdef RECOIL_WITH_TORCH
    request.read_record = learning::read_policy_record;
#endif
    request.command = "recoil bound " + args.scenario.file;
    for (const auto& o : args.scenario.overrides) request.command += " --set " + o;
    if (!args.suite.empty()) request.command += " --suite " + args.suite;
    for (const auto& p : args.policies) request.command += " --policy " + p;
    for (const auto& p : args.policy_sets) request.command += " --policy-set " + p;
    if (args.episodes) request.command += " --episodes " + std::to_string(args.episodes);
    request.command += " --objective " + args.objective;
    if (args.aim_deg >= 0) request.command += " --aim " + std::to_string(args.aim_deg);
    if (args.warned) request.command += " --warned --landings " + std::to_string(args.landings);
    const std::string table = bound::run_bound(source, request);
    std::printf("%s\nwritten to %s (bound.md, bound.csv, bound_ratio.png)\n", table.c_str(), args.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("bound", e.what());
    return 1;
  }
}

}  // namespace

Command register_bound(CLI::App& app) {
  auto args = std::make_shared<BoundArgs>();
  auto* cmd = app.add_subcommand("bound", "Per episode, the best flight found with perfect knowledge of it");
  cmd->add_option("file", args->scenario.file, "Scenario TOML file (its [eval] policies are the controllers)")
      ->required();
  add_set_option(*cmd, args->scenario.overrides);
  cmd->add_option("--suite", args->suite, "A robustness suite: the bound on each of its conditions");
  cmd->add_option("--episodes", args->episodes, "Episodes (default: [eval].episodes, or the suite's)")
      ->check(CLI::Range(1u, 100000u));
  cmd->add_option("--objective", args->objective, "What the bound minimises: p_x or p_norm (default)")
      ->check(CLI::IsMember({"p_x", "p_norm"}));
  cmd->add_option("--aim", args->aim_deg, "Aim error at the shot at most this many degrees")->check(CLI::Range(0.0, 180.0));
  cmd->add_option("--starts", args->starts, "1: lq_oracle's flight; 2: + the best controller's; 3: + hover (default)")
      ->check(CLI::Range(1u, 3u));
  cmd->add_option("--iterations", args->iterations, "Levenberg-Marquardt iterations per start (default 8)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--policy", args->policies,
                  "A controller beside the scenario's: NAME=path/policy.pt, NAME=plugin:<name>, NAME=policy.toml");
  cmd->add_option("--policy-set", args->policy_sets, "NAME:key=value, a setting of that controller only");
  cmd->add_flag("--warned", args->warned,
               "Know the warning but not where in its jitter the shot lands: one flight over several landing times");
  cmd->add_option("--landings", args->landings, "With --warned: landing times across the jitter (default 5)")
      ->check(CLI::Range(1u, 20u));
  cmd->add_option("--out", args->out, "Output folder")->required();
  return {cmd, [args] { return bound(*args); }, true};
}

}  // namespace recoil::cli
