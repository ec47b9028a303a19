// The estimates of identify.hpp. Every window is chosen from the log alone;
// docs/ulog.md gives the rules and the uncertainties.
#include "recoil/px4/identify.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "recoil/core/number_text.hpp"

namespace recoil::px4 {

namespace {

struct Series {
  std::vector<double> t_s, v;
  bool empty() const { return t_s.empty(); }
};

// A field of a topic as (time, value); empty if the topic or field is missing.
Series series(const UlogFile& log, const std::string& topic, const std::string& field) {
  const UlogTopic* t = log.topic(topic);
  if (!t || !t->has(field) || !t->has("timestamp") || t->count() == 0) return {};
  Series s;
  for (uint64_t us : t->timestamps_us()) s.t_s.push_back(us * 1e-6);
  s.v = t->column(field);
  return s;
}

// Linear interpolation, held at the ends.
double at(const Series& s, double t) {
  auto it = std::lower_bound(s.t_s.begin(), s.t_s.end(), t);
  if (it == s.t_s.begin()) return s.v.front();
  if (it == s.t_s.end()) return s.v.back();
  const size_t i = it - s.t_s.begin();
  const double w = (t - s.t_s[i - 1]) / std::max(s.t_s[i] - s.t_s[i - 1], 1e-9);
  return s.v[i - 1] + w * (s.v[i] - s.v[i - 1]);
}
// Zero-order hold: the last value at or before t.
double held(const Series& s, double t) {
  auto it = std::upper_bound(s.t_s.begin(), s.t_s.end(), t);
  return it == s.t_s.begin() ? s.v.front() : *(it - 1 - s.t_s.begin() + s.v.begin());
}

double mean(const std::vector<double>& x) { return x.empty() ? 0 : std::accumulate(x.begin(), x.end(), 0.0) / x.size(); }
double stddev(const std::vector<double>& x) {
  if (x.size() < 2) return 0;
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / (x.size() - 1));
}
double median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
  return x[x.size() / 2];
}

// The collective thrust set point, normalised, and where it came from.
Series thrust_series(const UlogFile& log, std::string& source) {
  const struct { const char *topic, *field; double sign; } candidates[] = {
      {"vehicle_rates_setpoint", "thrust_body[2]", -1}, {"vehicle_rates_setpoint", "thrust", 1},
      {"actuator_controls_0", "control[3]", 1}};
  for (const auto& c : candidates) {
    Series s = series(log, c.topic, c.field);
    for (double& v : s.v) v *= c.sign;
    if (!s.empty() && *std::max_element(s.v.begin(), s.v.end()) > 0.02) {
      source = std::string(c.topic) + "." + c.field;
      return s;
    }
  }
  return {};
}

// Intervals in the air: vehicle_land_detected.landed = 0 where the log has it, else where the thrust is above idle.
std::vector<std::pair<double, double>> airborne(const UlogFile& log, const Series& thrust) {
  std::vector<std::pair<double, double>> out;
  const Series landed = series(log, "vehicle_land_detected", "landed");
  const Series& s = landed.empty() ? thrust : landed;
  auto flying = [&](size_t i) { return landed.empty() ? s.v[i] > 0.05 : s.v[i] < 0.5; };
  for (size_t i = 0; i < s.t_s.size(); ++i) {
    if (!flying(i)) continue;
    size_t j = i;
    while (j + 1 < s.t_s.size() && flying(j + 1)) ++j;
    const double end = j + 1 < s.t_s.size() ? s.t_s[j + 1] : s.t_s[j];
    if (end > s.t_s[i]) out.push_back({s.t_s[i], end});
    i = j;
  }
  return out;
}

Estimate hover_thrust(const UlogFile& log, const IdentifyOptions& o, std::pair<double, double>& window) {
  Estimate e;
  std::string source;
  const Series u = thrust_series(log, source);
  if (u.empty()) {
    e.source = "no thrust set point (vehicle_rates_setpoint or actuator_controls_0) above idle";
    return e;
  }
  const Series qx = series(log, "vehicle_attitude", "q[1]"), qy = series(log, "vehicle_attitude", "q[2]");
  const Series vz = series(log, "vehicle_local_position", "vz");
  double best = 1e300;
  for (const auto& [a, b] : airborne(log, u)) {
    const double w = std::min(2.0, b - a);
    if (w < 0.3) continue;
    // At most 2000 windows an interval: a corrupt timestamp must not make this a loop without end.
    for (double s = a; s + w <= b + 1e-9; s += std::max(w / 4, (b - a) / 2000)) {
      std::vector<double> vertical;
      for (size_t i = 0; i < u.t_s.size(); ++i)
        if (u.t_s[i] >= s && u.t_s[i] <= s + w) {
          const double tilt_cos = qx.empty() ? 1.0 : 1 - 2 * (std::pow(at(qx, u.t_s[i]), 2) + std::pow(at(qy, u.t_s[i]), 2));
          vertical.push_back(u.v[i] * tilt_cos);
        }
      if (vertical.size() < 8) continue;
      const double spread = stddev(vertical);
      if (spread >= best) continue;
      best = spread;
      // Climbing or sinking faster at the end than at the start needs more or less than the weight.
      const double up_accel = vz.empty() ? 0.0 : -(at(vz, s + w) - at(vz, s)) / w;
      const double scale = o.gravity_m_s2 / (o.gravity_m_s2 + up_accel);
      std::vector<double> blocks;
      for (int k = 0; k < 4; ++k) {
        const size_t n = vertical.size();
        std::vector<double> part(vertical.begin() + k * n / 4, vertical.begin() + (k + 1) * n / 4);
        blocks.push_back(mean(part) * scale);
      }
      e.found = true;
      e.value = mean(vertical) * scale;
      e.uncertainty = std::max(stddev(blocks) / 2.0, 1e-4);
      e.t_start_s = s, e.t_end_s = s + w;
      e.source = source + " × cos(tilt) (vehicle_attitude)" + (vz.empty() ? "" : ", corrected by the change of vehicle_local_position.vz") +
                 ", the steadiest " + std::to_string(w).substr(0, 4) + " s in the air";
    }
  }
  if (!e.found) e.source = "no stretch of 0.3 s in the air (" + source + ")";
  window = {e.t_start_s, e.t_end_s};
  return e;
}

// White-noise σ from second differences (var(x[k+1] − 2x[k] + x[k−1]) = 6σ²), RMS over the axes.
Estimate noise(const UlogFile& log, const std::string& field, double t0, double t1, const std::string& window_is) {
  Estimate e;
  double sum = 0;
  size_t n_total = 0;
  int axes = 0;
  for (int k = 0; k < 3; ++k) {
    const Series s = series(log, "sensor_combined", field + "[" + std::to_string(k) + "]");
    if (s.empty()) break;
    std::vector<double> d;
    for (size_t i = 1; i + 1 < s.t_s.size(); ++i)
      if (s.t_s[i - 1] >= t0 && s.t_s[i + 1] <= t1) d.push_back(s.v[i + 1] - 2 * s.v[i] + s.v[i - 1]);
    if (d.size() < 10) continue;
    double ss = 0;
    for (double v : d) ss += v * v;
    sum += ss / d.size() / 6;
    n_total += d.size();
    ++axes;
  }
  if (axes == 0) {
    e.source = "no sensor_combined." + field + " samples in " + window_is;
    return e;
  }
  e.found = true;
  e.value = std::sqrt(sum / axes);
  e.uncertainty = e.value * std::sqrt(1.94 / (2.0 * n_total));  // second differences: 70/36 the variance of white noise's
  e.t_start_s = t0, e.t_end_s = t1;
  e.source = "sensor_combined." + field + ", second differences, " + window_is;
  return e;
}

// The rate loop as ω = K·lag_τ(setpoint(t − L)), fitted by grid search on each excited axis and half-window.
void rate_response(const UlogFile& log, Estimate& latency, Estimate& lag, double& sample_s) {
  const char* set_fields[2] = {"roll", "pitch"};
  std::string measured_from;
  std::vector<Series> set, meas;
  for (int k = 0; k < 2; ++k) {
    set.push_back(series(log, "vehicle_rates_setpoint", set_fields[k]));
    Series m = series(log, "vehicle_angular_velocity", "xyz[" + std::to_string(k) + "]");
    measured_from = "vehicle_angular_velocity.xyz";
    if (m.empty()) m = series(log, "sensor_combined", "gyro_rad[" + std::to_string(k) + "]"), measured_from = "sensor_combined.gyro_rad";
    meas.push_back(m);
  }
  if (set[0].empty() || set[1].empty() || meas[0].empty() || meas[1].empty()) {
    latency.source = lag.source = "no vehicle_rates_setpoint with a measured rate (vehicle_angular_velocity or sensor_combined)";
    return;
  }
  std::string unused;
  const Series thrust = thrust_series(log, unused);
  std::vector<std::pair<double, double>> spans = thrust.empty() ? std::vector<std::pair<double, double>>{} : airborne(log, thrust);
  if (spans.empty()) spans = {{set[0].t_s.front(), set[0].t_s.back()}};
  // The span where the set point moves most.
  std::vector<double> intervals;
  for (size_t i = 1; i < set[0].t_s.size(); ++i) intervals.push_back(set[0].t_s[i] - set[0].t_s[i - 1]);
  const double dt = std::clamp(median(intervals), 0.001, 0.02);
  sample_s = dt;
  double best_var = -1;
  std::pair<double, double> window;
  for (const auto& span : spans) {
    std::vector<double> x;
    for (size_t i = 0; i < set[0].t_s.size(); ++i)
      if (set[0].t_s[i] >= span.first && set[0].t_s[i] <= span.second) x.push_back(set[0].v[i]), x.push_back(held(set[1], set[0].t_s[i]));
    const double var = stddev(x) * (span.second - span.first);
    if (var > best_var) best_var = var, window = span;
  }
  window.second = std::min(window.second, window.first + 120.0);  // two minutes are plenty, and bound the work
  std::vector<double> latencies, lags;
  double worst_explained = -2;  // the best share of variance any fit explained; -2: no axis excited
  for (int k = 0; k < 2; ++k)
    for (int half = 0; half < 2; ++half) {
      const double a = window.first + half * (window.second - window.first) / 2, b = a + (window.second - window.first) / 2;
      std::vector<double> s, m;
      for (double t = a; t <= b; t += dt) s.push_back(held(set[k], t)), m.push_back(at(meas[k], t));
      if (s.size() < 20 || stddev(s) < 0.05) continue;  // below 0.05 rad/s the axis is not excited
      double best = 1e300, best_l = 0, best_tau = 0, variance = 0;
      const double mean_m = mean(m);
      for (double v : m) variance += (v - mean_m) * (v - mean_m);
      for (size_t l = 0; l * dt <= 0.25 && l < s.size() / 2; ++l)
        for (int j = 0; j <= 40; ++j) {
          const double tau = 0.002 * std::pow(250.0, j / 40.0);  // 2 ms … 0.5 s
          const double alpha = 1 - std::exp(-dt / tau);
          double y = m[0], yy = 0, ym = 0, mm = 0;
          std::vector<double> ys(s.size());
          for (size_t i = 0; i < s.size(); ++i) {
            if (i > 0) y += alpha * ((i >= l ? s[i - l] : s[0]) - y);
            ys[i] = y, yy += y * y, ym += y * m[i], mm += m[i] * m[i];
          }
          const double gain = std::clamp(yy > 0 ? ym / yy : 1.0, 0.3, 3.0);
          const double sse = mm - 2 * gain * ym + gain * gain * yy;
          if (sse < best) best = sse, best_l = l * dt, best_tau = tau;
        }
      // A fit that explains less than half the measured rate's variance is no rate loop at work (on the ground, disarmed).
      const double explained = variance > 0 ? 1 - best / variance : 0;
      worst_explained = std::max(worst_explained, explained);
      if (explained < 0.5) continue;
      latencies.push_back(best_l), lags.push_back(best_tau);
    }
  if (latencies.empty()) {
    char why[200];
    std::snprintf(why, sizeof why, "%s in t = %.3f … %.3f s (%s)",
                  worst_explained < -1 ? "the rate set point never moves by 0.05 rad/s (std)"
                                       : "the measured rate does not follow the set point",
                  window.first, window.second,
                  worst_explained < -1 ? "no excitation" : ("at best " + std::to_string(std::lround(100 * worst_explained)) +
                                                            " % of its variance explained, under 50 %").c_str());
    latency.source = lag.source = why;
    return;
  }
  const double grid = dt / 2;
  for (auto [e, v] : {std::pair<Estimate*, std::vector<double>*>{&latency, &latencies}, {&lag, &lags}}) {
    e->found = true;
    e->value = mean(*v);
    e->uncertainty = std::max(v->size() > 1 ? stddev(*v) / std::sqrt(v->size()) : 0.0, grid);
    e->t_start_s = window.first, e->t_end_s = window.second;
    e->source = "vehicle_rates_setpoint roll, pitch → " + measured_from + ", first-order lag after a dead time, " +
                std::to_string(v->size()) + " fits (axes × halves)";
  }
}

// Bursts of the accelerometer along body x: the shots.
std::vector<ShotEstimate> shots(const UlogFile& log, const IdentifyOptions& o, double sigma) {
  std::vector<ShotEstimate> out;
  const Series ax = series(log, "sensor_combined", "accelerometer_m_s2[0]");
  if (ax.t_s.size() < 5) return out;
  const double base = median(ax.v);
  const double threshold = std::max(8 * sigma, 20.0);
  const size_t n = ax.t_s.size();
  for (size_t i = 1; i + 1 < n; ++i) {
    if (std::abs(ax.v[i] - base) < threshold) continue;
    size_t j = i;
    while (j + 1 < n && std::abs(ax.v[j + 1] - base) >= threshold) ++j;
    // The samples on either side hold the edges of the burst: in the sum, not in the plateau.
    const size_t first = i - 1, last = std::min(j + 1, n - 1);
    double impulse = 0;  // per kg
    for (size_t k = first; k <= last; ++k) impulse += (ax.v[k] - base) * (ax.t_s[k] - ax.t_s[k - 1 > 0 ? k - 1 : 0]);
    std::vector<double> plateau(ax.v.begin() + i, ax.v.begin() + j + 1);
    for (double& v : plateau) v -= base;
    const double level = median(plateau);
    const double dt = (ax.t_s[last] - ax.t_s[first]) / (last - first);
    const double mass = o.mass_kg > 0 ? o.mass_kg : 1.0;
    ShotEstimate shot;
    shot.peak_force_n = level * mass;
    shot.impulse_n_s = {true, impulse * mass, sigma * dt * std::sqrt(last - first + 1.0) * mass, ax.t_s[first], ax.t_s[last],
                        std::string("m ∫ (sensor_combined.accelerometer_m_s2[0] − its median) dt over the burst") +
                            (o.mass_kg > 0 ? "" : " (no --mass: per kg)")};
    const double duration = impulse / level;
    const double level_se = 1.25 * sigma / std::sqrt(static_cast<double>(plateau.size()));
    shot.duration_s = {true, duration, std::hypot(sigma * dt * std::sqrt(last - first + 1.0) / std::abs(level), duration * level_se / std::abs(level)),
                       ax.t_s[first], ax.t_s[last], "impulse / median force of the burst's inner samples"};
    out.push_back(shot);
    i = last;
  }
  return out;
}

// A TOML float: always with a '.' or an exponent, so that an integral value stays a float.
std::string toml_float(double v) {
  std::string out = number_text(v, NumberFormat::significant(6));
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

std::string window_text(const Estimate& e) {
  char text[64];
  std::snprintf(text, sizeof text, "t = %.3f … %.3f s", e.t_start_s, e.t_end_s);
  return text;
}

}  // namespace

Identification identify(const UlogFile& log, const IdentifyOptions& o) {
  Identification id;
  id.log = log.path;
  std::pair<double, double> hover{0, 0};
  id.hover_thrust = hover_thrust(log, o, hover);
  if (id.hover_thrust.found && o.mass_kg > 0) {
    const double c = o.mass_kg * o.gravity_m_s2 / (o.rotor_count * std::pow(o.max_rotor_speed_rad_s, 2));
    id.thrust_coefficient = id.hover_thrust;
    id.thrust_coefficient.value = c / id.hover_thrust.value;
    id.thrust_coefficient.uncertainty = id.thrust_coefficient.value * id.hover_thrust.uncertainty / id.hover_thrust.value;
    id.thrust_coefficient.source = "m g / (N u_h Ω̄²) from the hover thrust";
  } else {
    id.thrust_coefficient.source = id.hover_thrust.found ? "no --mass" : "no hover thrust";
  }
  // The IMU noise where the airframe hovers steadiest, else over the log's first 5 s.
  const Series first = series(log, "sensor_combined", "gyro_rad[0]");
  double t0 = first.empty() ? 0 : first.t_s.front(), t1 = t0 + 5;
  std::string window_is = "the log's first 5 s";
  if (id.hover_thrust.found) t0 = hover.first, t1 = hover.second, window_is = "the hover window";
  id.gyro_noise_rad_s = noise(log, "gyro_rad", t0, t1, window_is);
  id.accelerometer_noise_m_s2 = noise(log, "accelerometer_m_s2", t0, t1, window_is);
  rate_response(log, id.rate_latency_s, id.rate_time_constant_s, id.rate_sample_s);
  id.shots = shots(log, o, id.accelerometer_noise_m_s2.found ? id.accelerometer_noise_m_s2.value : 0.5);
  if (!id.hover_thrust.found && !id.gyro_noise_rad_s.found && !id.rate_latency_s.found)
    throw UlogError(log.path + ": none of hover thrust, IMU noise and rate response can be had from it (" +
                    id.hover_thrust.source + "; " + id.gyro_noise_rad_s.source + "; " + id.rate_latency_s.source + ")");
  return id;
}

std::string identification_report(const Identification& id) {
  std::string out;
  char line[512];
  auto put = [&](const char* name, const Estimate& e, const char* unit, double scale = 1) {
    if (e.found)
      std::snprintf(line, sizeof line, "%-22s %.6g ± %.2g %s  (%s; %s)\n", name, e.value * scale, e.uncertainty * scale, unit,
                    window_text(e).c_str(), e.source.c_str());
    else
      std::snprintf(line, sizeof line, "%-22s not found: %s\n", name, e.source.c_str());
    out += line;
  };
  out += id.log + ":\n";
  put("hover thrust", id.hover_thrust, "(normalised)");
  put("thrust coefficient", id.thrust_coefficient, "N/(rad/s)^2");
  put("gyro noise", id.gyro_noise_rad_s, "rad/s");
  put("accelerometer noise", id.accelerometer_noise_m_s2, "m/s^2");
  put("rate latency", id.rate_latency_s, "ms", 1000);
  put("rate time constant", id.rate_time_constant_s, "ms", 1000);
  for (size_t k = 0; k < id.shots.size(); ++k) {
    const std::string name = "shot " + std::to_string(k + 1);
    put((name + " impulse").c_str(), id.shots[k].impulse_n_s, "N s");
    put((name + " duration").c_str(), id.shots[k].duration_s, "ms", 1000);
  }
  if (id.shots.empty()) out += "shots                  none (no burst of the accelerometer along body x)\n";
  return out;
}

std::string scenario_fragment(const Identification& id, const IdentifyOptions& o) {
  std::string out = "# Identified by `recoil identify` from " + id.log +
                    " (docs/ulog.md): each value with its standard error and the log's window.\n";
  char line[512];
  auto comment = [](const Estimate& e, const char* what, double scale, const char* unit) {
    char line[256];
    std::snprintf(line, sizeof line, "  # %s %.4g ± %.2g %s, %s\n", what, e.value * scale, e.uncertainty * scale, unit,
                  window_text(e).c_str());
    return std::string(line);
  };
  out += "\n[airframe]\n";
  if (o.mass_kg > 0) {
    out += "mass_kg = " + toml_float(o.mass_kg) + "  # given (--mass)\nmax_rotor_speed_rad_s = " +
           toml_float(o.max_rotor_speed_rad_s) + "  # given\n";
    if (id.thrust_coefficient.found) {
      std::snprintf(line, sizeof line, "thrust_coefficient = %.6g", id.thrust_coefficient.value);
      out += std::string(line) + comment(id.hover_thrust, "from the hover thrust", 1, "");
    }
  }
  if (id.rate_time_constant_s.found) {
    std::snprintf(line, sizeof line, "rotor_time_constant_s = %.6g", id.rate_time_constant_s.value);
    out += std::string(line) + comment(id.rate_time_constant_s, "the rate loop's lag", 1000, "ms");
  }
  if (id.gyro_noise_rad_s.found) {
    std::snprintf(line, sizeof line, "\n[observation]\nbody_rate_noise_rad_s = %.6g", id.gyro_noise_rad_s.value);
    out += std::string(line) + comment(id.gyro_noise_rad_s, "the gyro's σ", 1, "rad/s");
  }
  if (id.rate_latency_s.found) {
    // A sampled loop answers one sample after its set point at the earliest: that sample is no latency.
    const long steps = std::max(0L, std::lround((id.rate_latency_s.value - id.rate_sample_s) / o.policy_dt_s));
    std::snprintf(line, sizeof line, "\n[action]\nlatency_steps = [%ld, %ld]", steps, steps);
    out += std::string(line) + comment(id.rate_latency_s, "the rate loop's dead time", 1000, "ms");
  }
  return out;
}

}  // namespace recoil::px4
