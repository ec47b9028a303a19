#include "recoil/pipeline/tuning.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "recoil/core/number_text.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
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

namespace {

// "v1,v2,..." as finite numbers; throws naming `what` ("--param key=...") and the bad part.
std::vector<double> number_list(const std::string& list, const std::string& what) {
  std::vector<double> numbers;
  std::stringstream parts(list);
  std::string part;
  while (std::getline(parts, part, ',')) {
    double v = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (ec != std::errc() || end != part.data() + part.size() || !std::isfinite(v))
      throw std::invalid_argument(what + ": '" + part + "' is not a number");
    numbers.push_back(v);
  }
  return numbers;
}

}  // namespace

TuneParameter parse_tune_parameter(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--param " + text + ": expected key=initial,step,min,max");
  TuneParameter p;
  p.key = text.substr(0, eq);
  const std::vector<double> numbers = number_list(text.substr(eq + 1), "--param " + text);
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

TuneGridAxis parse_tune_grid_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--grid " + text + ": expected key=v1,v2,...");
  return {text.substr(0, eq), number_list(text.substr(eq + 1), "--grid " + text)};
}

const std::vector<std::string>& tune_constraint_metrics() {
  static const std::vector<std::string> names = {"p_x", "p_y", "p_z", "p_norm", "aim", "elevation", "lost"};
  return names;
}

TuneConstraint parse_tune_constraint(const std::string& text) {
  std::string compact;
  for (char c : text)
    if (c != ' ' && c != '\t') compact += c;
  const auto at = compact.find("<=");
  const auto& metrics = tune_constraint_metrics();
  std::string known;
  for (const auto& m : metrics) known += (known.empty() ? "" : ", ") + m;
  if (at == std::string::npos || at == 0)
    throw std::invalid_argument("--constraint " + text + ": expected metric<=max, the metric one of " + known);
  TuneConstraint c{compact.substr(0, at), 0};
  if (std::find(metrics.begin(), metrics.end(), c.metric) == metrics.end())
    throw std::invalid_argument("--constraint " + text + ": unknown metric '" + c.metric + "' (one of " + known + ")");
  const std::vector<double> limit = number_list(compact.substr(at + 2), "--constraint " + text);
  if (limit.size() != 1) throw std::invalid_argument("--constraint " + text + ": expected one number after <=");
  c.max = limit[0];
  return c;
}

size_t tune_grid_size(const TuneOptions& o) {
  size_t size = 1;
  for (const auto& axis : o.grid) size *= axis.values.size();
  return size;
}

void check_tune_options(const TuneOptions& o) {
  if (o.plugin.empty()) throw std::invalid_argument("--plugin: a policy plugin name is required");
  if (o.parameters.empty()) throw std::invalid_argument("--param: at least one parameter to tune is required");
  if (o.objective != "p_x" && o.objective != "p_y" && o.objective != "p_z" && o.objective != "p_norm")
    throw std::invalid_argument("--objective " + o.objective + ": expected p_x, p_y, p_z or p_norm");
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
  for (size_t i = 0; i < o.constraints.size(); ++i)
    for (size_t j = i + 1; j < o.constraints.size(); ++j)
      if (o.constraints[i].metric == o.constraints[j].metric)
        throw std::invalid_argument("--constraint " + o.constraints[i].metric + " given twice");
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
        throw std::invalid_argument("--grid " + axis.key + ": " + tune_number_text(v) +
                                    " is outside its --param range [" + tune_number_text(p->min) + ", " +
                                    tune_number_text(p->max) + "]");
  }
  // The grid's candidates, then a simplex whose first vertex flies the best of them again.
  const size_t grid = o.grid.empty() ? 0 : tune_grid_size(o);
  if (grid > 100000 || static_cast<double>(grid) + static_cast<double>(o.parameters.size()) + 1 >
                           static_cast<double>(o.max_evaluations))
    throw std::invalid_argument("--evaluations " + std::to_string(o.max_evaluations) + " must hold the grid's " +
                                std::to_string(grid) + " candidates and the first simplex's " +
                                std::to_string(o.parameters.size() + 1));
}

double tune_metric(const TuneEvaluation& e, const std::string& metric) {
  if (metric == "p_x") return e.p_x;
  if (metric == "p_y") return e.p_y;
  if (metric == "p_z") return e.p_z;
  if (metric == "p_norm") return e.p_norm;
  if (metric == "aim") return e.max_aim_error_deg;
  if (metric == "elevation") return e.max_abs_elevation_deg;
  if (metric == "lost") return e.lost;
  throw std::invalid_argument("tune: unknown metric '" + metric + "'");
}

double tune_violation(const TuneOptions& o, const TuneEvaluation& e) {
  double violation = 0;
  for (const TuneConstraint& c : o.constraints) {
    const double value = tune_metric(e, c.metric);
    if (std::isnan(value)) return std::numeric_limits<double>::infinity();
    if (value > c.max) violation += c.max > 0 ? (value - c.max) / c.max : value - c.max;
  }
  return violation;
}

double tune_score(const TuneEvaluation& e) {
  if (!e.refused.empty()) return kRefusedObjective;
  if (e.violation > 0) return kInfeasibleScore + std::min(e.violation, 1e5);
  return e.objective;
}

namespace {

std::vector<double> clipped(const TuneOptions& o, const std::vector<double>& values) {
  std::vector<double> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) out[i] = std::clamp(values[i], o.parameters[i].min, o.parameters[i].max);
  return out;
}

// A value rounded to the 6 significant digits it is shown with, so that a
// logged or printed candidate flies again exactly.
double rounded_as_shown(double v) {
  const std::string shown = number_text(v, NumberFormat::significant(6));
  double rounded = v;
  std::from_chars(shown.data(), shown.data() + shown.size(), rounded);
  return rounded;
}

// What every candidate shares, typed once: the scenario (read once), the
// --fix settings, the plugin. A candidate is then the plugin choice with its
// values as typed TOML settings, nothing formatted and parsed again.
class CandidateFlight {
 public:
  explicit CandidateFlight(const TuneOptions& o) : o_(o), source_(o.scenario_file, o.overrides) {}

  TuneEvaluation operator()(const std::vector<double>& values) const {
    TuneEvaluation e;
    e.values = clipped(o_, values);
    for (double& v : e.values) v = rounded_as_shown(v);
    pipeline::PolicyChoice choice;
    choice.name = "candidate";
    choice.source = pipeline::PolicySource::plugin;
    choice.path = o_.plugin;
    choice.given = tune_policy_spec(o_, e.values);  // for messages about the plugin itself
    choice.plugin_config = o_.fixed;
    for (size_t i = 0; i < e.values.size(); ++i) {
      // Messages name the option that gave each key.
      const std::string& key = o_.parameters[i].key;
      choice.plugin_config.push_back({"policy.config." + key, tune_value(e.values[i]),
                                      key + "=" + tune_number_text(e.values[i]), "recoil tune --param " + key});
    }
    const PolicyEvaluation run =
        evaluate_policy(source_.for_policy(choice, o_.episodes), choice.name, {}, nullptr, o_.episodes);
    fill_metrics(run, e);
    return e;
  }

 private:
  void fill_metrics(const PolicyEvaluation& run, TuneEvaluation& e) const {
    e.plugins = run.plugins;
    const size_t n = run.episodes.size();
    size_t with_shot = 0;
    for (size_t k = 0; k < n; ++k) {
      const EpisodeMetrics& m = run.episodes[k];
      e.p_x += m.p_x / n;
      e.p_y += m.p_y / n;
      e.p_z += m.p_z / n;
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
    e.objective = tune_metric(e, o_.objective) + o_.lost_penalty_m * e.lost / std::max<size_t>(n, 1);
    if (std::isfinite(o_.max_aim_error_deg))
      e.objective +=
          o_.aim_penalty_m_per_deg *
          std::max(0.0, (o_.aim_constraint == "elevation" ? e.max_abs_elevation_deg : e.max_aim_error_deg) -
                            o_.max_aim_error_deg);
  }

  const TuneOptions& o_;
  pipeline::ScenarioSource source_;
};

}  // namespace

bool tune_value_is_integer(double v) {
  // 2^53: every whole double below it is an exact int64.
  return v == std::trunc(v) && std::abs(v) < 9007199254740992.0;
}

pipeline::Setting::Value tune_value(double v) {
  if (tune_value_is_integer(v)) return static_cast<int64_t>(v);
  return v;
}

pipeline::Setting parse_tune_fixed(const std::string& text) {
  pipeline::Setting fixed = pipeline::parse_setting("policy.config." + text, "recoil tune --fix");
  fixed.given = text;
  fixed.origin = "recoil tune --fix " + text;  // messages name the option that gave the key
  return fixed;
}

TuneEvaluation evaluate_candidate(const TuneOptions& o, const std::vector<double>& values) {
  return CandidateFlight(o)(values);
}

TuneResult tune(const TuneOptions& o, const std::function<void(const TuneEvaluation&)>& on_evaluation) {
  check_tune_options(o);
  const CandidateFlight fly(o);
  return tune(o, [&](const std::vector<double>& values) { return fly(values); }, on_evaluation);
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
    for (double& v : rounded) v = rounded_as_shown(v);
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
    e.violation = e.refused.empty() ? tune_violation(o, e) : std::numeric_limits<double>::infinity();
    result.evaluations.push_back(e);
    if (result.evaluations.size() == 1 || tune_score(e) < tune_score(result.best)) result.best = e;
    if (on_evaluation) on_evaluation(e);
    return tune_score(e);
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

}  // namespace recoil
