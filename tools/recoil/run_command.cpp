// `recoil run`: the main job, the scenario's [eval] section evaluated; and the
// evaluation's printing that `recoil eval` shares.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/evaluation_summary.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/policy_trigger.hpp"
#endif

namespace recoil::cli {

int evaluate(const char* command, const pipeline::ScenarioSource& source, pipeline::EvalRequest request) {
  print_warnings(command, source.shared().warnings);
#ifdef RECOIL_WITH_TORCH
  if (!request.facts.read_record) request.facts.read_record = learning::read_policy_record;
#endif
  request.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  // Messages name the command the user typed: "recoil run: ..." or "recoil eval: ...".
  request.warning = [command](const std::string& line) { std::fprintf(stderr, "recoil %s: warning: %s\n", command, line.c_str()); };
  const pipeline::EvalOutcome outcome = pipeline::run_evaluation(source, request);
  if (!outcome.replay_note.empty()) std::fprintf(stderr, "recoil %s: note: %s\n", command, outcome.replay_note.c_str());
  std::printf("%s\n%s\n", outcome.table.c_str(), pipeline::kSummaryTableLegend);
  if (!outcome.robustness_table.empty())
    std::printf("\nRobustness, ‖p‖ (m) per condition (robustness.md):\n%s", outcome.robustness_table.c_str());
  std::printf("results in %s\n", request.out_dir.c_str());
  for (const auto& line : outcome.diverged) std::fprintf(stderr, "recoil %s: %s\n", command, line.c_str());
  if (outcome.diverged.empty()) return 0;
  std::fprintf(stderr, "recoil %s: %zu episodes diverged; the results and trajectories are kept for inspection\n",
               command, outcome.diverged.size());
  return 3;
}

namespace {

struct RunArgs {
  ScenarioArgs scenario{"scenarios/paper.toml", {}};
  std::string out_dir;  // empty: runs/<scenario>-<time>
  bool mcap = false;
};

int run(const RunArgs& args) {
  try {
    const pipeline::ScenarioSource source(args.scenario.file, args.scenario.overrides);  // the one read of the scenario
    pipeline::EvalRequest request;
    request.config = pipeline::read_eval_config(source.shared());
    request.mcap = args.mcap;
    request.out_dir = args.out_dir;
    // A fresh folder per run, named for the scenario and the time.
    if (request.out_dir.empty()) request.out_dir = pipeline::default_run_folder(source.shared().name);
    request.command = pipeline::eval_command_line(source, request.config);
    request.invoked_as = "recoil run " + args.scenario.file;
    for (const auto& o : args.scenario.overrides) request.invoked_as += " --set " + o;
    return evaluate("run", source, std::move(request));
  } catch (const std::exception& e) {
    print_error("run", e.what());
    return 1;
  }
}

}  // namespace

Command register_run(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand(
      "run", "The main job: evaluate the shipped policies under the paper's protocol; table and figures in runs/");
  cmd->add_option("file", args->scenario.file, "Scenario with an [eval] section")->capture_default_str();
  cmd->add_option("--out", args->out_dir, "Output folder (default runs/<scenario>-<time>)");
  add_set_option(*cmd, args->scenario.overrides);
  cmd->add_flag("--mcap", args->mcap, "Also write episodes.mcap (Foxglove)");
  return {cmd, [args] { return run(*args); }, true};
}

}  // namespace recoil::cli
