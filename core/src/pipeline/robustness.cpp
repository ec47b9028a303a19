#include "recoil/pipeline/robustness.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "recoil/core/number_text.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/resolved_scenario.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/atomic_write.hpp"
#include "recoil/core/table_reader.hpp"
#include "recoil/pipeline/figures.hpp"

namespace recoil::pipeline {

namespace fs = std::filesystem;

namespace {

void read_suite_policy(const toml::table* entry, const std::string& where, const std::string& file,
                       Diagnostics& diagnostics, RobustnessSuite& suite) {
  toml::table resolved;
  TableReader reader(entry, where, file, diagnostics, resolved);
  const std::string name = reader.text("name", "");
  std::string path = reader.text("file", "");
  reader.finish();
  if (name.empty() || path.empty()) {
    diagnostics.error(reader.location("name") + ": every [[suite.policy]] needs a name and a file");
    return;
  }
  if (path.rfind("plugin:", 0) != 0) path = resolve_near(folder_of_file(file), path);
  try {
    suite.policies.push_back(parse_policy_choice(name + "=" + path));
    suite.policy_locations.push_back(reader.location("name"));
  } catch (const std::invalid_argument& e) {
    diagnostics.error(reader.location("file") + ": " + e.what());
  }
}

// A condition's problem at the condition: the scenario reader names "--set".
std::vector<std::string> at_condition(const RobustnessCondition& condition, const std::vector<std::string>& messages) {
  std::vector<std::string> out;
  for (std::string m : messages) {
    if (m.rfind("--set", 0) == 0) m = m.substr(m.find_first_not_of(": ", 5));
    out.push_back(condition.location + ": condition '" + condition.name + "': " + m);
  }
  return out;
}

// A CSV field: quoted (quotes doubled) when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_number(double value) { return number_text(value, NumberFormat::significant(17)); }

}  // namespace

RobustnessSuite parse_robustness_suite(const std::string& text, const std::string& file) {
  const toml::table document = parse_toml_document(text, file);
  Diagnostics diagnostics;
  toml::table resolved;
  RobustnessSuite suite;
  suite.file = file;
  TableReader root(&document, "", file, diagnostics, resolved);
  {
    TableReader r = root.child("suite");
    suite.name = r.text("name", suite.name);
    suite.episodes = static_cast<uint32_t>(r.integer("episodes", suite.episodes, Range::between(1, 100000)));
    suite.seed = static_cast<uint64_t>(r.integer("seed", static_cast<int64_t>(suite.seed), Range::non_negative()));
    r.accept("policy");
    r.finish();
  }
  root.accept("condition");
  root.finish();
  const toml::table* section = document["suite"].as_table();
  if (const toml::node* policies = section ? section->get("policy") : nullptr) {
    const toml::array* entries = policies->as_array();
    if (!entries || !entries->is_array_of_tables())
      diagnostics.error(node_location(file, *policies) + ": suite.policy: expected [[suite.policy]] tables");
    for (size_t i = 0; entries && entries->is_array_of_tables() && i < entries->size(); ++i)
      read_suite_policy((*entries)[i].as_table(), "suite.policy[" + std::to_string(i) + "]", file, diagnostics, suite);
  }
  const toml::node* conditions = document.get("condition");
  const toml::array* entries = conditions ? conditions->as_array() : nullptr;
  if (conditions && (!entries || !entries->is_array_of_tables()))
    diagnostics.error(node_location(file, *conditions) + ": condition: expected [[condition]] tables");
  else if (!entries || entries->empty())
    diagnostics.error(file + ": names no [[condition]]");
  for (size_t i = 0; entries && entries->is_array_of_tables() && i < entries->size(); ++i) {
    toml::table condition_resolved;
    const toml::table* entry = (*entries)[i].as_table();
    TableReader r(entry, "condition[" + std::to_string(i) + "]", file, diagnostics, condition_resolved);
    RobustnessCondition condition;
    condition.location = node_location(file, *entry);
    condition.name = r.text("name", "");
    condition.settings = r.text_list("set");
    for (const char* key : {"force_scale", "duration_scale", "mass_scale"}) {
      const double scale = r.number(key, 1.0, {0.0, 10.0, true});
      (std::string(key) == "force_scale" ? condition.force_scale
       : std::string(key) == "duration_scale" ? condition.duration_scale
                                              : condition.mass_scale) = scale;
    }
    r.finish();
    // Each setting parsed once, here; its messages name the condition's line.
    // Labelled "--set" as the values of --set are: at_condition puts the condition's line in its place.
    for (const auto& setting : condition.settings) try {
        condition.patches.push_back(parse_scenario_patch(setting, "--set"));
      } catch (const ScenarioError& e) {
        for (const auto& m : at_condition(condition, e.messages())) diagnostics.error(m);
      }
    if (condition.name.empty()) diagnostics.error(condition.location + ": every [[condition]] needs a name");
    for (const auto& other : suite.conditions)
      if (other.name == condition.name) {
        diagnostics.error(condition.location + ": a second condition named '" + condition.name + "' (the first at " +
                          other.location + ")");
        break;
      }
    suite.conditions.push_back(std::move(condition));
  }
  diagnostics.throw_if_any();
  return suite;
}

RobustnessSuite load_robustness_suite(const std::string& file) {
  std::string text;
  try {
    text = read_input_file(file, "robustness suite");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({e.what()});
  }
  return parse_robustness_suite(text, file);
}

std::vector<ScenarioPatch> condition_scale_patches(const Scenario& world, const RobustnessCondition& condition) {
  std::vector<ScenarioPatch> patches;
  const std::string origin = "--set";  // as the condition's settings: at_condition names the condition
  const bool listed = world.document["disturbance"].is_array();
  auto scale_config = [&](double scale, const char* what, auto matches) {
    if (scale == 1) return;
    size_t scaled = 0;
    for (size_t i = 0; i < world.disturbances.size(); ++i) {
      const std::string slot = listed ? "disturbance." + std::to_string(i) : "disturbance";
      for (const auto& [key, value] : world.disturbances[i].config) {
        const std::string name(key.str());
        if (!matches(name) || !value.is_number()) continue;
        patches.push_back(scenario_patch(slot + ".config." + name, toml::value<double>(value.value_or(0.0) * scale), origin));
        ++scaled;
      }
    }
    if (scaled == 0)
      throw ScenarioError({std::string(what) + ": the world's cannon states no such value (" + world.disturbance_names() +
                           "'s config); state it in the world file, the plugin's default is not scaled"});
  };
  scale_config(condition.force_scale, "force_scale (keys ending in _n)",
               [](const std::string& k) { return k.ends_with("_n"); });
  scale_config(condition.duration_scale, "duration_scale (keys duration…_s)",
               [](const std::string& k) { return k.starts_with("duration") && k.ends_with("_s"); });
  if (condition.mass_scale != 1) {
    toml::array range{world.variation.mass_scale.min * condition.mass_scale,
                      world.variation.mass_scale.max * condition.mass_scale};
    patches.push_back(scenario_patch("variation.mass_scale", range, origin));
  }
  return patches;
}

ScenarioSource condition_source(const ScenarioSource& base, const RobustnessSuite& suite,
                                const RobustnessCondition& condition) {
  try {
    // Typed all the way: the base's own patches, the suite's seed, the scales
    // of the base's world, then the condition's settings.
    std::vector<ScenarioPatch> patches = base.given_patches();
    patches.push_back(scenario_patch("scenario.seed", toml::value<int64_t>(static_cast<int64_t>(suite.seed)), suite.file));
    for (auto& p : condition_scale_patches(base.shared(), condition)) patches.push_back(std::move(p));
    patches.insert(patches.end(), condition.patches.begin(), condition.patches.end());
    return base.with_patches(base.overrides(), std::move(patches));
  } catch (const ScenarioError& e) {
    throw ScenarioError(at_condition(condition, e.messages()));
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(at_condition(condition, {e.what()}));
  }
}

void check_robustness_suite_keys(const RobustnessSuite& suite) {
  std::vector<std::string> problems;
  for (const auto& condition : suite.conditions) {
    try {
      parse_scenario_with_patches("", "(the built-in defaults)", condition.patches);
    } catch (const ScenarioError& e) {
      const auto messages = at_condition(condition, e.messages());
      problems.insert(problems.end(), messages.begin(), messages.end());
    }
  }
  if (!problems.empty()) throw ScenarioError(problems);
}

void check_robustness_suite(const ScenarioSource& base, const RobustnessSuite& suite) {
  std::vector<std::string> problems;
  for (const auto& condition : suite.conditions) {
    try {
      condition_source(base, suite, condition);
    } catch (const ScenarioError& e) {
      problems.insert(problems.end(), e.messages().begin(), e.messages().end());
    }
  }
  if (!problems.empty()) throw ScenarioError(problems);
}

namespace {

std::vector<std::string> givens(const std::vector<Setting>& settings) {
  std::vector<std::string> out;
  for (const Setting& s : settings) out.push_back(s.given);
  return out;
}

bool same_policy(const PolicyChoice& a, const PolicyChoice& b) {
  return a.name == b.name && a.source == b.source && a.path == b.path &&
         givens(a.plugin_config) == givens(b.plugin_config) && givens(a.settings) == givens(b.settings);
}

}  // namespace

// The classical references of scenarios/paper.toml's [eval] are also the
// robustness suite's own: flown once.
std::vector<PolicyChoice> robustness_policies(const std::vector<PolicyChoice>& evaluated, const RobustnessSuite& suite) {
  std::vector<PolicyChoice> all = evaluated;
  for (const PolicyChoice& own : suite.policies)
    if (std::none_of(evaluated.begin(), evaluated.end(), [&](const PolicyChoice& p) { return same_policy(p, own); }))
      all.push_back(own);
  return all;
}

std::vector<std::string> robustness_policy_notes(const std::vector<PolicyChoice>& evaluated, const RobustnessSuite& suite) {
  std::vector<std::string> notes;
  for (size_t i = 0; i < suite.policies.size(); ++i)
    if (std::any_of(evaluated.begin(), evaluated.end(), [&](const PolicyChoice& p) { return same_policy(p, suite.policies[i]); }))
      notes.push_back((i < suite.policy_locations.size() ? suite.policy_locations[i] + ": " : suite.file + ": ") + "'" +
                      suite.policies[i].name +
                      "' is flown once: the evaluation flies the same policy (same name, file and settings)");
  return notes;
}

RobustnessResult run_robustness(const ScenarioSource& base, const std::vector<PolicyChoice>& policies,
                                const RobustnessSuite& suite, const std::function<void(const std::string&)>& progress,
                                PluginRegistry* registry) {
  const std::vector<PolicyChoice> all = robustness_policies(policies, suite);
  EvalConfig names{suite.episodes, all, ""};
  check_eval_config(names);  // unique names, before the work
  check_robustness_suite(base, suite);
  RobustnessResult result;
  for (const auto& p : all) result.policies.push_back(p.name);
  PluginRegistry own_registry(base.shared().plugin_search_path);
  PluginRegistry& plugins = registry ? *registry : own_registry;
  for (size_t c = 0; c < suite.conditions.size(); ++c) {
    const RobustnessCondition& condition = suite.conditions[c];
    const ScenarioSource source = condition_source(base, suite, condition);
    result.conditions.push_back(condition.name);
    result.max_error_m = source.shared().reward.max_error_m;
    result.condition_scenarios.push_back(resolved_with_plugin_configs(source.shared()));
    std::string line = "  [" + std::to_string(c + 1) + "/" + std::to_string(suite.conditions.size()) + "] " +
                       condition.name + ":";
    for (const auto& policy : all) {
      const PolicyEvaluation run =
          evaluate_policy(source.for_policy(policy, suite.episodes), policy.name, {}, &plugins, 0);
      RobustnessCell cell{policy.name, condition.name, summarize(run)};
      line += " " + policy.name + " " + format_number(cell.summary.p_norm.mean) +
              (cell.summary.lost ? " (" + std::to_string(cell.summary.lost) + " lost)" : "");
      result.cells.push_back(std::move(cell));
    }
    if (progress) progress(line);
  }
  return result;
}

std::string robustness_table(const RobustnessResult& result) {
  std::ostringstream out;
  out << "| condition |";
  for (const auto& p : result.policies) out << " " << p << " |";
  out << "\n|---|";
  for (size_t p = 0; p < result.policies.size(); ++p) out << "---|";
  out << "\n";
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    out << "| " << result.conditions[c] << " |";
    for (size_t p = 0; p < result.policies.size(); ++p) {
      const PolicySummary& s = result.cell(c, p).summary;
      out << " " << format_number(s.p_norm.mean);
      if (s.lost) out << " **lost " << s.lost << "/" << s.episodes << "**";
      out << " |";
    }
    out << "\n";
  }
  return out.str();
}

std::vector<std::string> write_robustness(const std::string& out_dir, const RobustnessResult& result,
                                          const RobustnessSuite& suite, const std::string& command, bool figure) {
  fs::create_directories(out_dir);
  const std::string csv_path = (fs::path(out_dir) / "robustness.csv").string();
  {
    std::ostringstream csv;
    csv << "policy,condition,episodes,p_x_m,p_y_m,p_z_m,p_norm_m,p_norm_std_m,peak_m,recovery_s,pitch_at_shot_deg,"
           "aim_error_deg,lost_episodes,not_settled\n";
    for (const auto& cell : result.cells) {
      const PolicySummary& s = cell.summary;
      csv << csv_field(cell.policy) << "," << csv_field(cell.condition) << "," << s.episodes << "," << csv_number(s.p_x.mean) << ","
          << csv_number(s.p_y.mean) << "," << csv_number(s.p_z.mean) << "," << csv_number(s.p_norm.mean) << ","
          << csv_number(s.p_norm.std) << "," << csv_number(s.peak_m.mean) << "," << csv_number(s.recovery_s.mean)
          << "," << csv_number(s.pitch_at_shot_deg.mean) << "," << csv_number(s.aim_error_deg.mean) << "," << s.lost
          << "," << s.not_settled << "\n";
    }
    write_file_atomically(csv_path, csv.str());
  }
  const std::string md_path = (fs::path(out_dir) / "robustness.md").string();
  {
    std::ostringstream md;
    md << "# Robustness suite: " << suite.name << "\n\n"
       << "`" << command << "`\n\n"
       << "‖p‖ (m), the mean over " << suite.episodes << " episodes per cell (scenario.seed = " << suite.seed
       << ", the same episodes for every policy); **lost k/n**: k episodes left the " << format_number(result.max_error_m, 0)
       << " m sphere. Per-cell p_x, peak, recovery and aim: robustness.csv.\n\n"
       << robustness_table(result) << "\n## The conditions\n\n| condition | settings |\n|---|---|\n";
    for (const auto& condition : suite.conditions) {
      std::string settings;
      for (const auto& [key, scale] : {std::pair<const char*, double>{"force_scale", condition.force_scale},
                                       {"duration_scale", condition.duration_scale}, {"mass_scale", condition.mass_scale}})
        if (scale != 1) settings += (settings.empty() ? "`" : ", `") + std::string(key) + " = " + format_number(scale, 3) + "`";
      for (const auto& s : condition.settings) settings += (settings.empty() ? "`" : ", `") + s + "`";
      md << "| " << condition.name << " | " << (settings.empty() ? "(the scenario as it is)" : settings) << " |\n";
    }
    write_file_atomically(md_path, md.str());
  }
  // The scenario each condition flew, every value resolved: its world and protocol.
  const std::string scenarios_path = (fs::path(out_dir) / "robustness_scenarios.toml").string();
  {
    toml::array conditions;
    for (size_t c = 0; c < result.condition_scenarios.size() && c < result.conditions.size(); ++c)
      conditions.push_back(toml::table{{"name", result.conditions[c]}, {"scenario", result.condition_scenarios[c]}});
    std::ostringstream text;
    text << "# The scenario each condition of the suite '" << suite.name << "' flew, every value resolved.\n"
         << toml::toml_formatter(toml::table{{"condition", std::move(conditions)}},
                                 toml::toml_formatter::default_flags | toml::format_flags::relaxed_float_precision)
         << "\n";
    write_file_atomically(scenarios_path, text.str());
  }
  if (!figure) return {csv_path, md_path, scenarios_path};
  std::vector<std::vector<double>> p_norm(result.conditions.size());
  std::vector<std::vector<int>> lost(result.conditions.size());
  for (size_t c = 0; c < result.conditions.size(); ++c)
    for (size_t p = 0; p < result.policies.size(); ++p) {
      p_norm[c].push_back(result.cell(c, p).summary.p_norm.mean);
      lost[c].push_back(result.cell(c, p).summary.lost);
    }
  const std::string png = write_heatmap_plot(out_dir, "robustness", "‖p‖ (m) by condition and policy; ✗ lost episodes",
                                             result.conditions, result.policies, p_norm, lost);
  return {csv_path, md_path, png, scenarios_path};
}

}  // namespace recoil::pipeline
