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
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/replay.hpp"
#include "recoil/pipeline/evaluation_summary.hpp"
#include "recoil/pipeline/figures.hpp"
#include "recoil/pipeline/replay_input.hpp"
#include "recoil/pipeline/robustness.hpp"
#include "recoil/pipeline/rollout.hpp"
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
  for (const char* file : {"robustness.csv", "robustness.md", "robustness.png", "robustness_scenarios.toml", "replay.html", "episodes.mcap",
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
    : ScenarioSource(file, read_scenario_text(file), std::move(overrides), {}) {}

ScenarioSource::ScenarioSource(std::string file, std::vector<std::string> overrides, std::vector<ScenarioPatch> patches)
    : ScenarioSource(file, read_scenario_text(file), std::move(overrides), std::move(patches)) {}

namespace {
// Each override parsed once (ScenarioError on a bad one), then the patches.
std::vector<ScenarioPatch> all_patches(std::vector<ScenarioPatch> patches, const std::vector<std::string>& overrides) {
  std::vector<ScenarioPatch> all = parse_scenario_patches(overrides);
  for (auto& patch : patches) all.push_back(std::move(patch));
  return all;
}
}  // namespace

ScenarioSource::ScenarioSource(std::string file, std::string text, std::vector<std::string> overrides,
                               std::vector<ScenarioPatch> patches)
    : file_(std::move(file)), text_(std::move(text)), override_text_(std::move(overrides)),
      patches_(all_patches(std::move(patches), override_text_)), shared_(parse_scenario_with_patches(text_, file_, patches_)) {}

ScenarioSource ScenarioSource::with_overrides(std::vector<std::string> overrides) const {
  return ScenarioSource(file_, text_, std::move(overrides), given_patches());
}

std::vector<ScenarioPatch> ScenarioSource::given_patches() const {
  return {patches_.begin() + static_cast<std::ptrdiff_t>(override_text_.size()), patches_.end()};
}

ScenarioSource ScenarioSource::with_patches(std::vector<std::string> overrides, std::vector<ScenarioPatch> patches) const {
  return ScenarioSource(file_, text_, std::move(overrides), std::move(patches));
}

Scenario ScenarioSource::for_policy(const PolicyChoice& policy, uint32_t episodes) const {
  // Parsed again, not read: source lines kept for messages; the world merged in.
  toml::table document = parse_scenario_document(text_, file_);
  {
    Diagnostics diagnostics;
    for (const auto& p : patches_) if (p.key == "world") apply_scenario_patch(document, p, diagnostics);
    for (const auto& p : patches_) if (p.key != "world") apply_scenario_patch(document, p, diagnostics);
    diagnostics.throw_if_any();
  }
  const std::string chosen = "--policy " + policy.name + "=" + policy.given;
  auto set = [&](const std::string& key, Setting::Value value, const std::string& origin) {
    apply_setting(document, Setting{key, std::move(value), key, origin});
  };
  // A policy file flies with the action scaling and history it was trained with; its own settings win.
  if (const PolicyRecord* record = policy.record.get()) {
    const std::string origin = policy.name + "'s policy file";
    set("action.max_collective_thrust_n", record->max_collective_thrust_n, origin);
    set("action.max_body_rate_rad_s", record->max_body_rate_rad_s, origin);
    set("observation.history_steps", int64_t{record->history_steps}, origin);
  }
  std::vector<const Setting*> slot_settings;  // policy.config.*: the typed slot's, below
  for (const Setting& s : policy.settings)
    if (s.key.rfind("policy.config.", 0) == 0) slot_settings.push_back(&s);
    else apply_setting(document, s);
  set("scenario.envs", int64_t{episodes}, "--episodes");
  set("scenario.episodes", int64_t{1}, "--episodes");
  Scenario scenario = read_scenario_document(std::move(document), file_);

  // The policy slot, typed: the plugin and its configuration, not written into the document and read back.
  PluginChoice slot;
  slot.slot = "policy";
  slot.location = chosen;
  slot.name_or_path = policy.source == PolicySource::policy_file ? "mlp" : policy.path;
  if (slot.name_or_path == scenario.policy.name_or_path) {  // the keys the file gave this plugin stay
    slot.config = scenario.policy.config;
    slot.config_origins = scenario.policy.config_origins;
  }
  auto configure = [&](const std::string& key, const Setting::Value& value, const std::string& origin) {
    std::visit([&](const auto& v) { slot.config.insert_or_assign(key, v); }, value);
    slot.config_origins[key] = origin;
  };
  if (policy.source == PolicySource::policy_file) configure("file", policy.path, chosen);
  for (const Setting& s : policy.plugin_config) configure(s.key.substr(14), s.value, s.origin);
  for (const Setting* s : slot_settings) configure(s->key.substr(14), s->value, s->origin);
  // As the reader resolves a slot: its plugin; the plugin's resolved config joins it once loaded (resolved_scenario).
  scenario.resolved.insert_or_assign("policy", toml::table{{"plugin", slot.name_or_path}});
  scenario.policy = std::move(slot);
  return scenario;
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
  // The suite is read and every condition checked before the work, too.
  std::optional<RobustnessSuite> suite;
  if (!config.robustness_suite.empty()) {
    suite = load_robustness_suite(config.robustness_suite);
    check_robustness_suite(source, *suite);
    check_eval_config(EvalConfig{suite->episodes, robustness_policies(config.policies, *suite), ""});
  }
  // Each policy file's record, read once for the evaluation and the suite: what it flies by default, and its world.
  std::vector<PolicyChoice> policies = config.policies;
  {
    std::vector<PolicyChoice> all = policies;
    if (suite) all.insert(all.end(), suite->policies.begin(), suite->policies.end());
    attach_policy_records(all, request.facts.read_record);
    std::copy_n(all.begin(), policies.size(), policies.begin());
    if (suite) std::copy(all.begin() + static_cast<std::ptrdiff_t>(policies.size()), all.end(), suite->policies.begin());
  }
  std::vector<TrainingCurve> curves;
  for (const auto& policy : policies)
    if (!policy.train_log.empty())  // what the policy was trained with, from its file
      curves.push_back({policy.name, policy.train_log, policy.record ? training_conditions(*policy.record) : ""});
  // Before minutes of work, not when the disk is full.
  check_timeseries_fits(out_dir, static_cast<uint64_t>(config.policies.size()) * config.episodes * scenario.timing.episode_steps,
                        "policies × episodes × episode_steps");
  PluginRegistry registry(scenario.plugin_search_path);
  const bool replay_page = request.figures;
  if (replay_page) check_replay_assets();  // before the work, not after
  const uint64_t replay_episodes =
      (replay_page || request.mcap)
          ? replay_episodes_that_fit(config.policies.size(), config.episodes, scenario.timing.episode_steps)
          : 0;

  std::vector<PolicyEvaluation> runs;
  std::vector<std::string> warnings, world_notes;
  std::unique_ptr<px4::FlightLogFolder> ulog;  // out_dir/ulog, with request.ulog
  for (const auto& policy : policies) {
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
    if (policy.record) {  // its training world against the one it flew
      const std::string w = world_mismatch(*policy.record, runs.back().world);
      if (!w.empty()) {
        warn(policy.name + ": " + w);
        warnings.push_back(policy.name + ": " + w);
      }
      world_notes.push_back(policy.name + ": " + (w.empty() ? "flown in the world it was trained in" : w) +
                            (policy.record->world.empty()
                                 ? " (its file, older than the world record, carries only its action scaling, "
                                   "policy rate, history and trigger)"
                                 : ""));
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
      for (const auto& note : robustness_policy_notes(policies, *suite)) request.progress("robustness suite: " + note);
    robustness = run_robustness(source, policies, *suite, request.progress);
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
  if (!world_notes.empty()) {
    r << "Each policy file flies with the action scaling and history it records, unless its own settings say "
         "otherwise; its training world against this one (airframe, cannon, trigger, lead time, action, timing):\n\n";
    for (const auto& note : world_notes) r << "- " << note << "\n";
    r << "\n";
  }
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
