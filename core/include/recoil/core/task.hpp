// The task an airframe is flown for (docs/model.md §4): when an episode ends
// and what each policy step earns. Kept apart from the hot loop
// (simulation/vec_env.cpp), which calls these once per environment and step.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "recoil/core/scenario.hpp"

namespace recoil {

enum class EpisodeEnd : uint8_t { running = 0, time_limit = 1, crashed = 2, diverged = 3 };
const char* episode_end_name(EpisodeEnd end);

// Why the episode ends after the step that left the airframe at position_m
// (relative to the set point), velocity_m_s (world) and body_rate_rad_s
// (body), `steps_done` steps into an episode of `episode_steps`: diverged
// (non-finite or runaway state), crashed (‖e_p‖ ≥ reward.max_error_m, "lost"
// in reports), time_limit, or running.
EpisodeEnd episode_end(const double* position_m, const double* velocity_m_s, const double* body_rate_rad_s,
                       uint32_t steps_done, uint32_t episode_steps, const RewardParams& reward);
// What ran away, for a diverged episode's report (built only then).
std::string divergence_detail(const double* position_m, const double* velocity_m_s, const double* body_rate_rad_s);

// The reward of a step that ended with `end`: −reward.crash_penalty for a
// crashed or diverged step; else r_e − k_u ‖a‖² (r_e = Π_j max(0, 1 − α|e_j|)²
// over the axes, a the normalised action), plus the aim term when
// reward.aim_weight > 0. time_from_shot_s = t − t_shot (inf: no shot).
double step_reward(EpisodeEnd end, const double* position_m, const float* action, const double* attitude_wxyz,
                   double time_from_shot_s, double policy_dt_s, const RewardParams& reward, const AimParams& aim);

// Body x (the cannon's axis) in the world frame, from a body → world quaternion.
std::array<double, 3> body_x_in_world(const double* q_wxyz);
// The reward's aim term (docs/model.md §4):
// reward.aim_weight · max(0, 1 − (θ / reward.aim_scale_rad)^reward.aim_exponent),
// θ the angle between body x and aim.direction, on a step that ends within
// max(reward.aim_window_s, policy_dt_s / 2) of the shot (time_from_shot_s = t − t_shot); else 0.
double aim_reward(const RewardParams& reward, const AimParams& aim, const double* q_wxyz, double time_from_shot_s,
                  double policy_dt_s);

}  // namespace recoil
