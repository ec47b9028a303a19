#include "recoil/pipeline/evaluation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/replay.hpp"
#include "recoil/core/rollout.hpp"
#include "recoil/pipeline/evaluation_summary.hpp"
#include "recoil/pipeline/figures.hpp"
#include "recoil/pipeline/replay_input.hpp"
#include "recoil/pipeline/robustness.hpp"
#include "recoil/px4/ulog_flight_log.hpp"

namespace recoil::pipeline {

namespace fs = std::filesystem;

namespace {

// Every file an evaluation may write beside the ones it always rewrites
// (metrics, episodes, timeseries, report, provenance, columns). Removed once
// this evaluation's results are in hand, so that a folder used before holds
// no result of the earlier run this one did not write again (a robustness
// table, figures, a replay, another policy's scenario file) for a reader to
// mistake for this run's. Nothing else in the folder is touched.
void remove_earlier_evaluation_outputs(const std::string& out_dir) {
  std::error_code ec;
  for (const char* file : {"robustness.csv", "robustness.md", "robustness.png", "replay.html", "episodes.mcap",
                           "position_error.png", "actions.png", "snapshots.png", "aim_window.png",
                           "training_curves.png"})
    fs::remove(fs::path(out_dir) / file, ec);
  if (!fs::exists(fs::path(out_dir) / "ulog.partial", ec)) fs::remove_all(fs::path(out_dir) / "ulog", ec);  // flight logs
  std::vector<fs::path> policy_scenarios;  // scenario.<policy>.toml, not a training's scenario.toml
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("scenario.", 0) == 0 && name != "scenario.toml" && entry.path().extension() == ".toml")
      policy_scenarios.push_back(entry.path());
  }
  for (const fs::path& file : policy_scenarios) fs::remove(file, ec);
}

// A policy name as part of a file name: letters, digits, '-', '_' and '.' kept.
std::string file_safe(const std::string& name) {
  std::string out;
  for (char c : name) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  return out;
}

std::string read_scenario_text(const std::string& file) {
  try {
    return read_input_file(file, "scenario file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({e.what()});
  }
}

}  // namespace

ScenarioSource::ScenarioSource(std::string file, std::vector<std::string> overrides)
    : ScenarioSource(file, read_scenario_text(file), std::move(overrides)) {}

ScenarioSource::ScenarioSource(std::string file, std::string text, std::vector<std::string> overrides)
    : file_(std::move(file)), text_(std::move(text)), override_text_(std::move(overrides)),
      shared_(parse_scenario(text_, file_, override_text_)) {
  // The overrides passed the scenario's own checks above: typed once here.
  for (const auto& o : override_text_) overrides_.push_back(parse_setting(o, "--set"));
}

ScenarioSource ScenarioSource::with_overrides(std::vector<std::string> overrides) const {
  return ScenarioSource(file_, text_, std::move(overrides));
}

Scenario ScenarioSource::for_policy(const PolicyChoice& policy, uint32_t episodes) const {
  toml::table document = toml::parse(text_, file_);  // parsed again, not read: source lines kept for messages
  for (const Setting& s : overrides_) apply_setting(document, s);
  const std::string chosen = "--policy " + policy.name + "=" + policy.given;
  auto set = [&](const std::string& key, Setting::Value value, const std::string& origin) {
    apply_setting(document, Setting{key, std::move(value), key, origin});
  };
  switch (policy.source) {
    case PolicySource::policy_file:
      set("policy.plugin", std::string("mlp"), chosen);
      set("policy.config.file", policy.path, chosen);
      break;
    case PolicySource::plugin:
      set("policy.plugin", policy.path, chosen);
      for (const Setting& s : policy.plugin_config) apply_setting(document, s);
      break;
    case PolicySource::shared_object: set("policy.plugin", policy.path, chosen); break;
  }
  for (const Setting& s : policy.settings) apply_setting(document, s);
  set("scenario.envs", int64_t{episodes}, "--episodes");
  set("scenario.episodes", int64_t{1}, "--episodes");
  return read_scenario_document(std::move(document), file_);
}

std::string eval_command_line(const ScenarioSource& scenario, const EvalConfig& config) {
  std::string command = "recoil eval " + scenario.file();
  for (const auto& o : scenario.overrides()) command += " --set " + o;
  for (const auto& p : config.policies) command += " --policy " + p.name + "=" + p.given;
  for (const auto& p : config.policies)
    for (const auto& s : p.settings) command += " --policy-set " + p.name + ":" + s.given;
  command += " --episodes " + std::to_string(config.episodes);
  if (!config.robustness_suite.empty()) command += " --suite " + config.robustness_suite;
  return command;
}

std::string default_run_folder(const std::string& prefix) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + prefix + "-" + stamp;
}

EvalOutcome run_evaluation(const ScenarioSource& source, const EvalRequest& request) {
  const EvalConfig& config = request.config;
  const std::string& out_dir = request.out_dir;
  const Scenario& scenario = source.shared();
  const auto warn = [&](const std::string& line) {
    if (request.warning) request.warning(line);
  };
  if (config.policies.empty()) throw std::invalid_argument("give at least one --policy NAME=PATH");
  check_eval_config(config);  // before the work: a typo must not cost an evaluation
  std::vector<TrainingCurve> curves;
  for (const auto& policy : config.policies)
    if (!policy.train_log.empty()) {
      // What the policy was trained with, from its file.
      const std::string conditions = request.facts.training_conditions && !policy.policy_file().empty()
                                         ? request.facts.training_conditions(policy.policy_file())
                                         : "";
      curves.push_back({policy.name, policy.train_log, conditions});
    }
  // Before minutes of work, not when the disk is full.
  check_timeseries_fits(out_dir, static_cast<uint64_t>(config.policies.size()) * config.episodes * scenario.timing.episode_steps,
                        "policies × episodes × episode_steps");
  // The suite is read and every condition checked before the work, too.
  std::optional<RobustnessSuite> suite;
  if (!config.robustness_suite.empty()) {
    suite = load_robustness_suite(config.robustness_suite);
    check_robustness_suite(source, *suite);
    check_eval_config(EvalConfig{suite->episodes, robustness_policies(config.policies, *suite), ""});
  }
  PluginRegistry registry(scenario.plugin_search_path);
  const bool replay_page = request.figures;
  if (replay_page) check_replay_assets();  // before the work, not after
  const uint64_t replay_episodes =
      (replay_page || request.mcap)
          ? replay_episodes_that_fit(config.policies.size(), config.episodes, scenario.timing.episode_steps)
          : 0;

  std::vector<PolicyEvaluation> runs;
  std::vector<std::string> warnings;
  std::unique_ptr<px4::FlightLogFolder> ulog;  // out_dir/ulog, with request.ulog
  for (const auto& policy : config.policies) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::string> own;
    for (const auto& s : policy.settings) own.push_back(s.given);
    const Scenario flown = source.for_policy(policy, config.episodes);
    // The flight logs need every episode's rows; the replay keeps its first ones after they are written.
    runs.push_back(evaluate_policy(flown, policy.name, own, &registry,
                                   request.ulog ? config.episodes : static_cast<uint32_t>(replay_episodes)));
    if (request.ulog) {
      if (!ulog) ulog = std::make_unique<px4::FlightLogFolder>(out_dir);
      PolicyEvaluation& run = runs.back();
      for (size_t e = 0; e < run.rows.size(); ++e) {
        const std::string episode = "episode" + std::to_string(e);
        const EpisodeTrace& trace = run.traces[e];
        ulog->write(px4::flight_log_file_stem(policy.name, episode),
                    px4::flight_log_setup(flown, policy.name, episode, request.ulog_accelerometer_noise_m_s2,
                                          flown.seed * 1000003ull + e),
                    run.rows[e], trace.crashed ? "lost at t = " + std::to_string(trace.end_time_s) + " s: " + trace.end_detail : "");
      }
      run.rows.resize(std::min<size_t>(run.rows.size(), replay_episodes));
    }
    const std::string w = request.facts.trigger_mismatch && !policy.policy_file().empty()
                              ? request.facts.trigger_mismatch(policy.policy_file(), runs.back())
                              : "";
    if (!w.empty()) {
      warn(policy.name + ": " + w);
      warnings.push_back(policy.name + ": " + w);
    }
    char line[256];
    std::snprintf(line, sizeof line, "eval: %s, %u episodes, %.1f s", policy.name.c_str(), config.episodes,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (request.progress) request.progress(line);
  }
  std::optional<RobustnessResult> robustness;
  if (suite) {
    const auto start = std::chrono::steady_clock::now();
    if (request.progress)
      request.progress("robustness suite " + suite->name + ": " + std::to_string(suite->conditions.size()) +
                       " conditions, " + std::to_string(suite->episodes) + " episodes each");
    if (request.progress)
      for (const auto& note : robustness_policy_notes(config.policies, *suite)) request.progress("robustness suite: " + note);
    robustness = run_robustness(source, config.policies, *suite, request.progress);
    char line[128];
    std::snprintf(line, sizeof line, "robustness suite: %.1f s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (request.progress) request.progress(line);
  }
  fs::create_directories(out_dir);
  remove_earlier_evaluation_outputs(out_dir);

  std::vector<PolicySummary> summaries;
  for (const auto& run : runs) summaries.push_back(summarize(run));
  OutputFile metrics(out_dir + "/metrics.csv");
  write_metrics_csv(metrics.stream(), summaries);
  OutputFile episodes(out_dir + "/episodes.csv");
  write_episodes_csv(episodes.stream(), runs);
  OutputFile timeseries(out_dir + "/timeseries.csv");
  // Columns for the most rotors any policy's airframe has; the rows of one with fewer end in empty cells.
  uint32_t rotor_columns = 0;
  for (const auto& run : runs) rotor_columns = std::max(rotor_columns, run.rotor_count);
  timeseries.stream() << "policy," << timeseries_columns(rotor_columns) << "\n";
  for (const auto& run : runs) {
    const std::string empty_cells(rotor_columns - run.rotor_count, ',');
    if (empty_cells.empty()) {
      timeseries.stream() << run.timeseries_csv;
      continue;
    }
    for (size_t start = 0, end; start < run.timeseries_csv.size(); start = end + 1) {
      end = run.timeseries_csv.find('\n', start);
      timeseries.stream().write(run.timeseries_csv.data() + start, static_cast<std::streamsize>(end - start));
      timeseries.stream() << empty_cells << '\n';
    }
  }
  EvalOutcome outcome;
  outcome.table = summary_table(summaries, scenario.aim.target_distance_m);

  std::vector<std::string> plots;
  try {
    if (request.figures) plots = write_evaluation_plots(out_dir, runs, scenario, curves);
  } catch (const std::exception& e) {  // a figure is not worth the results
    warn(std::string("no figures: ") + e.what());
  }

  ReplayOutputs replay;
  if (replay_page || request.mcap) {
    if (replay_episodes == 0) {
      outcome.replay_note = "no replay.html or episodes.mcap: one episode of every policy holds " +
                            std::to_string(config.policies.size() * scenario.timing.episode_steps) +
                            " samples, over the " + std::to_string(kReplayMaxSamples) + " a replay holds";
    } else {
      const ReplayData data = replay_from_evaluations(runs, scenario, config.episodes,
                                                      request.invoked_as.empty() ? request.command : request.invoked_as);
      outcome.replay_note = replay_decimation_note(data);
      replay = write_replay_outputs(data, out_dir, replay_page, request.mcap);
    }
  }

  OutputFile report(out_dir + "/report.md");
  std::ostream& r = report.stream();
  r << "# Evaluation: " << scenario.name << "\n\n"
    << "`" << request.command << "`\n\n"
    << config.episodes << " episodes, the same for every policy (same initial states, fire times, δ and shot forces; "
    << "seed " << scenario.seed << "). Mean ± sample standard deviation (n − 1) over episodes. p_j is the true RMSE "
    << "sqrt(mean_k e_j²) (the paper prints a sum of square roots: a typo); Σ_u = Σ_k ‖u(k)‖ on the normalised "
    << "action; recovery: from the shot until ‖e_p‖ stays within 0.1 m, over the episodes that settled; pitch > 0 tilts the thrust towards +x, "
    << "against the recoil; aim: the angle between body x (the cannon) and the aim direction ("
    << "[" << scenario.aim.direction[0] << ", " << scenario.aim.direction[1] << ", " << scenario.aim.direction[2]
    << "], world) at the instant the shot lands, miss: where a straight jet along body x crosses the plane "
    << "perpendicular to the aim at the target " << scenario.aim.target_distance_m << " m away, its distance "
    << "from the target (both over the episodes with a shot; elevation and azimuth in metrics.csv); lost: episodes that left the reward.max_error_m sphere, scored over the steps they flew.\n\n"
    << outcome.table << "\n";
  bool any_own = false;
  for (const auto& run : runs) any_own |= !run.own_overrides.empty();
  if (any_own) {
    r << "Policies with settings of their own (on the same episodes):\n\n";
    for (const auto& run : runs)
      if (!run.own_overrides.empty()) {
        r << "- " << run.name << ":";
        for (const auto& o : run.own_overrides) r << " `" << o << "`";
        r << "\n";
      }
    r << "\n";
  }
  for (const auto& w : warnings) r << "**Warning:** " << w << "\n\n";
  r << paper_table2_section(summaries);
  if (replay.page)
    r << "The 3D replay of the episodes: [replay.html](replay.html)"
      << (outcome.replay_note.empty() ? "" : " (" + outcome.replay_note + ")") << ".\n\n";
  if (robustness) {
    try {
      write_robustness(out_dir, *robustness, *suite, request.command + " (robustness suite " + suite->file + ")",
                       request.figures);
    } catch (const std::exception& e) {  // the heat map, most likely: the tables are written first
      warn(std::string("robustness figure: ") + e.what());
    }
    r << "## Robustness\n\n‖p‖ (m) over " << suite->episodes << " episodes per condition (seed " << suite->seed
      << "), every policy on the same episodes; **lost k/n**: episodes that left the " << scenario.reward.max_error_m
      << " m sphere. Settings of each condition, p_x, peak and recovery: [robustness.md](robustness.md), "
      << "[robustness.csv](robustness.csv).\n\n"
      << robustness_table(*robustness) << (request.figures ? "\n![robustness](robustness.png)\n\n" : "\n");
    outcome.robustness_table = robustness_table(*robustness);
  }
  if (!plots.empty()) {
    r << "## Figures\n\n";
    for (const auto& p : plots) r << "![" << fs::path(p).stem().string() << "](" << fs::path(p).filename().string() << ")\n\n";
  }
  // Provenance: the scenario each policy flew, resolved, and the build, command and plugin files.
  std::vector<std::unique_ptr<OutputFile>> resolved;
  std::vector<PluginGroup> groups;
  std::set<std::string> taken;
  for (const auto& run : runs) {
    std::string stem = file_safe(run.name);
    while (!taken.insert(stem).second) stem += "_";
    resolved.push_back(std::make_unique<OutputFile>(out_dir + "/scenario." + stem + ".toml"));
    resolved.back()->stream() << run.resolved_scenario_toml;
    groups.push_back({run.name, run.plugins});
  }
  metrics.commit();
  episodes.commit();
  timeseries.commit();
  report.commit();
  replay.commit();
  if (ulog) ulog->commit();
  for (auto& file : resolved) file->commit();
  write_provenance(out_dir, groups);
  if (robustness)
    write_data_dictionary(out_dir, {"metrics.csv", "episodes.csv", "timeseries.csv", "robustness.csv"}, rotor_columns);
  else
    write_data_dictionary(out_dir, {"metrics.csv", "episodes.csv", "timeseries.csv"}, rotor_columns);
  outcome.diverged = diverged_episodes(runs);
  return outcome;
}

}  // namespace recoil::pipeline
