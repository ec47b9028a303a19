#include "recoil/pipeline/evaluation.hpp"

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

#include "recoil/core/number_text.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/pipeline/policy_world.hpp"
#include "recoil/pipeline/rollout.hpp"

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
  if (shot_step < n) m.peak_m = 0;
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
    m.recovery_s = NAN;  // no shot landed in this episode: nothing to recover from
  } else if (!any_outside) {
    m.recovery_s = 0;
  } else if (last_outside + 1 >= n) {
    m.recovery_s = std::numeric_limits<double>::infinity();
  } else {
    m.recovery_s = (last_outside + 1) * trace.dt_s - trace.shot_time_s;
  }
  if (shot_step < n && shot_step < trace.pitch_rad.size())
    m.pitch_at_shot_deg = trace.pitch_rad[shot_step] * 180.0 / M_PI;
  // The state when the shot lands, between the start of its step and the next.
  if (shot_step < n && trace.attitude_wxyz.size() == n) {
    // The episode's last step has no next state: its start stands for the shot.
    const size_t next = std::min(shot_step + 1, n - 1);
    const auto& q0 = trace.attitude_wxyz[shot_step];
    const auto& q1 = trace.attitude_wxyz[next];
    const auto& p0 = trace.position_m[shot_step];
    const auto& p1 = trace.position_m[next];
    const double f =
        next == shot_step ? 0.0 : std::clamp(trace.shot_time_s / trace.dt_s - static_cast<double>(shot_step), 0.0, 1.0);
    const Eigen::Quaterniond q = Eigen::Quaterniond(q0[0], q0[1], q0[2], q0[3])
                                     .slerp(f, Eigen::Quaterniond(q1[0], q1[1], q1[2], q1[3]))
                                     .normalized();
    std::array<double, 3> p;
    for (int j = 0; j < 3; ++j) p[j] = p0[j] + f * (p1[j] - p0[j]);
    const AimAtShot aim = aim_at_shot({q.w(), q.x(), q.y(), q.z()}, p, trace.aim_direction, trace.aim_target_distance_m);
    m.aim_error_deg = aim.error_deg;
    m.aim_elevation_deg = aim.elevation_deg;
    m.aim_azimuth_deg = aim.azimuth_deg;
    m.miss_m = aim.miss_m;
  }
  return m;
}

AimAtShot aim_at_shot(const std::array<double, 4>& q_wxyz, const std::array<double, 3>& position_m,
                      const std::array<double, 3>& d, double target_distance_m) {
  const Eigen::Quaterniond q(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]);
  const Eigen::Vector3d b = (q.normalized() * Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d aim = Eigen::Vector3d(d[0], d[1], d[2]).normalized();
  const Eigen::Vector3d p(position_m[0], position_m[1], position_m[2]);
  constexpr double kDeg = 180.0 / M_PI;
  AimAtShot a;
  // atan2 of the cross and dot products: accurate at small angles, where acos is not.
  a.error_deg = std::atan2(b.cross(aim).norm(), b.dot(aim)) * kDeg;
  const auto elevation = [](const Eigen::Vector3d& v) { return std::atan2(v.z(), std::hypot(v.x(), v.y())); };
  a.elevation_deg = (elevation(b) - elevation(aim)) * kDeg;
  double azimuth = std::atan2(b.y(), b.x()) - std::atan2(aim.y(), aim.x());
  while (azimuth > M_PI) azimuth -= 2 * M_PI;
  while (azimuth <= -M_PI) azimuth += 2 * M_PI;
  a.azimuth_deg = azimuth * kDeg;
  // The jet p + s b meets the plane (x − T)·aim = 0, T = D aim, at s = (D − p·aim) / (b·aim).
  const Eigen::Vector3d target = target_distance_m * aim;
  const double along = b.dot(aim);
  const double s = along > 0 ? (target_distance_m - p.dot(aim)) / along : -1;
  a.miss_m = s > 0 ? (p + s * b - target).norm() : std::numeric_limits<double>::infinity();
  return a;
}

AimWindowCurve aim_error_around_shot(const std::vector<EpisodeTrace>& traces, double before_s, double after_s) {
  AimWindowCurve curve;
  if (traces.empty()) return curve;
  const double dt = traces[0].dt_s;
  const long first = -static_cast<long>(std::floor(before_s / dt + 1e-9)), last = static_cast<long>(std::floor(after_s / dt + 1e-9));
  std::vector<std::vector<double>> samples(static_cast<size_t>(last - first + 1));
  for (const EpisodeTrace& t : traces) {
    if (!std::isfinite(t.shot_time_s)) continue;
    for (size_t k = 0; k < t.attitude_wxyz.size(); ++k) {
      const long j = std::lround((k * t.dt_s - t.shot_time_s) / dt);
      if (j < first || j > last) continue;
      samples[static_cast<size_t>(j - first)].push_back(
          aim_at_shot(t.attitude_wxyz[k], t.position_m[k], t.aim_direction, t.aim_target_distance_m).error_deg);
    }
  }
  for (long j = first; j <= last; ++j) {
    const auto& values = samples[static_cast<size_t>(j - first)];
    if (values.empty()) continue;
    const Spread s = spread(values);
    curve.time_from_shot_s.push_back(j * dt);
    curve.mean_deg.push_back(s.mean);
    curve.std_deg.push_back(s.std);
    curve.episodes.push_back(static_cast<uint32_t>(values.size()));
  }
  return curve;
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
  bool any_infinite = false;
  for (double v : values)
    if (std::isfinite(v))
      finite.push_back(v);
    else
      any_infinite = any_infinite || std::isinf(v);
  if (!finite.empty()) return spread(finite);
  return any_infinite ? Spread{std::numeric_limits<double>::infinity(), 0.0} : Spread{NAN, NAN};
}

Spread spread_without_nan(const std::vector<double>& values) {
  std::vector<double> kept;
  for (double v : values)
    if (!std::isnan(v)) kept.push_back(v);
  if (kept.empty()) return {NAN, NAN};
  for (double v : kept)  // inf − inf would make the std NaN
    if (std::isinf(v)) return {spread(kept).mean, NAN};
  return spread(kept);
}

std::vector<std::string> diverged_episodes(const std::vector<PolicyEvaluation>& runs) {
  std::vector<std::string> lines;
  for (const auto& run : runs)
    for (size_t e = 0; e < run.traces.size(); ++e) {
      const EpisodeTrace& t = run.traces[e];
      if (!t.diverged) continue;
      const std::string time = number_text(t.end_time_s, NumberFormat::fixed(2));
      lines.push_back("policy '" + run.name + "': episode " + std::to_string(e) + " diverged at t = " + time + " s (" +
                      t.end_detail + ")");
    }
  return lines;
}

void start_episode_traces(const Scenario& scenario, const EnvBuffers& b, std::vector<EpisodeTrace>& traces) {
  for (size_t e = 0; e < traces.size(); ++e) {
    EpisodeTrace& t = traces[e];
    t.dt_s = scenario.timing.policy_dt_s;
    t.aim_direction = scenario.aim.direction;
    t.aim_target_distance_m = scenario.aim.target_distance_m;
    t.max_collective_thrust_n = scenario.action.max_collective_thrust_n;
    t.max_body_rate_rad_s = scenario.action.max_body_rate_rad_s;
    t.fire_time_s = b.fire_time_s[e];
    t.shot_time_s = b.shot_time_s[e];
  }
}

void record_trace_state(const EnvBuffers& b, uint32_t e, EpisodeTrace& t) {
  t.position_m.push_back({b.position_m[3 * e], b.position_m[3 * e + 1], b.position_m[3 * e + 2]});
  const double* q = &b.attitude_wxyz[4 * e];
  // Pitch of a ZYX (yaw-pitch-roll) decomposition: asin(−R₂₀).
  const double r20 = 2.0 * (q[1] * q[3] - q[0] * q[2]);
  t.pitch_rad.push_back(std::asin(std::clamp(-r20, -1.0, 1.0)));
  t.attitude_wxyz.push_back({q[0], q[1], q[2], q[3]});
  t.trigger.push_back(b.trigger[e]);
}

void record_trace_step_end(const VecEnv& env, double policy_dt_s, std::vector<uint8_t>& done, uint32_t& remaining,
                           std::vector<EpisodeTrace>& traces) {
  const EnvBuffers& b = env.buffers();
  for (size_t e = 0; e < traces.size(); ++e)
    if (!done[e]) traces[e].impulse_body_x_n_s += b.step_force_body_n[3 * e] * policy_dt_s;
  for (const EpisodeSummary& ended : env.ended_episodes()) {
    if (ended.episode != 0 || done[ended.env]) continue;
    done[ended.env] = 1;
    --remaining;
    EpisodeTrace& trace = traces[ended.env];
    trace.crashed = ended.end == EpisodeEnd::crashed || ended.end == EpisodeEnd::diverged;
    trace.diverged = ended.end == EpisodeEnd::diverged;
    trace.end_time_s = ended.time_s;
    trace.end_detail = ended.detail;
  }
}

PolicyEvaluation evaluate_policy(const Scenario& scenario, const std::string& name,
                                 const std::vector<std::string>& own_overrides, PluginRegistry* shared_registry,
                                 uint32_t keep_rows) {
  if (scenario.episodes != 1)
    throw std::invalid_argument("evaluate_policy: the scenario must have scenario.episodes = 1 (one per environment)");
  const uint32_t episodes = scenario.num_envs;
  PluginRegistry local_registry(scenario.plugin_search_path);
  PluginRegistry& registry = shared_registry ? *shared_registry : local_registry;
  VecEnv env(scenario, registry, true);

  PolicyEvaluation result;
  result.name = name;
  result.own_overrides = own_overrides;
  result.trigger_plugin = scenario.trigger.name_or_path;
  result.plugins = plugins_in_use(env);
  {
    const toml::table flown = resolved_scenario(env);
    result.world = pipeline::world_of(flown);
    std::ostringstream resolved;
    resolved << "# Resolved by `recoil eval` for policy '" << name << "': every value, defaults included.\n"
             << toml::toml_formatter(flown, toml::toml_formatter::default_flags |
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
  TimeseriesRecorder recorder(env);
  std::string rows;
  env.reset_all();
  const EnvBuffers& b = env.buffers();
  start_episode_traces(scenario, b, result.traces);
  std::vector<uint8_t> done(episodes, 0);
  uint32_t remaining = episodes;
  while (remaining > 0) {
    env.act();
    recorder.before_step(env, 1);
    for (uint32_t e = 0; e < episodes; ++e) {
      if (done[e]) continue;
      EpisodeTrace& t = result.traces[e];
      record_trace_state(b, e, t);
      const float* a = &b.action[3 * e];
      t.action.push_back({std::clamp(a[0], -1.f, 1.f) * 1.0, std::clamp(a[1], -1.f, 1.f) * 1.0,
                          std::clamp(a[2], -1.f, 1.f) * 1.0});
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
      rows += name;
      rows += ',';
      rows.append(step_rows, start, end - start + 1);
      start = end + 1;
    }
    record_trace_step_end(env, scenario.timing.policy_dt_s, done, remaining, result.traces);
  }
  for (const EpisodeTrace& t : result.traces) result.episodes.push_back(episode_metrics(t));
  result.timeseries_csv = std::move(rows);
  result.rotor_count = env.rotor_count();
  result.airframe = scenario.airframe;
  return result;
}

}  // namespace recoil
