#include "recoil/core/task.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "recoil/plugin_abi.h"

namespace recoil {

namespace {

// Past these the integration has run away, whatever the controller meant.
constexpr double kRunawayPosition_m = 1e4;
constexpr double kRunawaySpeed_m_s = 1e3;
constexpr double kRunawayRate_rad_s = 1e4;

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm3(const double* v) { return std::sqrt(dot3(v, v)); }

}  // namespace

const char* episode_end_name(EpisodeEnd end) {
  switch (end) {
    case EpisodeEnd::running: return "running";
    case EpisodeEnd::time_limit: return "time_limit";
    case EpisodeEnd::crashed: return "crashed";
    case EpisodeEnd::diverged: return "diverged";
  }
  return "unknown";
}

EpisodeEnd episode_end(const double* p, const double* v, const double* w, uint32_t steps_done, uint32_t episode_steps,
                       const RewardParams& reward) {
  // Well inside every bound the square roots cannot change the outcome: with
  // s < 0.98 b², sqrt(s) < b however it rounds. NaN fails every test here.
  const double error_m2 = dot3(p, p), speed2 = dot3(v, v), rate2 = dot3(w, w);
  constexpr double kMargin = 0.98;
  const double error_bound_m = std::min(reward.max_error_m, kRunawayPosition_m);
  if (error_m2 < kMargin * error_bound_m * error_bound_m && speed2 < kMargin * kRunawaySpeed_m_s * kRunawaySpeed_m_s &&
      rate2 < kMargin * kRunawayRate_rad_s * kRunawayRate_rad_s)
    return steps_done >= episode_steps ? EpisodeEnd::time_limit : EpisodeEnd::running;
  const double error_m = std::sqrt(error_m2), speed = std::sqrt(speed2), rate = std::sqrt(rate2);
  if (!std::isfinite(error_m) || !std::isfinite(speed) || !std::isfinite(rate) || error_m > kRunawayPosition_m ||
      speed > kRunawaySpeed_m_s || rate > kRunawayRate_rad_s)
    return EpisodeEnd::diverged;
  if (error_m >= reward.max_error_m) return EpisodeEnd::crashed;
  if (steps_done >= episode_steps) return EpisodeEnd::time_limit;
  return EpisodeEnd::running;
}

std::string divergence_detail(const double* p, const double* v, const double* w) {
  std::ostringstream m;
  m << "|e_p| = " << norm3(p) << " m, |v| = " << norm3(v) << " m/s, |w| = " << norm3(w) << " rad/s";
  return m.str();
}

double step_reward(EpisodeEnd end, const double* p, const float* a, const double* q_wxyz, double time_from_shot_s,
                   double policy_dt_s, const RewardParams& reward, const AimParams& aim) {
  if (end == EpisodeEnd::crashed || end == EpisodeEnd::diverged) return -reward.crash_penalty;
  double r_e = 1.0;
  for (int k = 0; k < 3; ++k) r_e *= std::max(0.0, 1.0 - reward.alpha_per_m * std::abs(p[k]));
  r_e *= r_e;
  const double effort = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  double r = r_e - reward.effort_weight * effort;
  if (reward.squared_error_weight_per_m2 > 0) {
    const double squared_m2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    const double cap_m = reward.squared_error_cap_m;
    r -= reward.squared_error_weight_per_m2 * (cap_m > 0 ? std::min(squared_m2, cap_m * cap_m) : squared_m2);
  }
  if (reward.aim_weight > 0) r += aim_reward(reward, aim, q_wxyz, time_from_shot_s, policy_dt_s);
  return r;
}

std::array<double, 3> body_x_in_world(const double* q_wxyz) {
  const double w = q_wxyz[0], x = q_wxyz[1], y = q_wxyz[2], z = q_wxyz[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};  // first column of R
}

double aim_reward(const RewardParams& reward, const AimParams& aim, const double* q_wxyz, double time_from_shot_s,
                  double policy_dt_s) {
  if (!(std::abs(time_from_shot_s) <= std::max(reward.aim_window_s, 0.5 * policy_dt_s))) return 0;  // also no shot (inf)
  const std::array<double, 3> b = body_x_in_world(q_wxyz);
  const double norm = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  const double cosine = (b[0] * aim.direction[0] + b[1] * aim.direction[1] + b[2] * aim.direction[2]) / norm;
  const double angle_rad = std::acos(std::clamp(cosine, -1.0, 1.0));
  const double relative = angle_rad / reward.aim_scale_rad;
  const double shaped = reward.aim_exponent == 1.0 ? relative : std::pow(relative, reward.aim_exponent);
  return reward.aim_weight * std::max(0.0, 1.0 - shaped);
}

}  // namespace recoil
