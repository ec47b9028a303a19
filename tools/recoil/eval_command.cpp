// `recoil eval`: the paper's evaluation protocol (docs/model.md §5) for several
// policies on the same episodes; tables, per-episode metrics, trajectories,
// a report beside the paper's Table II, and the figures.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "plots.hpp"
#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/evaluation.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/replay.hpp"
#include "recoil/core/rollout.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/policy_trigger.hpp"
#endif

namespace recoil::cli {

namespace {

namespace fs = std::filesystem;

struct PaperRow {
  double p_x, p_y, p_z, p_norm, effort;
};
// Table II of the paper (H = 0, T_t = 0.5 s).
const std::map<std::string, PaperRow> kPaperTable2 = {
    {"Nominal", {0.827, 0.315, 0.219, 0.912, 148}},
    {"I-Policy", {0.278, 0.161, 0.122, 0.344, 238}},
    {"IT-Policy", {0.106, 0.173, 0.101, 0.227, 148}},
};

// Under every printed table: what each column is.
const char* const kTableLegend =
    "p_x, p_y, p_z: RMSE of the position error per axis (m); ‖p‖: their norm (m); Σ_u: Σ_k ‖u(k)‖ of the\n"
    "normalised action; peak: max ‖e_p‖ after the shot (m); recovery: from the shot until ‖e_p‖ stays within\n"
    "0.1 m (s), over the episodes that settled; pitch at shot: > 0 nose down (deg); aim: angle between body x and\n"
    "aim.direction when the shot lands (deg); miss: of a straight jet at aim.target_distance_m (m); both over the\n"
    "episodes with a shot; lost: episodes that left the reward.max_error_m sphere. mean ± sample standard deviation (n − 1) over episodes. Every CSV column: columns.md.";

std::string fmt(double v, int precision = 3) {
  if (std::isinf(v)) return "inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", precision, v);
  return buffer;
}

std::string pm(const Spread& s, int precision = 3) {
  if (std::isnan(s.mean)) return "—";  // no episode had a value (aim metrics without a shot)
  return fmt(s.mean, precision) + (std::isnan(s.std) ? "" : " ± " + fmt(s.std, precision));
}

template <class F>
Spread over(const PolicyEvaluation& run, F field) {
  std::vector<double> values;
  for (const auto& m : run.episodes) values.push_back(field(m));
  return spread(values);
}

// An aim metric over the episodes with a shot (NaN for the others).
template <class F>
Spread over_shots(const PolicyEvaluation& run, F field) {
  std::vector<double> values;
  for (const auto& m : run.episodes) values.push_back(field(m));
  return spread_without_nan(values);
}

// Recovery time over the episodes that settled; the others are counted apart.
Spread settled_recovery(const PolicyEvaluation& run) {
  std::vector<double> values;
  for (const auto& m : run.episodes) values.push_back(m.recovery_s);
  return finite_spread(values);
}

int not_settled(const PolicyEvaluation& run) {
  int count = 0;
  for (const auto& m : run.episodes) count += !std::isfinite(m.recovery_s);
  return count;
}

// A policy.pt flown under another trigger than it was trained with: one line, or "".
std::string trained_trigger_mismatch(const PolicySpec& spec, const PolicyEvaluation& run) {
#ifdef RECOIL_WITH_TORCH
  if (spec.policy_file.empty()) return "";
  return learning::policy_trigger_mismatch(spec.policy_file, run.trigger_plugin, run.trigger_config_toml);
#else
  (void)spec, (void)run;
  return "";
#endif
}

// A policy name as part of a file name: letters, digits, '-', '_' and '.' kept.
std::string file_safe(const std::string& name) {
  std::string out;
  for (char c : name) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  return out;
}

std::string default_out_dir(const std::string& prefix) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + prefix + "-" + stamp;
}

}  // namespace

int eval(const EvalArgs& args) {
  try {
    if (args.policies.empty()) throw std::invalid_argument("give at least one --policy NAME=PATH");
    const std::string out_dir = args.out_dir.empty() ? default_out_dir("eval") : args.out_dir;
    std::vector<PolicySpec> specs;
    for (const auto& text : args.policies) specs.push_back(parse_policy_spec(text));
    std::vector<TrainingCurve> curves;
    std::vector<TrainLogSpec> logs;
    for (const auto& text : args.train_logs) logs.push_back(parse_train_log_spec(text));
    check_eval_inputs(specs, logs);  // before the work: a typo must not cost an evaluation
    for (const auto& log : logs) {
      std::string conditions;
#ifdef RECOIL_WITH_TORCH
      for (const auto& spec : specs)  // what the policy of that name was trained with, from its file
        if (spec.name == log.name && !spec.policy_file.empty())
          conditions = learning::policy_training_conditions(spec.policy_file);
#endif
      curves.push_back({log.name, log.path, conditions});
    }
    for (const auto& text : args.policy_sets) {  // NAME:key=value
      const auto colon = text.find(':');
      PolicySpec* target = nullptr;
      for (auto& spec : specs)
        if (colon != std::string::npos && text.compare(0, colon, spec.name) == 0 && spec.name.size() == colon)
          target = &spec;
      if (!target)
        throw std::invalid_argument("--policy-set " + text + ": expected NAME:key=value with NAME one of the --policy names");
      add_policy_override(*target, text.substr(colon + 1));
    }
    const Scenario scenario = load_scenario(args.scenario.file, args.scenario.overrides);
    // Before minutes of work, not when the disk is full.
    check_timeseries_fits(out_dir, static_cast<uint64_t>(args.policies.size()) * args.episodes * scenario.timing.episode_steps,
                          "policies × episodes × episode_steps");
    print_warnings("eval", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    const bool replay_page = !args.no_plots;
    if (replay_page) check_replay_assets();  // before the work, not after
    const uint64_t replay_episodes =
        (replay_page || args.mcap) ? replay_episodes_that_fit(specs.size(), args.episodes, scenario.timing.episode_steps) : 0;
    std::string command = "recoil eval " + args.scenario.file;
    for (const auto& o : args.scenario.overrides) command += " --set " + o;
    for (const auto& p : args.policies) command += " --policy " + p;
    for (const auto& p : args.policy_sets) command += " --policy-set " + p;
    command += " --episodes " + std::to_string(args.episodes);

    std::vector<PolicyEvaluation> runs;
    std::vector<std::string> warnings;
    for (const auto& spec : specs) {
      const auto start = std::chrono::steady_clock::now();
      runs.push_back(evaluate_policy(args.scenario.file, args.scenario.overrides, spec, args.episodes, &registry,
                                     static_cast<uint32_t>(replay_episodes)));
      if (const std::string w = trained_trigger_mismatch(spec, runs.back()); !w.empty()) {
        std::fprintf(stderr, "recoil eval: warning: %s: %s\n", spec.name.c_str(), w.c_str());
        warnings.push_back(spec.name + ": " + w);
      }
      std::fprintf(stderr, "eval: %s, %u episodes, %.1f s\n", spec.name.c_str(), args.episodes,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    fs::create_directories(out_dir);

    OutputFile metrics(out_dir + "/metrics.csv");
    // Every double to 17 significant digits: it reads back as the same value.
    metrics.stream().precision(17);
    metrics.stream() << "policy,episodes,p_x,p_x_std,p_y,p_y_std,p_z,p_z_std,p_norm,p_norm_std,effort,effort_std,"
                        "peak_m,peak_m_std,recovery_s,recovery_s_std,pitch_at_shot_deg,pitch_at_shot_deg_std,lost,not_settled,"
                        "aim_error_deg,aim_error_deg_std,aim_elevation_deg,aim_elevation_deg_std,aim_azimuth_deg,"
                        "aim_azimuth_deg_std,miss_m,miss_m_std,aim_episodes\n";
    OutputFile episodes(out_dir + "/episodes.csv");
    episodes.stream().precision(17);
    episodes.stream() << "policy,episode,p_x,p_y,p_z,p_norm,effort,peak_m,recovery_s,pitch_at_shot_deg,fire_time_s,"
                         "shot_time_s,impulse_body_x_n_s,steps,lost,aim_error_deg,aim_elevation_deg,aim_azimuth_deg,miss_m\n";
    OutputFile timeseries(out_dir + "/timeseries.csv");
    timeseries.stream() << "policy," << kTimeseriesColumns << "\n";

    std::ostringstream table;
    char miss_heading[64];
    std::snprintf(miss_heading, sizeof miss_heading, "miss at %g m (m)", scenario.aim.target_distance_m);
    table << "| policy | p_x (m) | p_y (m) | p_z (m) | ‖p‖ (m) | Σ_u | peak (m) | recovery (s) | pitch at shot (deg) | "
             "aim (deg) | " << miss_heading << " | lost |\n"
          << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& run : runs) {
      const Spread px = over(run, [](auto& m) { return m.p_x; }), py = over(run, [](auto& m) { return m.p_y; }),
                   pz = over(run, [](auto& m) { return m.p_z; }), pn = over(run, [](auto& m) { return m.p_norm; }),
                   effort = over(run, [](auto& m) { return m.effort; }), peak = over(run, [](auto& m) { return m.peak_m; }),
                   recovery = settled_recovery(run),
                   pitch = over(run, [](auto& m) { return m.pitch_at_shot_deg; }),
                   aim = over_shots(run, [](auto& m) { return m.aim_error_deg; }),
                   elevation = over_shots(run, [](auto& m) { return m.aim_elevation_deg; }),
                   azimuth = over_shots(run, [](auto& m) { return m.aim_azimuth_deg; }),
                   miss = over_shots(run, [](auto& m) { return m.miss_m; });
      int aim_episodes = 0;
      for (const auto& m : run.episodes) aim_episodes += !std::isnan(m.aim_error_deg);
      int crashed = 0;
      for (const auto& m : run.episodes) crashed += m.crashed;
      metrics.stream() << run.name << ',' << run.episodes.size();
      for (const Spread& s : {px, py, pz, pn, effort, peak, recovery, pitch}) metrics.stream() << ',' << s.mean << ',' << s.std;
      metrics.stream() << ',' << crashed << ',' << not_settled(run);
      for (const Spread& s : {aim, elevation, azimuth, miss}) metrics.stream() << ',' << s.mean << ',' << s.std;
      metrics.stream() << ',' << aim_episodes << '\n';
      table << "| " << run.name << " | " << pm(px) << " | " << pm(py) << " | " << pm(pz) << " | " << pm(pn) << " | "
            << pm(effort, 0) << " | " << pm(peak, 2) << " | " << pm(recovery, 2)
            << (not_settled(run) ? " (" + std::to_string(not_settled(run)) + " not settled)" : std::string()) << " | "
            << pm(pitch, 1) << " | " << pm(aim, 1) << " | " << pm(miss, 2) << " | " << crashed << " of "
            << run.episodes.size() << " |\n";
      for (size_t e = 0; e < run.episodes.size(); ++e) {
        const auto& m = run.episodes[e];
        const auto& t = run.traces[e];
        episodes.stream() << run.name << ',' << e << ',' << m.p_x << ',' << m.p_y << ',' << m.p_z << ',' << m.p_norm << ','
                          << m.effort << ',' << m.peak_m << ',' << m.recovery_s << ',' << m.pitch_at_shot_deg << ','
                          << t.fire_time_s << ',' << t.shot_time_s << ',' << t.impulse_body_x_n_s << ',' << m.steps << ','
                          << (m.crashed ? 1 : 0) << ',' << m.aim_error_deg << ',' << m.aim_elevation_deg << ','
                          << m.aim_azimuth_deg << ',' << m.miss_m << '\n';
      }
      timeseries.stream() << run.timeseries_csv;
    }

    std::vector<std::string> plots;
    try {
      if (!args.no_plots) plots = write_evaluation_plots(out_dir, runs, scenario, curves);
    } catch (const std::exception& e) {  // a figure is not worth the results
      std::fprintf(stderr, "recoil eval: warning: no figures: %s\n", e.what());
    }

    std::string replay_note;
    ReplayOutputs replay;
    if (replay_page || args.mcap) {
      if (replay_episodes == 0) {
        replay_note = "no replay.html or episodes.mcap: one episode of every policy holds " +
                      std::to_string(specs.size() * scenario.timing.episode_steps) + " samples, over the " +
                      std::to_string(kReplayMaxSamples) + " a replay holds";
      } else {
        const ReplayData data =
            replay_from_evaluations(runs, scenario, args.episodes, args.invoked_as.empty() ? command : args.invoked_as);
        replay_note = replay_decimation_note(data);
        replay = write_replay_outputs(data, out_dir, replay_page, args.mcap);
      }
    }

    OutputFile report(out_dir + "/report.md");
    std::ostream& r = report.stream();
    r << "# Evaluation: " << scenario.name << "\n\n"
      << "`" << command << "`\n\n"
      << args.episodes << " episodes, the same for every policy (same initial states, fire times, δ and shot forces; "
      << "seed " << scenario.seed << "). Mean ± sample standard deviation (n − 1) over episodes. p_j is the true RMSE "
      << "sqrt(mean_k e_j²) (the paper prints a sum of square roots: a typo); Σ_u = Σ_k ‖u(k)‖ on the normalised "
      << "action; recovery: from the shot until ‖e_p‖ stays within 0.1 m, over the episodes that settled; pitch > 0 tilts the thrust towards +x, "
      << "against the recoil; aim: the angle between body x (the cannon) and the aim direction ("
      << "[" << scenario.aim.direction[0] << ", " << scenario.aim.direction[1] << ", " << scenario.aim.direction[2]
      << "], world) at the instant the shot lands, miss: where a straight jet along body x crosses the plane "
      << "perpendicular to the aim at the target " << scenario.aim.target_distance_m << " m away, its distance "
      << "from the target (both over the episodes with a shot; elevation and azimuth in metrics.csv); lost: episodes that left the reward.max_error_m sphere, scored over the steps they flew.\n\n"
      << table.str() << "\n";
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
    bool any_paper = false;
    for (const auto& run : runs) any_paper |= kPaperTable2.count(run.name) > 0;
    if (any_paper) {
      r << "## Beside the paper's Table II\n\n| policy | p_x | p_y | p_z | ‖p‖ | Σ_u |\n|---|---|---|---|---|---|\n";
      for (const auto& run : runs) {
        auto it = kPaperTable2.find(run.name);
        if (it == kPaperTable2.end()) continue;
        const PaperRow& p = it->second;
        r << "| " << run.name << " (paper) | " << fmt(p.p_x) << " | " << fmt(p.p_y) << " | " << fmt(p.p_z) << " | "
          << fmt(p.p_norm) << " | " << fmt(p.effort, 0) << " |\n";
        r << "| " << run.name << " (recoil) | " << fmt(over(run, [](auto& m) { return m.p_x; }).mean) << " | "
          << fmt(over(run, [](auto& m) { return m.p_y; }).mean) << " | " << fmt(over(run, [](auto& m) { return m.p_z; }).mean)
          << " | " << fmt(over(run, [](auto& m) { return m.p_norm; }).mean) << " | "
          << fmt(over(run, [](auto& m) { return m.effort; }).mean, 0) << " |\n";
      }
      r << "\nThe absolute numbers are not expected to match: the paper gives neither the impulse duration "
           "(ours: 10 ms rectangular), nor the reward constants, nor its controller gains, and it trains with "
           "rl_games on a GPU with 10 seeds. What should hold is the ordering (IT-Policy best on p_x, Nominal "
           "worst), the size of the gain and the IT-Policy's pre-tilt before the shot (pitch at shot).\n\n";
    }
    if (replay.page) r << "The 3D replay of the episodes: [replay.html](replay.html)" << (replay_note.empty() ? "" : " (" + replay_note + ")") << ".\n\n";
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
    for (auto& file : resolved) file->commit();
    write_provenance(out_dir, groups);
    write_data_dictionary(out_dir, {"metrics.csv", "episodes.csv", "timeseries.csv"});
    if (!replay_note.empty()) std::fprintf(stderr, "recoil eval: note: %s\n", replay_note.c_str());
    std::printf("%s\n%s\n", table.str().c_str(), kTableLegend);
    std::printf("results in %s\n", out_dir.c_str());
    const std::vector<std::string> diverged = diverged_episodes(runs);
    for (const auto& line : diverged) std::fprintf(stderr, "recoil eval: %s\n", line.c_str());
    if (!diverged.empty()) {
      std::fprintf(stderr, "recoil eval: %zu episodes diverged; the results and trajectories are kept for inspection\n",
                   diverged.size());
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("eval", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
