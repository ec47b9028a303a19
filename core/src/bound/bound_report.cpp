// `recoil bound`'s outputs: the bound beside the controllers in eval's files,
// the starts per episode, and the controllers' error over the bound.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "bound_figure.hpp"
#include "recoil/bound/bound.hpp"
#include "recoil/core/atomic_write.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/pipeline/evaluation_summary.hpp"
#include "recoil/pipeline/figures.hpp"
#include "recoil/pipeline/robustness.hpp"

namespace recoil::bound {

namespace fs = std::filesystem;
using pipeline::format_number;

namespace {

std::string csv_text(const std::string& s) {
  return s.find_first_of(",\"\n") == std::string::npos ? s : "\"" + s + "\"";  // names hold no quotes
}

// bound.csv: one row per condition, episode and start.
void append_starts(std::ostringstream& csv, const ConditionBound& c) {
  for (size_t e = 0; e < c.episodes.size(); ++e)
    for (size_t s = 0; s < c.episodes[e].starts.size(); ++s) {
      const StartResult& r = c.episodes[e].starts[s];
      csv << csv_text(c.condition.empty() ? "protocol" : c.condition) << "," << e << "," << csv_text(r.start) << ","
          << format_number(r.initial_m, 6) << "," << format_number(r.optimised_m, 6) << "," << r.iterations << ","
          << (s == c.episodes[e].chosen ? 1 : 0) << "," << format_number(c.episodes[e].validated_m, 6) << "\n";
    }
}

// Per kind of start ("lq_oracle", "best", "hover"): the mean objective
// before and after the optimisation, and how often it gave the bound.
std::string starts_table(const ConditionBound& c) {
  std::vector<std::string> kinds;
  std::vector<double> before, after;
  std::vector<int> count, chosen;
  for (const auto& e : c.episodes)
    for (size_t s = 0; s < e.starts.size(); ++s) {
      const std::string kind = e.starts[s].start.substr(0, e.starts[s].start.find(':'));
      size_t k = std::find(kinds.begin(), kinds.end(), kind) - kinds.begin();
      if (k == kinds.size()) kinds.push_back(kind), before.push_back(0), after.push_back(0), count.push_back(0), chosen.push_back(0);
      before[k] += e.starts[s].initial_m, after[k] += e.starts[s].optimised_m, ++count[k];
      chosen[k] += s == e.chosen;
    }
  std::ostringstream out;
  out << "| start | episodes | mean before (m) | mean after (m) | gave the bound |\n|---|---|---|---|---|\n";
  for (size_t k = 0; k < kinds.size(); ++k)
    out << "| " << kinds[k] << " | " << count[k] << " | " << format_number(before[k] / count[k], 4) << " | "
        << format_number(after[k] / count[k], 4) << " | " << chosen[k] << " |\n";
  return out.str();
}

double optimiser_vs_flight(const ConditionBound& c) {  // the largest |optimiser − validated|, m
  double worst = 0;
  for (const auto& e : c.episodes) worst = std::max(worst, std::abs(e.starts[e.chosen].optimised_m - e.validated_m));
  return worst;
}

}  // namespace

std::string run_bound(const pipeline::ScenarioSource& source, const BoundRequest& request) {
  const pipeline::EvalConfig config = pipeline::read_eval_config(source.shared(), true);
  PluginRegistry registry(source.shared().plugin_search_path);
  std::vector<ConditionBound> results;
  pipeline::RobustnessSuite suite;
  // The scenario's (or the suite's) controllers, those given beside them,
  // their settings, and each policy file's record: each flies as `recoil eval` flies it.
  auto controllers = [&](std::vector<pipeline::PolicyChoice> policies) {
    policies.insert(policies.end(), request.more_policies.begin(), request.more_policies.end());
    for (const auto& setting : request.policy_settings) pipeline::add_policy_setting(policies, setting);
    pipeline::attach_policy_records(policies, request.read_record);
    return policies;
  };
  if (request.suite_file.empty()) {
    const uint32_t episodes = request.episodes ? request.episodes : config.episodes;
    results.push_back(bound_condition(source, controllers(config.policies), episodes, request.options, registry));
  } else {
    suite = pipeline::load_robustness_suite(request.suite_file);
    if (request.episodes) suite.episodes = request.episodes;
    pipeline::check_robustness_suite(source, suite);
    std::vector<pipeline::ScenarioSource> conditions;  // each resolved once, checked and then flown
    for (const auto& condition : suite.conditions) conditions.push_back(pipeline::condition_source(source, suite, condition));
    if (request.options.landings > 0)  // before any condition is flown
      for (size_t i = 0; i < conditions.size(); ++i)
        check_warned_scenario(conditions[i].shared(), "condition '" + suite.conditions[i].name + "'");
    const std::vector<pipeline::PolicyChoice> policies = controllers(pipeline::robustness_policies(config.policies, suite));
    for (size_t i = 0; i < conditions.size(); ++i)
      results.push_back(bound_condition(conditions[i], policies, suite.episodes, request.options, registry,
                                        suite.conditions[i].name));
  }
  fs::create_directories(request.out_dir);  // only now: a refused input leaves no folder behind
  const bool p_x = request.options.p_x;
  const std::string metric = p_x ? "p_x" : "‖p‖";
  std::ostringstream starts_csv, md, table;
  starts_csv << "condition,episode,start,initial_m,optimised_m,iterations,chosen,validated_m\n";
  for (const auto& c : results) append_starts(starts_csv, c);
  write_file_atomically((fs::path(request.out_dir) / "bound.csv").string(), starts_csv.str());

  std::vector<std::string> rows, columns;
  std::vector<std::vector<double>> ratio;
  std::vector<std::vector<int>> lost;
  pipeline::RobustnessResult robustness;
  for (const auto& c : results) {
    std::vector<pipeline::PolicySummary> summaries;
    for (const auto& run : c.controllers) summaries.push_back(pipeline::summarize(run));
    summaries.push_back(pipeline::summarize(c.bound));
    const double bound_value = p_x ? summaries.back().p_x.mean : summaries.back().p_norm.mean;
    rows.push_back(c.condition.empty() ? "protocol" : c.condition);
    ratio.emplace_back();
    lost.emplace_back();
    if (columns.empty())
      for (const auto& run : c.controllers) columns.push_back(run.name);
    for (size_t i = 0; i + 1 < summaries.size(); ++i) {
      // A bound of 0 (a false alarm: hovering is exact) has no ratio: NaN, drawn as "—".
      ratio.back().push_back(bound_value > 1e-6 ? (p_x ? summaries[i].p_x.mean : summaries[i].p_norm.mean) / bound_value
                                                : NAN);
      lost.back().push_back(summaries[i].lost);
    }
    table << "\n### " << rows.back() << "\n\n"
          << pipeline::summary_table(summaries, source.shared().aim.target_distance_m) << "\n"
          << "The starts (the objective of each episode, before and after its optimisation):\n\n"
          << starts_table(c) << "\nThe optimiser's value against the chosen actions flown again in a fresh simulator: "
          << "at most " << format_number(optimiser_vs_flight(c), 6) << " m apart; " << format_number(c.seconds, 1)
          << " s.\n";
    if (request.options.aim_limit_deg >= 0)
      table << "\nFlights of the bound beyond the aim limit (by more than 0.01°): " << c.aim_misses << " of "
            << c.bound.episodes.size() << ".\n";
    for (const auto& line : c.beaten) table << "\n- **beaten**: " << line;
    if (!c.beaten.empty()) table << "\n";
    if (results.size() == 1) {
      std::vector<PolicyEvaluation> runs = c.controllers;
      runs.push_back(c.bound);
      std::ostringstream metrics, episodes;
      pipeline::write_metrics_csv(metrics, summaries);
      pipeline::write_episodes_csv(episodes, runs);
      write_file_atomically((fs::path(request.out_dir) / "metrics.csv").string(), metrics.str());
      write_file_atomically((fs::path(request.out_dir) / "episodes.csv").string(), episodes.str());
    } else {
      robustness.policies = columns;
      robustness.policies.push_back("bound");
      robustness.conditions.push_back(c.condition);
      robustness.max_error_m = source.shared().reward.max_error_m;
      for (size_t i = 0; i < summaries.size(); ++i)
        robustness.cells.push_back({robustness.policies[i], c.condition, summaries[i]});
    }
  }
  if (results.size() > 1) pipeline::write_robustness(request.out_dir, robustness, suite, request.command, true);
  write_ratio_plot(request.out_dir, metric, rows, columns, ratio, lost);
  const bool warned = !results.front().landings.empty();
  md << (warned ? "# The warned bound: the best flight found knowing the warning, not where in its jitter the shot lands\n\n`"
                : "# The bound: the best flight found with perfect knowledge\n\n`")
     << request.command << "`\n\n"
     << "Objective: " << metric << (request.options.aim_limit_deg >= 0
                                        ? ", aim error at the shot ≤ " + format_number(request.options.aim_limit_deg, 1) + "°"
                                        : std::string())
     << ". A local optimiser's result: the best achievable value found, not a proof that nothing does better "
        "(docs/bound.md). bound.csv has every episode's starts; bound_ratio.png each controller's "
     << metric << " over the bound's.\n";
  if (warned) {
    md << "\nThe flights act from the warning on and may know the episode's airframe, wind and shot force, but not "
          "where in the warning's jitter the shot lands: each episode is flown with the shot at ";
    for (size_t k = 0; k < results.front().landings.size(); ++k)
      md << (k ? ", " : "") << format_number(results.front().landings[k], 3);
    md << " s from the expected time, one set of actions until it lands and each landing's own after; the bound's "
          "value is the mean over those landings (its rows in episodes.csv: every landing's flights, landing after "
          "landing). The controllers fly the protocol's own draw of the jitter.\n";
  }
  md << table.str();
  write_file_atomically((fs::path(request.out_dir) / "bound.md").string(), md.str());
  std::vector<PluginGroup> groups;  // the plugin files each controller flew with
  for (const auto& run : results.front().controllers) groups.push_back({run.name, run.plugins});
  write_provenance(request.out_dir, groups);
  return table.str();
}

}  // namespace recoil::bound
