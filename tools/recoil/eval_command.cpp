// `recoil eval` and `recoil run`: the arguments into an EvalConfig, the
// evaluation (core/src/pipeline/evaluation_run.cpp), the table printed.
#include <cstdio>

#include "commands.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/evaluation_summary.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/policy_trigger.hpp"
#endif

namespace recoil::cli {

namespace {

int evaluate(const char* command, const pipeline::ScenarioSource& source, pipeline::EvalRequest request) {
  print_warnings(command, source.shared().warnings);
#ifdef RECOIL_WITH_TORCH
  request.facts.trigger_mismatch = [](const std::string& file, const PolicyEvaluation& run) {
    return learning::policy_trigger_mismatch(file, run.trigger_plugin, run.trigger_config_toml);
  };
  request.facts.training_conditions = learning::policy_training_conditions;
#endif
  request.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  request.warning = [](const std::string& line) { std::fprintf(stderr, "recoil eval: warning: %s\n", line.c_str()); };
  const pipeline::EvalOutcome outcome = pipeline::run_evaluation(source, request);
  if (!outcome.replay_note.empty()) std::fprintf(stderr, "recoil eval: note: %s\n", outcome.replay_note.c_str());
  std::printf("%s\n%s\n", outcome.table.c_str(), pipeline::kSummaryTableLegend);
  if (!outcome.robustness_table.empty())
    std::printf("\nRobustness, ‖p‖ (m) per condition (robustness.md):\n%s", outcome.robustness_table.c_str());
  std::printf("results in %s\n", request.out_dir.c_str());
  for (const auto& line : outcome.diverged) std::fprintf(stderr, "recoil eval: %s\n", line.c_str());
  if (outcome.diverged.empty()) return 0;
  std::fprintf(stderr, "recoil eval: %zu episodes diverged; the results and trajectories are kept for inspection\n",
               outcome.diverged.size());
  return 3;
}

}  // namespace

int eval(const EvalArgs& args) {
  try {
    pipeline::EvalRequest request;
    request.config.episodes = args.episodes;
    request.figures = !args.no_plots;
    request.mcap = args.mcap;
    request.config.robustness_suite = args.suite;
    for (const auto& text : args.policies) request.config.policies.push_back(pipeline::parse_policy_choice(text));
    for (const auto& text : args.policy_sets) pipeline::add_policy_setting(request.config.policies, text);
    for (const auto& text : args.train_logs) pipeline::add_train_log(request.config.policies, text);
    request.out_dir = args.out_dir.empty() ? pipeline::default_run_folder("eval") : args.out_dir;
    request.command = "recoil eval " + args.scenario.file;  // as typed, in the order typed
    for (const auto& o : args.scenario.overrides) request.command += " --set " + o;
    for (const auto& p : args.policies) request.command += " --policy " + p;
    for (const auto& p : args.policy_sets) request.command += " --policy-set " + p;
    request.command += " --episodes " + std::to_string(args.episodes);
    if (!args.suite.empty()) request.command += " --suite " + args.suite;
    return evaluate("eval", pipeline::ScenarioSource(args.scenario.file, args.scenario.overrides), std::move(request));
  } catch (const std::exception& e) {
    print_error("eval", e.what());
    return 1;
  }
}

int run(const ScenarioArgs& args, const std::string& out_dir, bool mcap) {
  try {
    const pipeline::ScenarioSource source(args.file, args.overrides);  // the one read of the scenario
    pipeline::EvalRequest request;
    request.config = pipeline::read_eval_config(source.shared());
    request.mcap = mcap;
    request.out_dir = out_dir;
    // A fresh folder per run, named for the scenario and the time.
    if (request.out_dir.empty()) request.out_dir = pipeline::default_run_folder(source.shared().name);
    request.command = pipeline::eval_command_line(source, request.config);
    request.invoked_as = "recoil run " + args.file;
    for (const auto& o : args.overrides) request.invoked_as += " --set " + o;
    return evaluate("run", source, std::move(request));
  } catch (const std::exception& e) {
    print_error("run", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
