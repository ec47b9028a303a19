#include "recoil/core/tuning.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "recoil/core/resolved_scenario.hpp"
#include "recoil/core/evaluation.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil {

NelderMeadResult nelder_mead(const std::function<double(const std::vector<double>&)>& f, const std::vector<double>& x0,
                             const std::vector<double>& step, int max_evaluations, double f_tolerance,
                             double x_tolerance) {
  const size_t n = x0.size();
  if (n == 0 || step.size() != n) throw std::invalid_argument("nelder_mead: x0 and step must have the same, non-zero size");
  int evaluations = 0;
  auto eval = [&](const std::vector<double>& x) {
    ++evaluations;
    return f(x);
  };
  std::vector<std::vector<double>> points(n + 1, x0);
  std::vector<double> values(n + 1);
  values[0] = eval(x0);
  for (size_t i = 0; i < n; ++i) {
    points[i + 1][i] += step[i];
    values[i + 1] = eval(points[i + 1]);
  }
  auto along = [&](const std::vector<double>& centre, const std::vector<double>& from, double t) {
    std::vector<double> x(n);
    for (size_t i = 0; i < n; ++i) x[i] = centre[i] + t * (from[i] - centre[i]);
    return x;
  };
  while (evaluations < max_evaluations) {
    std::vector<size_t> order(n + 1);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return values[a] < values[b]; });
    const size_t best = order[0], worst = order[n], second_worst = order[n - 1];
    double spread_x = 0;
    for (size_t v = 0; v <= n; ++v)
      for (size_t i = 0; i < n; ++i)
        spread_x = std::max(spread_x, std::abs(points[v][i] - points[best][i]) / std::abs(step[i]));
    if (values[worst] - values[best] <= f_tolerance && spread_x <= x_tolerance) break;

    std::vector<double> centroid(n, 0.0);
    for (size_t v = 0; v <= n; ++v)
      if (v != worst)
        for (size_t i = 0; i < n; ++i) centroid[i] += points[v][i] / n;
    const std::vector<double> reflected = along(centroid, points[worst], -1.0);
    const double f_reflected = eval(reflected);
    if (f_reflected < values[best]) {
      if (evaluations >= max_evaluations) {
        points[worst] = reflected;
        values[worst] = f_reflected;
        break;
      }
      const std::vector<double> expanded = along(centroid, points[worst], -2.0);
      const double f_expanded = eval(expanded);
      if (f_expanded < f_reflected) {
        points[worst] = expanded;
        values[worst] = f_expanded;
      } else {
        points[worst] = reflected;
        values[worst] = f_reflected;
      }
    } else if (f_reflected < values[second_worst]) {
      points[worst] = reflected;
      values[worst] = f_reflected;
    } else {
      // Contract: outside if the reflection improved on the worst, else inside.
      const bool outside = f_reflected < values[worst];
      const std::vector<double> contracted = along(centroid, points[worst], outside ? -0.5 : 0.5);
      if (evaluations >= max_evaluations) break;
      const double f_contracted = eval(contracted);
      if (f_contracted < (outside ? f_reflected : values[worst])) {
        points[worst] = contracted;
        values[worst] = f_contracted;
      } else {
        for (size_t v = 0; v <= n && evaluations < max_evaluations; ++v) {
          if (v == best) continue;
          points[v] = along(points[best], points[v], 0.5);
          values[v] = eval(points[v]);
        }
      }
    }
  }
  const size_t best = static_cast<size_t>(std::min_element(values.begin(), values.end()) - values.begin());
  return {points[best], values[best], evaluations};
}

AimAngles aim_angles(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // First column of R: body x in the world frame.
  const double bx = 1 - 2 * (y * y + z * z), by = 2 * (x * y + w * z), bz = 2 * (x * z - w * y);
  const double norm = std::sqrt(bx * bx + by * by + bz * bz);
  AimAngles a;
  a.error_deg = std::acos(std::clamp(bx / norm, -1.0, 1.0)) * 180.0 / M_PI;
  a.elevation_deg = std::asin(std::clamp(bz / norm, -1.0, 1.0)) * 180.0 / M_PI;
  a.azimuth_deg = std::atan2(by, bx) * 180.0 / M_PI;
  return a;
}

TuneParameter parse_tune_parameter(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--param " + text + ": expected key=initial,step,min,max");
  TuneParameter p;
  p.key = text.substr(0, eq);
  std::vector<double> numbers;
  std::stringstream parts(text.substr(eq + 1));
  std::string part;
  while (std::getline(parts, part, ',')) {
    double v = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (ec != std::errc() || end != part.data() + part.size() || !std::isfinite(v))
      throw std::invalid_argument("--param " + text + ": '" + part + "' is not a number");
    numbers.push_back(v);
  }
  if (numbers.size() != 4) throw std::invalid_argument("--param " + text + ": expected key=initial,step,min,max");
  p.initial = numbers[0];
  p.step = numbers[1];
  p.min = numbers[2];
  p.max = numbers[3];
  if (!(p.step != 0)) throw std::invalid_argument("--param " + text + ": step must not be 0");
  if (!(p.min <= p.initial && p.initial <= p.max))
    throw std::invalid_argument("--param " + text + ": initial must lie in [min, max]");
  return p;
}

namespace {
std::string number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}
}  // namespace

TuneGridAxis parse_tune_grid_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--grid " + text + ": expected key=v1,v2,...");
  TuneGridAxis axis;
  axis.key = text.substr(0, eq);
  std::stringstream parts(text.substr(eq + 1));
  std::string part;
  while (std::getline(parts, part, ',')) {
    double v = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (ec != std::errc() || end != part.data() + part.size() || !std::isfinite(v))
      throw std::invalid_argument("--grid " + text + ": '" + part + "' is not a number");
    axis.values.push_back(v);
  }
  return axis;
}

size_t tune_grid_size(const TuneOptions& o) {
  size_t size = 1;
  for (const auto& axis : o.grid) size *= axis.values.size();
  return size;
}

std::string tune_plan(const TuneOptions& o) {
  std::string plan = o.plugin + " on " + o.scenario_file + ", " + std::to_string(o.episodes) + " episodes, objective " +
                     o.objective;
  if (std::isfinite(o.max_aim_error_deg))
    plan += ", " + o.aim_constraint + " ≤ " + number_text(o.max_aim_error_deg) + " deg at the shot in every episode";
  plan += ", at most " + std::to_string(o.max_evaluations) + " evaluations";
  if (!o.grid.empty() || o.restarts > 0)
    plan += "\na grid of " + std::to_string(tune_grid_size(o)) + " candidates first, then Nelder–Mead and up to " +
            std::to_string(o.restarts) + " restarts";
  return plan;
}

std::string tune_evaluation_line(const TuneOptions& o, const TuneEvaluation& e) {
  char text[256];
  if (!e.refused.empty()) {
    std::snprintf(text, sizeof text, "%3d  refused: ", e.index);
    return text + e.refused;
  }
  std::snprintf(text, sizeof text,
                "%3d  %-9s objective %.4f  p_x %.4f  ‖p‖ %.4f  aim error max %.2f, |elevation| max %.2f deg  lost %d  ",
                e.index, e.phase.c_str(), e.objective, e.p_x, e.p_norm, e.max_aim_error_deg, e.max_abs_elevation_deg,
                e.lost);
  return text + tune_policy_spec(o, e.values);
}

void check_tune_options(const TuneOptions& o) {
  if (o.plugin.empty()) throw std::invalid_argument("--plugin: a policy plugin name is required");
  if (o.parameters.empty()) throw std::invalid_argument("--param: at least one parameter to tune is required");
  if (o.objective != "p_x" && o.objective != "p_norm")
    throw std::invalid_argument("--objective " + o.objective + ": expected p_x or p_norm");
  if (o.episodes == 0) throw std::invalid_argument("--episodes must be at least 1");
  if (o.max_evaluations < static_cast<int>(o.parameters.size()) + 1)
    throw std::invalid_argument("--evaluations must be at least the parameter count + 1 (the first simplex)");
  if (!(o.max_aim_error_deg > 0)) throw std::invalid_argument("--max-aim-error-deg must be > 0");
  if (o.aim_constraint != "elevation" && o.aim_constraint != "error")
    throw std::invalid_argument("--aim-constraint " + o.aim_constraint + ": expected elevation or error");
  for (size_t i = 0; i < o.parameters.size(); ++i)
    for (size_t j = i + 1; j < o.parameters.size(); ++j)
      if (o.parameters[i].key == o.parameters[j].key)
        throw std::invalid_argument("--param " + o.parameters[i].key + " given twice");
  if (o.restarts < 0) throw std::invalid_argument("--restarts must be >= 0");
  for (size_t a = 0; a < o.grid.size(); ++a) {
    const TuneGridAxis& axis = o.grid[a];
    const auto p = std::find_if(o.parameters.begin(), o.parameters.end(),
                                [&](const TuneParameter& q) { return q.key == axis.key; });
    if (p == o.parameters.end()) throw std::invalid_argument("--grid " + axis.key + ": not a --param key");
    for (size_t b = a + 1; b < o.grid.size(); ++b)
      if (o.grid[b].key == axis.key) throw std::invalid_argument("--grid " + axis.key + " given twice");
    if (axis.values.empty()) throw std::invalid_argument("--grid " + axis.key + ": no values");
    for (double v : axis.values)
      if (!(p->min <= v && v <= p->max))
        throw std::invalid_argument("--grid " + axis.key + ": " + number_text(v) + " is outside its --param range [" +
                                    number_text(p->min) + ", " + number_text(p->max) + "]");
  }
  // The grid's candidates, then a simplex whose first vertex flies the best of them again.
  const size_t grid = o.grid.empty() ? 0 : tune_grid_size(o);
  if (grid > 100000 || static_cast<double>(grid) + static_cast<double>(o.parameters.size()) + 1 >
                           static_cast<double>(o.max_evaluations))
    throw std::invalid_argument("--evaluations " + std::to_string(o.max_evaluations) + " must hold the grid's " +
                                std::to_string(grid) + " candidates and the first simplex's " +
                                std::to_string(o.parameters.size() + 1));
}

namespace {
std::vector<double> clipped(const TuneOptions& o, const std::vector<double>& values) {
  std::vector<double> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) out[i] = std::clamp(values[i], o.parameters[i].min, o.parameters[i].max);
  return out;
}
}  // namespace

std::string tune_policy_spec(const TuneOptions& o, const std::vector<double>& values) {
  std::string spec = "plugin:" + o.plugin;
  for (const auto& kv : o.fixed) spec += "," + kv;
  for (size_t i = 0; i < values.size(); ++i) spec += "," + o.parameters[i].key + "=" + number_text(values[i]);
  return spec;
}

TuneEvaluation evaluate_candidate(const TuneOptions& o, const std::vector<double>& values) {
  TuneEvaluation e;
  e.values = clipped(o, values);
  // Round to what is logged, so that a logged candidate flies again exactly.
  for (double& v : e.values) v = std::stod(number_text(v));
  pipeline::PolicyChoice choice = pipeline::parse_policy_choice("candidate=" + tune_policy_spec(o, e.values));
  // Messages name the option that gave each key: --fix, then the --param keys (tune_policy_spec's order).
  const bool one_setting_each = choice.plugin_config.size() == o.fixed.size() + o.parameters.size();
  for (size_t i = 0; one_setting_each && i < choice.plugin_config.size(); ++i)
    choice.plugin_config[i].origin = i < o.fixed.size() ? "recoil tune --fix " + o.fixed[i]
                                                        : "recoil tune --param " + o.parameters[i - o.fixed.size()].key;
  const pipeline::ScenarioSource source(o.scenario_file, o.overrides);
  const PolicyEvaluation run = evaluate_policy(source.for_policy(choice, o.episodes), choice.name, {}, nullptr, o.episodes);
  e.plugins = run.plugins;
  const size_t n = run.episodes.size();
  size_t with_shot = 0;
  for (size_t k = 0; k < n; ++k) {
    const EpisodeMetrics& m = run.episodes[k];
    e.p_x += m.p_x / n;
    e.p_norm += m.p_norm / n;
    if (!std::isnan(m.pitch_at_shot_deg)) {
      e.mean_pitch_at_shot_deg += m.pitch_at_shot_deg;  // divided below: over the episodes with a shot
      ++with_shot;
    }
    e.lost += m.crashed;
    const EpisodeTrace& trace = run.traces[k];
    double aim = 0, elevation = 0;
    if (std::isfinite(trace.shot_time_s) && k < run.rows.size()) {
      const size_t shot_step = static_cast<size_t>(std::floor(trace.shot_time_s / trace.dt_s + 1e-9));
      const auto& rows = run.rows[k];
      // The rows go on into the next episode of an environment that ended early.
      if (shot_step < trace.position_m.size() && shot_step < rows.size() && rows[shot_step].step == shot_step) {
        const AimAngles angles = aim_angles(rows[shot_step].attitude_wxyz);
        aim = angles.error_deg;
        elevation = std::abs(angles.elevation_deg);
      } else {
        aim = elevation = 180.0;  // lost before its shot
      }
    }
    e.mean_aim_error_deg += aim / n;
    e.max_aim_error_deg = std::max(e.max_aim_error_deg, aim);
    e.max_abs_elevation_deg = std::max(e.max_abs_elevation_deg, elevation);
  }
  e.mean_pitch_at_shot_deg = with_shot > 0 ? e.mean_pitch_at_shot_deg / with_shot : NAN;
  const double base = o.objective == "p_x" ? e.p_x : e.p_norm;
  e.objective = base + o.lost_penalty_m * e.lost / std::max<size_t>(n, 1);
  if (std::isfinite(o.max_aim_error_deg))
    e.objective += o.aim_penalty_m_per_deg *
                   std::max(0.0, (o.aim_constraint == "elevation" ? e.max_abs_elevation_deg : e.max_aim_error_deg) -
                                     o.max_aim_error_deg);
  return e;
}

TuneResult tune(const TuneOptions& o, const std::function<void(const TuneEvaluation&)>& on_evaluation) {
  return tune(o, [&](const std::vector<double>& values) { return evaluate_candidate(o, values); }, on_evaluation);
}

TuneResult tune(const TuneOptions& o, const TuneFlight& fly,
                const std::function<void(const TuneEvaluation&)>& on_evaluation) {
  check_tune_options(o);
  TuneResult result;
  const size_t n = o.parameters.size();
  std::string phase = "grid";
  auto flown = [&](const std::vector<double>& values) {
    TuneEvaluation e;
    std::vector<double> rounded = clipped(o, values);
    for (double& v : rounded) v = std::stod(number_text(v));
    if (result.evaluations.empty()) {
      e = fly(rounded);  // the starting point must fly: a bad key stops the search here
    } else {
      try {
        e = fly(rounded);
      } catch (const std::exception& error) {
        // A combination the plugin refuses (e.g. a push that ends before it starts): worse than any flight.
        e = TuneEvaluation{};
        e.objective = kRefusedObjective;
        e.refused = error.what();
        std::replace(e.refused.begin(), e.refused.end(), '"', '\'');
        std::replace(e.refused.begin(), e.refused.end(), '\n', ' ');
      }
    }
    e.values = rounded;
    e.index = static_cast<int>(result.evaluations.size());
    e.phase = phase;
    result.evaluations.push_back(e);
    if (result.evaluations.size() == 1 || e.objective < result.best.objective) result.best = e;
    if (on_evaluation) on_evaluation(e);
    return e.objective;
  };

  // Grid: every combination (the first axis slowest), the other keys at their initial values.
  std::vector<double> start(n);
  for (size_t i = 0; i < n; ++i) start[i] = o.parameters[i].initial;
  if (!o.grid.empty()) {
    std::vector<size_t> level(o.grid.size(), 0);
    for (size_t k = 0; k < tune_grid_size(o); ++k) {
      std::vector<double> values = start;
      for (size_t a = 0; a < o.grid.size(); ++a)
        for (size_t i = 0; i < n; ++i)
          if (o.parameters[i].key == o.grid[a].key) values[i] = o.grid[a].values[level[a]];
      flown(values);
      for (size_t a = o.grid.size(); a-- > 0;) {
        if (++level[a] < o.grid[a].values.size()) break;
        level[a] = 0;
      }
    }
    start = result.best.values;
  }

  // Nelder–Mead on the parameters in units of their steps, then the restarts from the best so far.
  auto f = [&](const std::vector<double>& scaled) {
    std::vector<double> values(n);
    for (size_t i = 0; i < n; ++i) values[i] = scaled[i] * o.parameters[i].step;
    return flown(values);
  };
  const std::vector<double> unit(n, 1.0);
  for (int run = 0; run <= o.restarts; ++run) {
    const int left = o.max_evaluations - static_cast<int>(result.evaluations.size());
    if (left < static_cast<int>(n) + 1) break;  // not even a simplex
    phase = run == 0 ? "search" : "restart " + std::to_string(run);
    const std::vector<double>& from = run == 0 ? start : result.best.values;
    std::vector<double> x0(n);
    for (size_t i = 0; i < n; ++i) x0[i] = from[i] / o.parameters[i].step;
    nelder_mead(f, x0, unit, left, 1e-5, 0.02);
  }
  return result;
}

std::string tune_log_header(const TuneOptions& o) {
  std::string header = "evaluation";
  for (const auto& p : o.parameters) header += "," + p.key;
  return header + ",objective,p_x_m,p_norm_m,mean_aim_error_deg,max_aim_error_deg,max_abs_elevation_deg,"
                  "mean_pitch_at_shot_deg,lost,refused,phase\n";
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

TuneResult tune_with_log(const TuneOptions& o, const std::string& log_file,
                         const std::function<void(const TuneEvaluation&)>& on_evaluation) {
  check_tune_options(o);
  if (log_file.empty()) throw std::invalid_argument("--log: a file for the search's log is required");
  OutputFile log(log_file);
  log.stream() << tune_log_header(o);
  const TuneResult result = tune(o, [&](const TuneEvaluation& e) {
    log.stream() << tune_log_row(e);
    if (on_evaluation) on_evaluation(e);
  });
  log.commit();
  const std::filesystem::path folder = std::filesystem::path(log_file).parent_path();
  write_provenance(folder.empty() ? "." : folder.string(), {{"", result.evaluations.front().plugins}});
  // The scenario the search flew (its world and protocol), every value resolved.
  OutputFile scenario((folder.empty() ? std::string(".") : folder.string()) + "/tune_scenario.toml");
  scenario.stream() << "# The scenario `recoil tune` flew (before each candidate's policy settings), resolved.\n"
                    << toml::toml_formatter(resolved_with_plugin_configs(load_scenario(o.scenario_file, o.overrides)),
                                           toml::toml_formatter::default_flags | toml::format_flags::relaxed_float_precision)
                    << "\n";
  scenario.commit();
  return result;
}

}  // namespace recoil
