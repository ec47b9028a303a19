// disturbance "recoil_impulse": the water cannon's recoil (docs/model.md §2), a force
// along body x at the centre of mass; y, z and the torque are zero.
//
// Keys (units in the names):
//   peak_force_min_n, peak_force_max_n  peak force drawn uniformly per shot (N,
//                                       along body x; negative pushes backwards)
//   duration_s                          nominal length of one shot (s)
//   duration_jitter                     relative spread: duration = duration_s *
//                                       (1 + duration_jitter * U(-1, 1)), in [0, 0.5]
//   duration_max_s                      0 (default): every shot's nominal duration is
//                                       duration_s; else it is drawn uniformly in
//                                       [duration_s, duration_max_s] per shot, before the jitter
//   profile                             "rectangular" (default): F = peak on the window;
//                                       "half_sine": F = peak sin(pi (t - t_shot) / duration).
//                                       A half-sine with the same peak carries only
//                                       2/pi (~0.64) of the rectangular impulse
//                                       peak * duration: raise the peak by pi/2 to match.
//                                       "tabulated": a force curve from `curve_file`,
//                                       linear between its points (see below).
//                                       A comma-separated set ("rectangular,half_sine") draws
//                                       one of its members uniformly per shot ("tabulated"
//                                       only alone).
//   curve_file                          with profile "tabulated": a CSV file (relative to
//                                       the scenario) of `time_s,force_n` rows, time from 0
//                                       strictly increasing; '#' lines are comments. The
//                                       curve is scaled so that its force of largest
//                                       magnitude equals the drawn peak, and stretched in time by the drawn
//                                       duration jitter; duration_s is then the curve's own.
//   shots, shot_interval_s              a burst: shot k (0-based) lands at
//                                       shot_time_s + k * shot_interval_s, each with its
//                                       own peak and duration. shots = 0: no shot (a
//                                       warning with nothing behind it)
//   shots_max                           0 (default): `shots` shots per episode; else the
//                                       count is drawn uniformly in [shots, shots_max]
//                                       (integers) per episode
//   shot_interval_max_s                 0 (default): fixed spacing; else each gap between
//                                       consecutive shot starts is drawn uniformly in
//                                       [shot_interval_s, shot_interval_max_s]
//   nominal_probability                 0 (default): every episode draws its count and
//                                       durations from the ranges above; else that share
//                                       of episodes flies the nominal burst instead:
//                                       `shots` shots of `duration_s` (the peak still
//                                       drawn). A training can then see the long shots
//                                       and bursts it must survive without their
//                                       outnumbering the shot it flies most.
//
// Shots never overlap: shot_interval_s (the shortest gap) must be at least the
// longest shot, max(duration_s, duration_max_s) * (1 + duration_jitter), when
// an episode can have two shots or more.
//
// Per episode, reset() draws from the environment's stream, in this order:
// whether the episode is nominal (only with nominal_probability > 0), the shot count (only with shots_max > shots), then for each shot k its peak,
// its nominal duration (only with duration_max_s > duration_s), its duration
// jitter, its profile (only with a set of several) and, for k >= 1, the gap
// since shot k-1 (only with shot_interval_max_s > shot_interval_s). A key left
// at its default draws nothing, so the numbers of a configuration without the
// range keys are those it always had. State (host-owned, fixed size for the
// largest burst): [peak_n[kMaxShots], duration_s[kMaxShots],
// start_offset_s[kMaxShots] (from shot_time_s), profile[kMaxShots] (index into
// the set), shot_count]. reset() also writes the privileged facts: the burst's
// whole impulse along body x (the exact integral of every drawn shot's
// profile) and the first shot's duration; both 0 when the episode has no shot
// (shot_time_s not finite, or a drawn count of 0).
//
// step() writes the force AVERAGED over [time_s, time_s + dt_s): the exact
// integral of the profile over the overlap of that interval with each shot
// window, divided by dt_s, so the impulse delivered is exact for any step size.
// shot_time_s = +inf (or any non-finite value) means no shot this episode.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "force_curve.hpp"
#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"

namespace {

constexpr uint32_t kMaxShots = 20;
// peaks, durations, start offsets, profile indices, then the shot count
constexpr uint32_t kStateDoubles = 4 * kMaxShots + 1;
constexpr uint32_t kOffsetSlot = 2 * kMaxShots, kProfileSlot = 3 * kMaxShots, kCountSlot = 4 * kMaxShots;

const recoil_config_key kKeys[] = {
    {"peak_force_min_n", RECOIL_VALUE_NUMBER, -1050.0, "", -1.0e5, 1.0e5,
     "lower bound of the per-shot peak force along body x (N)"},
    {"peak_force_max_n", RECOIL_VALUE_NUMBER, -950.0, "", -1.0e5, 1.0e5,
     "upper bound of the per-shot peak force along body x (N)"},
    {"duration_s", RECOIL_VALUE_NUMBER, 0.01, "", 1.0e-5, 1.0, "nominal duration of one shot (s)"},
    {"duration_jitter", RECOIL_VALUE_NUMBER, 0.05, "", 0.0, 0.5,
     "relative duration spread: duration_s * (1 + jitter * U(-1,1))"},
    {"profile", RECOIL_VALUE_STRING, 0.0, "rectangular", 0.0, 0.0,
     "force shape over a shot: \"rectangular\", \"half_sine\" (impulse 2/pi of rectangular) or \"tabulated\"; "
     "a comma-separated set draws one per shot"},
    {"curve_file", RECOIL_VALUE_STRING, 0.0, "", 0.0, 0.0,
     "profile \"tabulated\": CSV of time_s,force_n (relative to the scenario), scaled to the drawn peak"},
    {"shots", RECOIL_VALUE_INTEGER, 1.0, "", 0.0, static_cast<double>(kMaxShots),
     "shots per episode (the fewest, with shots_max; 0: no shot)"},
    {"shot_interval_s", RECOIL_VALUE_NUMBER, 0.2, "", 1.0e-4, 10.0,
     "time between the starts of consecutive shots of a burst (s); the shortest, with shot_interval_max_s"},
    {"shots_max", RECOIL_VALUE_INTEGER, 0.0, "", 0.0, static_cast<double>(kMaxShots),
     "most shots per episode, the count drawn uniformly in [shots, shots_max]; 0: always `shots`"},
    {"shot_interval_max_s", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 10.0,
     "longest gap between shot starts, each drawn uniformly in [shot_interval_s, this] (s); 0: fixed"},
    {"duration_max_s", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 1.0,
     "longest nominal duration, drawn uniformly in [duration_s, this] per shot before the jitter (s); 0: fixed"},
    {"nominal_probability", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 1.0,
     "share of episodes flying `shots` shots of `duration_s` instead of drawing from shots_max and duration_max_s"},
};

enum class Profile { rectangular, half_sine, tabulated };

Profile parse_profile(const std::string& text, const std::string& whole) {
  if (text == "rectangular") return Profile::rectangular;
  if (text == "half_sine") return Profile::half_sine;
  if (text == "tabulated") return Profile::tabulated;
  throw std::invalid_argument("config key 'profile' = \"" + whole + "\": \"" + text +
                              "\" is not one of the allowed values \"rectangular\", \"half_sine\", \"tabulated\"");
}

// "rectangular" or a comma-separated set "rectangular,half_sine" (spaces
// around the names allowed), each name once; "tabulated" only alone.
std::vector<Profile> parse_profiles(const std::string& text) {
  std::vector<Profile> profiles;
  size_t begin = 0;
  while (true) {
    const size_t end = text.find(',', begin);
    std::string name = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    const size_t first = name.find_first_not_of(' '), last = name.find_last_not_of(' ');
    name = first == std::string::npos ? "" : name.substr(first, last - first + 1);
    const Profile profile = parse_profile(name, text);
    if (std::find(profiles.begin(), profiles.end(), profile) != profiles.end())
      throw std::invalid_argument("config key 'profile' = \"" + text + "\" names \"" + name + "\" twice");
    profiles.push_back(profile);
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  if (profiles.size() > 1 && std::find(profiles.begin(), profiles.end(), Profile::tabulated) != profiles.end())
    throw std::invalid_argument("config key 'profile' = \"" + text +
                                "\": \"tabulated\" cannot be drawn with other profiles (it has its own duration)");
  return profiles;
}

using recoil::plugins::ForceCurve;
using recoil::plugins::read_force_curve;

class RecoilImpulse {
 public:
  RecoilImpulse(const recoil::sdk::Config& config, const recoil_setup&)
      : peak_min_n_(recoil::plugins::checked_number(config, kKeys, "peak_force_min_n")),
        peak_max_n_(recoil::plugins::checked_number(config, kKeys, "peak_force_max_n")),
        duration_s_(recoil::plugins::checked_number(config, kKeys, "duration_s")),
        duration_jitter_(recoil::plugins::checked_number(config, kKeys, "duration_jitter")),
        profiles_(parse_profiles(config.text("profile"))),
        shots_(static_cast<uint32_t>(recoil::plugins::checked_integer(config, kKeys, "shots"))),
        shots_max_(static_cast<uint32_t>(recoil::plugins::checked_integer(config, kKeys, "shots_max"))),
        shot_interval_s_(recoil::plugins::checked_number(config, kKeys, "shot_interval_s")),
        shot_interval_max_s_(recoil::plugins::checked_number(config, kKeys, "shot_interval_max_s")),
        duration_max_s_(recoil::plugins::checked_number(config, kKeys, "duration_max_s")),
        nominal_probability_(recoil::plugins::checked_number(config, kKeys, "nominal_probability")) {
    if (profiles_.front() == Profile::tabulated) {
      curve_ = read_force_curve(config.text("curve_file"), config.base_dir());
      duration_s_ = curve_.duration_s();
    } else if (!config.text("curve_file").empty()) {
      throw std::invalid_argument("config key 'curve_file' is read only with profile \"tabulated\"");
    }
    if (peak_min_n_ > peak_max_n_)
      throw std::invalid_argument("config key 'peak_force_max_n' must be >= 'peak_force_min_n'");
    using recoil::plugins::number_text;
    if (shots_max_ != 0 && shots_max_ < shots_)
      throw std::invalid_argument("config key 'shots_max' = " + std::to_string(shots_max_) + " must be >= 'shots' = " +
                                  std::to_string(shots_) + " (or 0: always 'shots')");
    if (shot_interval_max_s_ != 0.0 && shot_interval_max_s_ < shot_interval_s_)
      throw std::invalid_argument("config key 'shot_interval_max_s' = " + number_text(shot_interval_max_s_) +
                                  " must be >= 'shot_interval_s' = " + number_text(shot_interval_s_) +
                                  " (or 0: fixed spacing)");
    if (duration_max_s_ != 0.0 && duration_max_s_ < duration_s_)
      throw std::invalid_argument("config key 'duration_max_s' = " + number_text(duration_max_s_) +
                                  " must be >= the nominal duration " + number_text(duration_s_) +
                                  (profiles_.front() == Profile::tabulated ? " (the curve's length)" : " ('duration_s')") +
                                  " (or 0: fixed duration)");
    // Shots of a burst must not overlap: a cannon fires one after the other.
    const double longest_shot_s = std::max(duration_s_, duration_max_s_) * (1.0 + duration_jitter_);
    if (std::max(shots_, shots_max_) > 1 && shot_interval_s_ < longest_shot_s)
      throw std::invalid_argument("config key 'shot_interval_s' = " + number_text(shot_interval_s_) +
                                  " is shorter than the longest shot max(duration_s, duration_max_s) * (1 + "
                                  "duration_jitter) = " +
                                  number_text(longest_shot_s));
    // No shot of any burst these settings draw ends later than this after the
    // first starts: the last offset is at most (shots - 1) gaps of the widest,
    // a shot at most longest_shot_s, and the margin (1e-9 s, 1e-9 of the
    // length) is far above the rounding of the sums that place the shots.
    const uint32_t most_shots = std::min(std::max(shots_, shots_max_), kMaxShots);
    const double widest_gap_s = std::max(shot_interval_s_, shot_interval_max_s_);
    const double burst_s = (most_shots > 1 ? (most_shots - 1) * widest_gap_s : 0.0) + longest_shot_s;
    burst_bound_s_ = burst_s * (1.0 + 1e-9) + 1e-9;
  }

  void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t row = env_index[i];
      uint64_t* rng = batch.rng + row;
      double* peak_n = batch.state + static_cast<size_t>(row) * kStateDoubles;
      double* duration_s = peak_n + kMaxShots;
      double* offset_s = peak_n + kOffsetSlot;
      double* profile = peak_n + kProfileSlot;
      std::fill(peak_n, peak_n + kStateDoubles, 0.0);
      // Extra numbers are drawn only for a range or set that is on (the order: header comment).
      const bool nominal = nominal_probability_ > 0.0 && recoil_rng_uniform(rng) < nominal_probability_;
      uint32_t count = shots_;
      if (shots_max_ > shots_ && !nominal)
        count = std::min(shots_max_, shots_ + static_cast<uint32_t>(recoil_rng_uniform(rng) * (shots_max_ - shots_ + 1)));
      peak_n[kCountSlot] = count;
      for (uint32_t shot = 0; shot < count; ++shot) {
        peak_n[shot] = recoil_rng_range(rng, peak_min_n_, peak_max_n_);
        const double nominal_s =
            duration_max_s_ > duration_s_ && !nominal ? recoil_rng_range(rng, duration_s_, duration_max_s_) : duration_s_;
        duration_s[shot] = nominal_s * (1.0 + duration_jitter_ * recoil_rng_range(rng, -1.0, 1.0));
        if (profiles_.size() > 1)
          profile[shot] = std::min<double>(profiles_.size() - 1,
                                           std::floor(recoil_rng_uniform(rng) * static_cast<double>(profiles_.size())));
        if (shot == 0)
          offset_s[shot] = 0.0;
        else if (shot_interval_max_s_ > shot_interval_s_)
          offset_s[shot] = offset_s[shot - 1] + recoil_rng_range(rng, shot_interval_s_, shot_interval_max_s_);
        else
          offset_s[shot] = shot * shot_interval_s_;  // as the fixed burst always computed it
      }
      const bool shoots = batch.shot_time_s && std::isfinite(batch.shot_time_s[row]) && count > 0;
      if (batch.shot_impulse_body_n_s) {
        double impulse_n_s = 0.0;
        for (uint32_t shot = 0; shoots && shot < count; ++shot)
          impulse_n_s += shot_impulse(profile_of(profile[shot]), peak_n[shot], duration_s[shot], 0.0, duration_s[shot]);
        double* impulse = batch.shot_impulse_body_n_s + 3 * static_cast<size_t>(row);
        impulse[0] = impulse_n_s;
        impulse[1] = impulse[2] = 0.0;
      }
      if (batch.shot_duration_s) batch.shot_duration_s[row] = shoots ? duration_s[0] : 0.0;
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
      // ±0 / dt is ±0 (dt > 0): almost every step has no shot and skips the division.
      force[0] = impulse_n_s == 0.0 ? impulse_n_s : impulse_n_s / batch.dt_s;
      force[1] = force[2] = 0.0;
      torque[0] = torque[1] = torque[2] = 0.0;
    }
  }

 private:
  // Impulse (N s) of the whole burst delivered during [begin_s, end_s).
  double impulse_in_interval(double begin_s, double end_s, double first_shot_s, const double* peak_n,
                             const double* duration_s) const {
    if (!std::isfinite(first_shot_s)) return 0.0;
    // Every shot starts at or after the first (offsets >= 0): before it,
    // nothing; after the longest burst, nothing either. Neither reads the
    // state, whose shot count and offsets are cache misses per environment.
    if (end_s <= first_shot_s || begin_s >= first_shot_s + burst_bound_s_) return 0.0;
    const double* offset_s = peak_n + kOffsetSlot;
    const double* profile = peak_n + kProfileSlot;
    const uint32_t count = static_cast<uint32_t>(peak_n[kCountSlot]);
    double impulse_n_s = 0.0;
    for (uint32_t shot = 0; shot < count && shot < kMaxShots; ++shot) {
      const double shot_start_s = first_shot_s + offset_s[shot];
      const double overlap_begin_s = std::max(begin_s, shot_start_s);
      const double overlap_end_s = std::min(end_s, shot_start_s + duration_s[shot]);
      if (overlap_end_s > overlap_begin_s)
        impulse_n_s += shot_impulse(profile_of(profile[shot]), peak_n[shot], duration_s[shot],
                                    overlap_begin_s - shot_start_s, overlap_end_s - shot_start_s);
    }
    return impulse_n_s;
  }

  // The profile a shot drew (index into the set, stored as a double in the state).
  Profile profile_of(double index) const {
    const size_t i = static_cast<size_t>(index);
    return profiles_[i < profiles_.size() ? i : 0];
  }

  // Integral of one shot's profile from `from_s` to `to_s` after its start.
  double shot_impulse(Profile shape, double peak_n, double duration_s, double from_s, double to_s) const {
    switch (shape) {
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
  std::vector<Profile> profiles_;  // one, or the set drawn from per shot
  ForceCurve curve_;               // profile "tabulated" only
  double burst_bound_s_ = 0.0;     // no shot ends later than this after the first starts
  uint32_t shots_;                 // per episode, the fewest
  uint32_t shots_max_;             // 0: always shots_
  double shot_interval_s_;         // the shortest gap between shot starts
  double shot_interval_max_s_;     // 0: fixed gap
  double duration_max_s_;          // 0: fixed nominal duration
  double nominal_probability_;     // share of episodes without the count and duration draws
};

}  // namespace

RECOIL_PLUGIN(RecoilImpulse, RECOIL_KIND_DISTURBANCE, "recoil_impulse", "1.0.0",
              "water-cannon recoil: force pulses along body x, exact impulse for any step", kKeys, kStateDoubles)
