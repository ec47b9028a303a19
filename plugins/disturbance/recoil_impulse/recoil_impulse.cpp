// disturbance "recoil_impulse": the water cannon's recoil (docs/model.md §2), a force
// along body x at the centre of mass; y, z and the torque are zero.
//
// Keys (units in the names):
//   peak_force_min_n, peak_force_max_n  peak force drawn uniformly per shot (N,
//                                       along body x; negative pushes backwards)
//   duration_s                          nominal length of one shot (s)
//   duration_jitter                     relative spread: duration = duration_s *
//                                       (1 + duration_jitter * U(-1, 1)), in [0, 0.5]
//   profile                             "rectangular" (default): F = peak on the window;
//                                       "half_sine": F = peak sin(pi (t - t_shot) / duration).
//                                       A half-sine with the same peak carries only
//                                       2/pi (~0.64) of the rectangular impulse
//                                       peak * duration: raise the peak by pi/2 to match.
//                                       "tabulated": a force curve from `curve_file`,
//                                       linear between its points (see below).
//   curve_file                          with profile "tabulated": a CSV file (relative to
//                                       the scenario) of `time_s,force_n` rows, time from 0
//                                       strictly increasing; '#' lines are comments. The
//                                       curve is scaled so that its force of largest
//                                       magnitude equals the drawn peak, and stretched in time by the drawn
//                                       duration jitter; duration_s is then the curve's own.
//   shots, shot_interval_s              a burst: shot k (0-based) lands at
//                                       shot_time_s + k * shot_interval_s, each with its
//                                       own peak and duration
//
// Per episode, reset() draws, for each shot k of the burst, the peak and then
// the duration from the environment's stream, and writes the privileged facts
// (batch.shot_impulse_body_n_s: the burst's whole impulse along body x, N s;
// batch.shot_duration_s: the first shot's length) when the host asks. State (host-owned, fixed size
// for the largest burst): [peak_n[kMaxShots], duration_s[kMaxShots]].
//
// step() writes the force AVERAGED over [time_s, time_s + dt_s): the exact
// integral of the profile over the overlap of that interval with each shot
// window, divided by dt_s, so the impulse delivered is exact for any step size.
// shot_time_s = +inf (or any non-finite value) means no shot this episode.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"

namespace {

constexpr uint32_t kMaxShots = 20;
constexpr uint32_t kStateDoubles = 2 * kMaxShots;  // peaks, then durations

const recoil_config_key kKeys[] = {
    {"peak_force_min_n", RECOIL_VALUE_NUMBER, -1050.0, "", -1.0e5, 1.0e5,
     "lower bound of the per-shot peak force along body x (N)"},
    {"peak_force_max_n", RECOIL_VALUE_NUMBER, -950.0, "", -1.0e5, 1.0e5,
     "upper bound of the per-shot peak force along body x (N)"},
    {"duration_s", RECOIL_VALUE_NUMBER, 0.01, "", 1.0e-5, 1.0, "nominal duration of one shot (s)"},
    {"duration_jitter", RECOIL_VALUE_NUMBER, 0.05, "", 0.0, 0.5,
     "relative duration spread: duration_s * (1 + jitter * U(-1,1))"},
    {"profile", RECOIL_VALUE_STRING, 0.0, "rectangular", 0.0, 0.0,
     "force shape over a shot: \"rectangular\", \"half_sine\" (impulse 2/pi of rectangular) or \"tabulated\""},
    {"curve_file", RECOIL_VALUE_STRING, 0.0, "", 0.0, 0.0,
     "profile \"tabulated\": CSV of time_s,force_n (relative to the scenario), scaled to the drawn peak"},
    {"shots", RECOIL_VALUE_INTEGER, 1.0, "", 1.0, static_cast<double>(kMaxShots), "shots per burst"},
    {"shot_interval_s", RECOIL_VALUE_NUMBER, 0.2, "", 1.0e-4, 10.0,
     "time between the starts of consecutive shots of a burst (s)"},
};

enum class Profile { rectangular, half_sine, tabulated };

Profile parse_profile(const std::string& text) {
  if (text == "rectangular") return Profile::rectangular;
  if (text == "half_sine") return Profile::half_sine;
  if (text == "tabulated") return Profile::tabulated;
  throw std::invalid_argument("config key 'profile' = \"" + text +
                              "\" is not one of the allowed values \"rectangular\", \"half_sine\", \"tabulated\"");
}

// A force curve, linear between its points and 0 outside them, divided by its
// force of largest magnitude (so 1 there): scaled by each shot's drawn peak.
struct ForceCurve {
  std::vector<double> time_s, force;  // force: normalised

  double duration_s() const { return time_s.empty() ? 0.0 : time_s.back(); }

  // Exact integral of the normalised curve over [from_s, to_s].
  double integral(double from_s, double to_s) const {
    double sum = 0.0;
    for (size_t i = 0; i + 1 < time_s.size(); ++i) {
      const double a = std::max(from_s, time_s[i]), b = std::min(to_s, time_s[i + 1]);
      if (b <= a) continue;
      const double slope = (force[i + 1] - force[i]) / (time_s[i + 1] - time_s[i]);
      const double fa = force[i] + slope * (a - time_s[i]), fb = force[i] + slope * (b - time_s[i]);
      sum += 0.5 * (fa + fb) * (b - a);  // the trapezoid is exact for a linear piece
    }
    return sum;
  }
};

ForceCurve read_force_curve(const std::string& file, const std::string& base_dir) {
  if (file.empty())
    throw std::invalid_argument("config key 'curve_file' must name a CSV file of time_s,force_n for profile \"tabulated\"");
  std::filesystem::path path(file);
  if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
  const std::string name = path.lexically_normal().string();
  std::ifstream in(name);
  if (!in || std::filesystem::is_directory(path))
    throw std::invalid_argument("config key 'curve_file': cannot read " + name);
  ForceCurve curve;
  std::string line;
  int number = 0;
  bool header = false;
  double peak = 0.0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    if (!header) {
      if (line != "time_s,force_n") throw std::invalid_argument(where + "expected the header 'time_s,force_n'");
      header = true;
      continue;
    }
    std::istringstream cells(line);
    double t = 0, f = 0;
    char comma = 0;
    std::string rest;
    if (!(cells >> t >> comma >> f) || comma != ',' || (cells >> rest))
      throw std::invalid_argument(where + "expected two numbers 'time_s,force_n', got '" + line + "'");
    if (!std::isfinite(t) || !std::isfinite(f)) throw std::invalid_argument(where + "values must be finite");
    if (curve.time_s.empty() ? t != 0.0 : t <= curve.time_s.back())
      throw std::invalid_argument(where + (curve.time_s.empty() ? "the curve must start at time_s = 0"
                                                                : "time_s must increase strictly"));
    curve.time_s.push_back(t);
    curve.force.push_back(f);
    if (std::abs(f) > std::abs(peak)) peak = f;
  }
  if (curve.time_s.size() < 2) throw std::invalid_argument(name + ": a force curve needs at least two points");
  if (curve.time_s.back() > 1.0) throw std::invalid_argument(name + ": a shot longer than 1 s is not a recoil");
  if (peak == 0.0) throw std::invalid_argument(name + ": the force is zero throughout");
  // 1 at the peak: the drawn peak (negative, a push backwards) then sets sign
  // and size, and a rebound of the other sign keeps its share.
  for (double& f : curve.force) f /= peak;
  return curve;
}

class RecoilImpulse {
 public:
  RecoilImpulse(const recoil::sdk::Config& config, const recoil_setup&)
      : peak_min_n_(recoil::plugins::checked_number(config, kKeys, "peak_force_min_n")),
        peak_max_n_(recoil::plugins::checked_number(config, kKeys, "peak_force_max_n")),
        duration_s_(recoil::plugins::checked_number(config, kKeys, "duration_s")),
        duration_jitter_(recoil::plugins::checked_number(config, kKeys, "duration_jitter")),
        profile_(parse_profile(config.text("profile"))),
        shots_(static_cast<uint32_t>(recoil::plugins::checked_integer(config, kKeys, "shots"))),
        shot_interval_s_(recoil::plugins::checked_number(config, kKeys, "shot_interval_s")) {
    if (profile_ == Profile::tabulated) {
      curve_ = read_force_curve(config.text("curve_file"), config.base_dir());
      duration_s_ = curve_.duration_s();
    } else if (!config.text("curve_file").empty()) {
      throw std::invalid_argument("config key 'curve_file' is read only with profile \"tabulated\"");
    }
    if (peak_min_n_ > peak_max_n_)
      throw std::invalid_argument("config key 'peak_force_max_n' must be >= 'peak_force_min_n'");
    // Shots of a burst must not overlap: a cannon fires one after the other.
    const double longest_shot_s = duration_s_ * (1.0 + duration_jitter_);
    if (shots_ > 1 && shot_interval_s_ < longest_shot_s)
      throw std::invalid_argument("config key 'shot_interval_s' = " + recoil::plugins::number_text(shot_interval_s_) +
                                  " is shorter than the longest shot duration_s * (1 + duration_jitter) = " +
                                  recoil::plugins::number_text(longest_shot_s));
  }

  void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t row = env_index[i];
      uint64_t* rng = batch.rng + row;
      double* peak_n = batch.state + static_cast<size_t>(row) * kStateDoubles;
      double* duration_s = peak_n + kMaxShots;
      std::fill(peak_n, peak_n + kStateDoubles, 0.0);
      for (uint32_t shot = 0; shot < shots_; ++shot) {
        peak_n[shot] = recoil_rng_range(rng, peak_min_n_, peak_max_n_);
        duration_s[shot] = duration_s_ * (1.0 + duration_jitter_ * recoil_rng_range(rng, -1.0, 1.0));
      }
      // The privileged facts an oracle policy may read: what this episode's shots will deliver.
      if (batch.shot_impulse_body_n_s && batch.shot_duration_s) {
        const bool shoots = batch.shot_time_s && std::isfinite(batch.shot_time_s[row]) && shots_ > 0;
        double total_n_s = 0.0;
        if (shoots)
          for (uint32_t shot = 0; shot < shots_; ++shot)
            total_n_s += shot_impulse(peak_n[shot], duration_s[shot], 0.0, duration_s[shot]);
        double* impulse = batch.shot_impulse_body_n_s + 3 * static_cast<size_t>(row);
        impulse[0] = total_n_s;
        impulse[1] = impulse[2] = 0.0;
        batch.shot_duration_s[row] = shoots ? duration_s[0] : 0.0;
      }
    }
  }

  void step(const recoil_batch& batch) const {
    if (!(batch.dt_s > 0.0)) throw std::invalid_argument("batch.dt_s must be > 0");
    for (uint32_t row = 0; row < batch.count; ++row) {
      const double* peak_n = batch.state + static_cast<size_t>(row) * kStateDoubles;
      const double* duration_s = peak_n + kMaxShots;
      const double impulse_n_s = impulse_in_interval(batch.time_s[row], batch.time_s[row] + batch.dt_s,
                                                     batch.shot_time_s[row], peak_n, duration_s);
      double* force = batch.force_body_n + 3 * static_cast<size_t>(row);
      double* torque = batch.torque_body_nm + 3 * static_cast<size_t>(row);
      force[0] = impulse_n_s / batch.dt_s;
      force[1] = force[2] = 0.0;
      torque[0] = torque[1] = torque[2] = 0.0;
    }
  }

 private:
  // Impulse (N s) of the whole burst delivered during [begin_s, end_s).
  double impulse_in_interval(double begin_s, double end_s, double first_shot_s, const double* peak_n,
                             const double* duration_s) const {
    if (!std::isfinite(first_shot_s)) return 0.0;
    double impulse_n_s = 0.0;
    for (uint32_t shot = 0; shot < shots_; ++shot) {
      const double shot_start_s = first_shot_s + shot * shot_interval_s_;
      const double overlap_begin_s = std::max(begin_s, shot_start_s);
      const double overlap_end_s = std::min(end_s, shot_start_s + duration_s[shot]);
      if (overlap_end_s > overlap_begin_s)
        impulse_n_s +=
            shot_impulse(peak_n[shot], duration_s[shot], overlap_begin_s - shot_start_s, overlap_end_s - shot_start_s);
    }
    return impulse_n_s;
  }

  // Integral of one shot's profile from `from_s` to `to_s` after its start.
  double shot_impulse(double peak_n, double duration_s, double from_s, double to_s) const {
    switch (profile_) {
      case Profile::rectangular:
        return peak_n * (to_s - from_s);
      case Profile::half_sine: {
        const double rate_rad_s = std::numbers::pi / duration_s;
        return peak_n / rate_rad_s * (std::cos(rate_rad_s * from_s) - std::cos(rate_rad_s * to_s));
      }
      case Profile::tabulated: {
        // The curve stretched to the drawn duration: F(t) = peak c(t / s), s = duration / curve length.
        const double stretch = duration_s / curve_.duration_s();
        return peak_n * stretch * curve_.integral(from_s / stretch, to_s / stretch);
      }
    }
    return 0.0;
  }

  double peak_min_n_;
  double peak_max_n_;
  double duration_s_;
  double duration_jitter_;
  Profile profile_;
  ForceCurve curve_;  // profile "tabulated" only
  uint32_t shots_;
  double shot_interval_s_;
};

}  // namespace

RECOIL_PLUGIN(RecoilImpulse, RECOIL_KIND_DISTURBANCE, "recoil_impulse", "1.0.0",
              "water-cannon recoil: force pulses along body x, exact impulse for any step", kKeys, kStateDoubles)
