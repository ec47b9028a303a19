// What `recoil tune` shows and writes: the plan and one line per candidate,
// the search's log, the constraints' report and the tuned policy file.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/resolved_scenario.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/tuning.hpp"

namespace recoil {

namespace fs = std::filesystem;

std::string tune_number_text(double v) { return number_text(v, NumberFormat::significant(6)); }

std::string tune_policy_spec(const TuneOptions& o, const std::vector<double>& values) {
  std::string spec = "plugin:" + o.plugin;
  for (const auto& fixed : o.fixed) spec += "," + fixed.given;
  for (size_t i = 0; i < values.size(); ++i) spec += "," + o.parameters[i].key + "=" + tune_number_text(values[i]);
  return spec;
}

std::string tune_plan(const TuneOptions& o) {
  std::string plan = o.plugin + " on " + o.scenario_file + ", " + std::to_string(o.episodes) + " episodes, objective " +
                     o.objective;
  if (std::isfinite(o.max_aim_error_deg))
    plan += ", " + o.aim_constraint + " ≤ " + tune_number_text(o.max_aim_error_deg) + " deg at the shot in every episode";
  for (const TuneConstraint& c : o.constraints) plan += ", " + c.metric + " ≤ " + tune_number_text(c.max);
  plan += ", at most " + std::to_string(o.max_evaluations) + " evaluations";
  if (!o.grid.empty() || o.restarts > 0)
    plan += "\na grid of " + std::to_string(tune_grid_size(o)) + " candidates first, then Nelder–Mead and up to " +
            std::to_string(o.restarts) + " restarts";
  return plan;
}

std::string tune_evaluation_line(const TuneOptions& o, const TuneEvaluation& e) {
  char text[320];
  if (!e.refused.empty()) {
    std::snprintf(text, sizeof text, "%3d  refused: ", e.index);
    return text + e.refused;
  }
  std::snprintf(text, sizeof text,
                "%3d  %-9s objective %.4f  p_x %.4f  ‖p‖ %.4f  aim error max %.2f, |elevation| max %.2f deg  lost %d  ",
                e.index, e.phase.c_str(), e.objective, e.p_x, e.p_norm, e.max_aim_error_deg, e.max_abs_elevation_deg,
                e.lost);
  std::string line = text;
  if (!o.constraints.empty()) {
    std::snprintf(text, sizeof text, "p_z %.4f  %s  ", e.p_z,
                  e.violation > 0 ? ("breaks the constraints by " + tune_number_text(e.violation)).c_str() : "feasible");
    line += text;
  }
  return line + tune_policy_spec(o, e.values);
}

std::vector<std::string> tune_constraint_report(const TuneOptions& o, const TuneEvaluation& e) {
  std::vector<std::string> report;
  for (const TuneConstraint& c : o.constraints) {
    const double value = tune_metric(e, c.metric);
    report.push_back(c.metric + " ≤ " + tune_number_text(c.max) + ": " + tune_number_text(value) +
                     (value <= c.max ? " (kept)" : " (broken)"));
  }
  return report;
}

std::string tune_log_header(const TuneOptions& o) {
  std::string header = "evaluation";
  for (const auto& p : o.parameters) header += "," + p.key;
  return header + ",objective,p_x_m,p_norm_m,mean_aim_error_deg,max_aim_error_deg,max_abs_elevation_deg,"
                  "mean_pitch_at_shot_deg,lost,p_y_m,p_z_m,violation,refused,phase\n";
}

std::string tune_log_row(const TuneEvaluation& e) {
  std::string row = std::to_string(e.index);
  for (double v : e.values) {
    row += ',';
    append_number(row, v);
  }
  for (double v : {e.objective, e.p_x, e.p_norm, e.mean_aim_error_deg, e.max_aim_error_deg, e.max_abs_elevation_deg,
                   e.mean_pitch_at_shot_deg}) {
    row += ',';
    append_number(row, v);
  }
  row += ',';
  row += std::to_string(e.lost);
  for (double v : {e.p_y, e.p_z, e.violation}) {
    row += ',';
    append_number(row, v);
  }
  row += ',';
  if (!e.refused.empty()) {
    row += '"';
    row += e.refused;
    row += '"';
  }
  row += ',';
  row += e.phase;
  return row + '\n';
}

namespace {
// A TOML value as it flew: an integer when whole (tune_value), else 6 significant digits.
std::string toml_number(double v) {
  return tune_value_is_integer(v) ? std::to_string(static_cast<int64_t>(v)) : tune_number_text(v);
}

std::string toml_value(const pipeline::Setting::Value& value) {
  if (const double* v = std::get_if<double>(&value)) {
    std::string text;
    append_number(text, *v);  // shortest round trip, with a point or exponent to stay a float
    if (text.find_first_of(".eni") == std::string::npos) text += ".0";
    return text;
  }
  if (const std::string* v = std::get_if<std::string>(&value)) {
    std::string text = "\"";
    for (char c : *v) text += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
    return text + "\"";
  }
  std::ostringstream line;
  std::visit([&](const auto& v) { line << toml::toml_formatter(toml::table{{"v", v}}); }, value);
  const std::string text = line.str();  // "v = <value>"
  return text.substr(text.find('=') + 2);
}
}  // namespace

std::string tuned_policy_toml(const TuneOptions& o, const TuneEvaluation& best, const std::string& log_file) {
  char metrics[320];
  std::snprintf(metrics, sizeof metrics,
                "p_x %.4f m, p_z %.4f m, ‖p‖ %.4f m, aim error max %.2f deg, |elevation| max %.2f deg, lost %d",
                best.p_x, best.p_z, best.p_norm, best.max_aim_error_deg, best.max_abs_elevation_deg, best.lost);
  std::string text = "# " + o.plugin + " tuned by `recoil tune` on " + o.scenario_file + " (" +
                     std::to_string(o.episodes) + " episodes a candidate): candidate " + std::to_string(best.index) +
                     " (" + best.phase + "), objective " + o.objective + " " + tune_number_text(best.objective) +
                     "\n# it flew " + metrics + "\n";
  for (const TuneConstraint& c : o.constraints)
    text += "# constraint " + c.metric + " <= " + tune_number_text(c.max) + ": " +
            tune_number_text(tune_metric(best, c.metric)) + "\n";
  text += "# the search's log: " + log_file + "; its command:\n#   " + command_line() + "\n";
  text += "# Fly it: recoil eval " + o.scenario_file + " --policy NAME=<this file>\n";
  text += "[policy]\nplugin = " + toml_value(pipeline::Setting::Value(o.plugin)) + "\n[policy.config]\n";
  for (const auto& fixed : o.fixed) text += fixed.key.substr(fixed.key.rfind('.') + 1) + " = " + toml_value(fixed.value) + "\n";
  for (size_t i = 0; i < best.values.size(); ++i)
    text += o.parameters[i].key + " = " + toml_number(best.values[i]) + "\n";
  return text;
}

std::string TuneFiles::policy_file() const {
  if (!policy.empty()) return policy;
  const fs::path folder = fs::path(log).parent_path();
  return (folder / "policy.toml").string();
}

TuneResult tune_with_log(const TuneOptions& o, const TuneFiles& files,
                         const std::function<void(const TuneEvaluation&)>& on_evaluation) {
  check_tune_options(o);
  if (files.log.empty()) throw std::invalid_argument("--log: a file for the search's log is required");
  const fs::path folder = fs::path(files.log).parent_path();
  for (const fs::path& parent : {folder, fs::path(files.policy_file()).parent_path()})
    if (!parent.empty()) {
      std::error_code ec;
      fs::create_directories(parent, ec);
      if (ec) throw std::runtime_error(parent.string() + ": cannot make the folder: " + ec.message());
    }
  OutputFile log(files.log);
  OutputFile policy(files.policy_file());
  log.stream() << tune_log_header(o);
  const TuneResult result = tune(o, [&](const TuneEvaluation& e) {
    log.stream() << tune_log_row(e);
    if (on_evaluation) on_evaluation(e);
  });
  log.commit();
  write_provenance(folder.empty() ? "." : folder.string(), {{"", result.evaluations.front().plugins}});
  // The scenario the search flew (its world and protocol), every value resolved.
  OutputFile scenario(((folder.empty() ? fs::path(".") : folder) / "tune_scenario.toml").string());
  scenario.stream() << "# The scenario `recoil tune` flew (before each candidate's policy settings), resolved.\n"
                    << toml::toml_formatter(resolved_with_plugin_configs(load_scenario(o.scenario_file, o.overrides)),
                                           toml::toml_formatter::default_flags | toml::format_flags::relaxed_float_precision)
                    << "\n";
  scenario.commit();
  if (result.feasible()) {
    policy.stream() << tuned_policy_toml(o, result.best, files.log);
    policy.commit();
  }
  return result;
}

}  // namespace recoil
