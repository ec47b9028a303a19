#include "recoil/core/evaluation.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <toml++/toml.h>

#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/rollout.hpp"

namespace recoil {

EpisodeMetrics episode_metrics(const EpisodeTrace& trace, double band_m) {
  EpisodeMetrics m;
  const size_t n = trace.position_m.size();
  m.steps = static_cast<uint32_t>(n);
  m.crashed = trace.crashed;
  m.diverged = trace.diverged;
  if (n == 0) return m;
  double sum_sq[3] = {0, 0, 0};
  for (const auto& e : trace.position_m)
    for (int j = 0; j < 3; ++j) sum_sq[j] += e[j] * e[j];
  m.p_x = std::sqrt(sum_sq[0] / n);
  m.p_y = std::sqrt(sum_sq[1] / n);
  m.p_z = std::sqrt(sum_sq[2] / n);
  m.p_norm = std::sqrt(m.p_x * m.p_x + m.p_y * m.p_y + m.p_z * m.p_z);
  for (const auto& u : trace.action) m.effort += std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);

  // Steps from the one whose interval contains the shot on.
  const size_t shot_step = std::isfinite(trace.shot_time_s)
                               ? std::min(n, static_cast<size_t>(std::floor(trace.shot_time_s / trace.dt_s + 1e-9)))
                               : n;
  size_t last_outside = shot_step;  // none yet
  bool any_outside = false;
  for (size_t k = shot_step; k < n; ++k) {
    const auto& e = trace.position_m[k];
    const double distance = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    m.peak_m = std::max(m.peak_m, distance);
    if (distance > band_m) {
      last_outside = k;
      any_outside = true;
    }
  }
  if (trace.crashed) {
    m.recovery_s = std::numeric_limits<double>::infinity();  // lost, before or after the shot: never recovered
  } else if (shot_step >= n) {
    m.recovery_s = 0;  // no shot landed in this episode
  } else if (!any_outside) {
    m.recovery_s = 0;
  } else if (last_outside + 1 >= n) {
    m.recovery_s = std::numeric_limits<double>::infinity();
  } else {
    m.recovery_s = (last_outside + 1) * trace.dt_s - trace.shot_time_s;
  }
  if (shot_step < n && shot_step < trace.pitch_rad.size())
    m.pitch_at_shot_deg = trace.pitch_rad[shot_step] * 180.0 / M_PI;
  return m;
}

Spread spread(const std::vector<double>& values) {
  Spread s;
  if (values.empty()) return s;
  for (double v : values) s.mean += v / values.size();
  if (values.size() > 1) {
    double sq = 0;
    for (double v : values) sq += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(sq / (values.size() - 1));
  }
  return s;
}

Spread finite_spread(const std::vector<double>& values) {
  std::vector<double> finite;
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  return finite.empty() ? Spread{std::numeric_limits<double>::infinity(), 0.0} : spread(finite);
}

PolicySpec parse_policy_spec(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--policy " + text + ": expected NAME=path/policy.pt, NAME=plugin:<name> or NAME=path.so");
  PolicySpec spec;
  spec.name = text.substr(0, eq);
  const std::string what = text.substr(eq + 1);
  auto quoted = [](const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  };
  if (what.rfind("plugin:", 0) == 0) {
    // plugin:<name>[,key=value...]: the keys go to the plugin's config table.
    std::stringstream parts(what.substr(7));
    std::string part;
    std::getline(parts, part, ',');
    spec.overrides = {"policy.plugin=" + quoted(part)};
    while (std::getline(parts, part, ',')) spec.overrides.push_back("policy.config." + part);
  } else if (what.ends_with(".so")) {
    spec.overrides = {"policy.plugin=" + quoted(std::filesystem::absolute(what).string())};
  } else if (what.ends_with(".toml")) {
    // A policy plugin and its settings in a file of their own: [policy] plugin = ..., [policy.config] keys.
    toml::table file;
    try {
      file = toml::parse_file(what);
    } catch (const toml::parse_error& e) {
      throw std::invalid_argument("--policy " + text + ": " + what + ":" +
                                  std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
    }
    for (const auto& [key, node] : file)
      if (key.str() != "policy")
        throw std::invalid_argument("--policy " + text + ": " + what + ": only a [policy] table may be given, not '" +
                                    std::string(key.str()) + "'");
    const toml::table* policy = file["policy"].as_table();
    const auto plugin = policy ? (*policy)["plugin"].value<std::string>() : std::nullopt;
    if (!plugin) throw std::invalid_argument("--policy " + text + ": " + what + ": [policy] plugin = \"<name>\" is required");
    spec.overrides = {"policy.plugin=" + quoted(*plugin)};
    for (const auto& [key, node] : *policy) {
      if (key.str() == "plugin") continue;
      const toml::table* config = node.as_table();
      if (key.str() != "config" || !config)
        throw std::invalid_argument("--policy " + text + ": " + what + ": [policy] holds only plugin and [policy.config]");
      for (const auto& [name, value] : *config) {
        std::ostringstream v;
        v << toml::toml_formatter(toml::table{{"v", value}});  // "v = <value>"
        const std::string line = v.str();
        spec.overrides.push_back("policy.config." + std::string(name.str()) + "=" + line.substr(line.find('=') + 2));
      }
    }
  } else {
    if (!std::filesystem::exists(what)) throw std::invalid_argument("--policy " + text + ": no file " + what);
    spec.policy_file = std::filesystem::absolute(what).string();
    spec.overrides = {"policy.plugin=\"mlp\"", "policy.config.file=" + quoted(spec.policy_file)};
  }
  return spec;
}

void add_policy_override(PolicySpec& spec, const std::string& key_value) {
  const auto eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument(spec.name + ": policy override '" + key_value + "': expected dotted.key=value");
  const std::string key = key_value.substr(0, eq);
  // What the policy flies with may differ; what decides the episodes and the
  // airframe may not, or the policies would not meet the same episodes.
  for (const char* shared : {"scenario.", "initial.", "shot.", "disturbance.", "timing.", "reward.", "airframe."})
    if (key.rfind(shared, 0) == 0)
      throw std::invalid_argument(spec.name + ": policy override '" + key_value + "': " + shared +
                                  "* decides the shared episodes; set it for every policy (--set) instead");
  spec.overrides.push_back(key_value);
  spec.own_overrides.push_back(key_value);
}

TrainLogSpec parse_train_log_spec(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--train-log " + text + ": expected NAME=train_log.csv");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

namespace {

// A train_log.csv as `recoil train` writes it: the samples and mean_return
// columns and at least one row whose cells there are numbers ("nan" allowed:
// epochs without a finished episode).
void check_train_log(const TrainLogSpec& log) {
  const std::string where = "--train-log " + log.name + "=" + log.path + ": ";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(log.path, ec))
    throw std::invalid_argument(where + (std::filesystem::exists(log.path, ec) ? "not a regular file" : "no such file"));
  std::ifstream in(log.path);
  std::string header;
  if (!in || !std::getline(in, header)) throw std::invalid_argument(where + "cannot read it, or it is empty");
  std::vector<std::string> columns;
  for (std::stringstream h(header); std::getline(h, header, ',');) columns.push_back(header);
  const auto column = [&](const char* name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end()) throw std::invalid_argument(where + "not a train_log.csv (no column '" + name + "')");
    return static_cast<size_t>(it - columns.begin());
  };
  const size_t samples = column("samples"), mean_return = column("mean_return");
  size_t rows = 0, line_number = 1;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    for (std::stringstream l(line); std::getline(l, line, ',');) cells.push_back(line);
    for (size_t c : {samples, mean_return}) {
      double value = 0;
      const std::string cell = c < cells.size() ? cells[c] : "";
      const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (cell.empty() || error != std::errc() || end != cell.data() + cell.size())
        throw std::invalid_argument(where + "line " + std::to_string(line_number) + ": " + columns[c] + " '" + cell +
                                    "' is not a number");
    }
    ++rows;
  }
  if (rows == 0) throw std::invalid_argument(where + "no epochs in it");
}

}  // namespace

void check_eval_inputs(const std::vector<PolicySpec>& policies, const std::vector<TrainLogSpec>& train_logs) {
  for (size_t i = 0; i < policies.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (policies[i].name == policies[j].name)
        throw std::invalid_argument("--policy " + policies[i].name + ": two policies of that name; names label the tables");
  for (const TrainLogSpec& log : train_logs) {
    if (std::none_of(policies.begin(), policies.end(), [&](const PolicySpec& p) { return p.name == log.name; })) {
      std::string names;
      for (const auto& p : policies) names += (names.empty() ? "" : ", ") + p.name;
      throw std::invalid_argument("--train-log " + log.name + "=" + log.path + ": no --policy named '" + log.name +
                                  "' (policies: " + names + ")");
    }
    check_train_log(log);
  }
}

std::vector<std::string> diverged_episodes(const std::vector<PolicyEvaluation>& runs) {
  std::vector<std::string> lines;
  for (const auto& run : runs)
    for (size_t e = 0; e < run.traces.size(); ++e) {
      const EpisodeTrace& t = run.traces[e];
      if (!t.diverged) continue;
      char time[32];
      std::snprintf(time, sizeof time, "%.2f", t.end_time_s);
      lines.push_back("policy '" + run.name + "': episode " + std::to_string(e) + " diverged at t = " + time + " s (" +
                      t.end_detail + ")");
    }
  return lines;
}

PolicyEvaluation evaluate_policy(const std::string& scenario_file, const std::vector<std::string>& overrides,
                                 const PolicySpec& policy, uint32_t episodes, PluginRegistry* shared_registry,
                                 uint32_t keep_rows) {
  std::vector<std::string> all = overrides;
  all.insert(all.end(), policy.overrides.begin(), policy.overrides.end());
  all.push_back("scenario.envs=" + std::to_string(episodes));
  all.push_back("scenario.episodes=1");
  const Scenario scenario = load_scenario(scenario_file, all);
  PluginRegistry local_registry(scenario.plugin_search_path);
  PluginRegistry& registry = shared_registry ? *shared_registry : local_registry;
  VecEnv env(scenario, registry, true);

  PolicyEvaluation result;
  result.name = policy.name;
  result.own_overrides = policy.own_overrides;
  result.trigger_plugin = scenario.trigger.name_or_path;
  result.plugins = plugins_in_use(env);
  {
    std::ostringstream resolved;
    resolved << "# Resolved by `recoil eval` for policy '" << policy.name << "': every value, defaults included.\n"
             << toml::toml_formatter(resolved_scenario(env), toml::toml_formatter::default_flags |
                                                             toml::format_flags::relaxed_float_precision)
             << "\n";
    result.resolved_scenario_toml = resolved.str();
  }
  if (PluginInstance* trigger = env.plugin(RECOIL_KIND_TRIGGER)) {
    std::ostringstream config;
    config << toml::toml_formatter(trigger->config().resolved);
    result.trigger_config_toml = config.str();
  }
  result.traces.resize(episodes);
  keep_rows = std::min(keep_rows, episodes);
  result.rows.resize(keep_rows);
  std::vector<TimeseriesRow> typed;
  for (uint32_t e = 0; e < episodes; ++e) result.traces[e].dt_s = scenario.timing.policy_dt_s;
  TimeseriesRecorder recorder(env);
  std::string rows;
  env.reset_all();
  const EnvBuffers& b = env.buffers();
  for (uint32_t e = 0; e < episodes; ++e) {
    result.traces[e].fire_time_s = b.fire_time_s[e];
    result.traces[e].shot_time_s = b.shot_time_s[e];
  }
  std::vector<uint8_t> done(episodes, 0);
  uint32_t remaining = episodes;
  while (remaining > 0) {
    env.act();
    recorder.before_step(env, 1);
    for (uint32_t e = 0; e < episodes; ++e) {
      if (done[e]) continue;
      EpisodeTrace& t = result.traces[e];
      t.position_m.push_back({b.position_m[3 * e], b.position_m[3 * e + 1], b.position_m[3 * e + 2]});
      const float* a = &b.action[3 * e];
      t.action.push_back({std::clamp(a[0], -1.f, 1.f) * 1.0, std::clamp(a[1], -1.f, 1.f) * 1.0,
                          std::clamp(a[2], -1.f, 1.f) * 1.0});
      const double* q = &b.attitude_wxyz[4 * e];
      // Pitch of a ZYX (yaw-pitch-roll) decomposition: asin(−R₂₀).
      const double r20 = 2.0 * (q[1] * q[3] - q[0] * q[2]);
      t.pitch_rad.push_back(std::asin(std::clamp(-r20, -1.0, 1.0)));
      t.trigger.push_back(b.trigger[e]);
    }
    env.step();
    std::string step_rows;
    typed.clear();
    recorder.after_step(env, step_rows, keep_rows ? &typed : nullptr);
    for (const TimeseriesRow& row : typed)
      if (row.env < keep_rows) result.rows[row.env].push_back(row);  // one environment per episode
    // Prefix every row with the policy name.
    size_t start = 0;
    while (start < step_rows.size()) {
      const size_t end = step_rows.find('\n', start);
      rows += policy.name;
      rows += ',';
      rows.append(step_rows, start, end - start + 1);
      start = end + 1;
    }
    for (uint32_t e = 0; e < episodes; ++e)
      if (!done[e]) result.traces[e].impulse_body_x_n_s += b.step_force_body_n[3 * e] * scenario.timing.policy_dt_s;
    for (const EpisodeSummary& ended : env.ended_episodes()) {
      if (ended.episode != 0 || done[ended.env]) continue;
      done[ended.env] = 1;
      --remaining;
      EpisodeTrace& trace = result.traces[ended.env];
      trace.crashed = ended.end == EpisodeEnd::crashed || ended.end == EpisodeEnd::diverged;
      trace.diverged = ended.end == EpisodeEnd::diverged;
      trace.end_time_s = ended.time_s;
      trace.end_detail = ended.detail;
    }
  }
  for (const EpisodeTrace& t : result.traces) result.episodes.push_back(episode_metrics(t));
  result.timeseries_csv = std::move(rows);
  return result;
}

}  // namespace recoil
