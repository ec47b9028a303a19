// policy "anticipating_hold": position_hold plus a feed-forward manoeuvre that
// the warning starts. It reads only what a learnt policy sees: observation
// frame 0 (e_p, v, R row-major body→world, ω, o_t) and its own per-environment
// state; never the episode's shot times or force.
//
// Timing. The warning opens at the first step whose o_t exceeds
// warning_threshold after a step at or below it; the shot is announced for
// lead_time_s (T_t, from the setup) later. τ = T_t - (time since that step)
// is the time left until the announced shot.
//
// Law. With PD(e_p, v) = -kp ⊙ e_p - kd ⊙ v (position_hold's desired
// acceleration, world) and d the horizontal unit vector along body x (the
// cannon; the recoil pushes along -x_B):
//   accelerate   T_a < τ ≤ T_s:          a = s · PD_xy + a_ff d,  PD_z
//   level        -T_l < τ ≤ T_a:         a = (0, 0, PD_z)      (tilt → level)
//   otherwise:                           a = PD
// with a_ff = pre_acceleration_m_s2, T_s = start_before_shot_s (clipped by the
// warning: the manoeuvre cannot start before the warning opens),
// T_a = accelerate_until_before_shot_s (negative: the push goes on past the
// announced shot), T_l = level_until_after_shot_s (the level phase is empty
// when -T_l ≥ T_a), s = feedback_during_manoeuvre. Then a goes through
// position_hold's thrust-vector law (plugins/common/thrust_vector_law.hpp).
// The forward push builds the velocity the kick takes away (Δv ≈ J/m); the
// level phase turns the thrust back to vertical so that the cannon (body x)
// points level when the shot leaves, keeping the velocity already gained.
//
// Keys: position_hold's six, plus the five above (bounds in kKeys).
// State per environment: [0] time since the warning opened (s, < 0: none yet),
// [1] the previous o_t.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"
#include "thrust_vector_law.hpp"
#include "vec3.hpp"

namespace {

const recoil_config_key kKeys[] = {
    {"position_gain_per_s2", RECOIL_VALUE_NUMBER, 2.0, "", 0.0, 100.0, "x, y position gain kp (m/s² per m)"},
    {"position_gain_z_per_s2", RECOIL_VALUE_NUMBER, 2.25, "", 0.0, 100.0, "z position gain kp (m/s² per m)"},
    {"velocity_gain_per_s", RECOIL_VALUE_NUMBER, 2.4, "", 0.0, 100.0, "x, y velocity gain kd (m/s² per m/s)"},
    {"velocity_gain_z_per_s", RECOIL_VALUE_NUMBER, 3.0, "", 0.0, 100.0, "z velocity gain kd (m/s² per m/s)"},
    {"attitude_gain_per_s", RECOIL_VALUE_NUMBER, 6.0, "", 0.0, 100.0, "tilt error to body rate (rad/s per rad)"},
    {"max_tilt_rad", RECOIL_VALUE_NUMBER, 0.6, "", 0.0, 1.5, "largest commanded tilt from vertical (rad)"},
    {"pre_acceleration_m_s2", RECOIL_VALUE_NUMBER, 4.0, "", 0.0, 20.0,
     "feed-forward acceleration along body x, horizontal, while accelerating (m/s²)"},
    {"start_before_shot_s", RECOIL_VALUE_NUMBER, 0.5, "", 0.0, 5.0,
     "the push starts this long before the announced shot, not before the warning (s)"},
    {"accelerate_until_before_shot_s", RECOIL_VALUE_NUMBER, 0.0, "", -1.0, 5.0,
     "the push ends this long before the announced shot; negative: after it (s)"},
    {"level_until_after_shot_s", RECOIL_VALUE_NUMBER, -1.0, "", -5.0, 1.0,
     "after the push, hold the thrust vertical until this long after the announced shot (s)"},
    {"feedback_during_manoeuvre", RECOIL_VALUE_NUMBER, 1.0, "", 0.0, 1.0,
     "scale of the x, y position feedback while pushing (1: full)"},
    {"warning_threshold", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 0.999,
     "the warning opens when o_t rises above this"},
};

using recoil::plugins::Vec3;

constexpr uint32_t kPositionErrorOffset = 0;
constexpr uint32_t kVelocityOffset = 3;
constexpr uint32_t kAttitudeOffset = 6;
constexpr uint32_t kTriggerOffset = 18;
constexpr uint32_t kStateDoubles = 2;

class AnticipatingHold {
 public:
  static constexpr uint32_t kFlags = RECOIL_FLAG_PARALLEL_POLICY;

  AnticipatingHold(const recoil::sdk::Config& config, const recoil_setup& setup)
      : position_gain_per_s2_{checked("position_gain_per_s2", config), checked("position_gain_per_s2", config),
                              checked("position_gain_z_per_s2", config)},
        velocity_gain_per_s_{checked("velocity_gain_per_s", config), checked("velocity_gain_per_s", config),
                             checked("velocity_gain_z_per_s", config)},
        attitude_gain_per_s_(checked("attitude_gain_per_s", config)),
        max_tilt_rad_(checked("max_tilt_rad", config)),
        pre_acceleration_m_s2_(checked("pre_acceleration_m_s2", config)),
        start_before_shot_s_(checked("start_before_shot_s", config)),
        accelerate_until_before_shot_s_(checked("accelerate_until_before_shot_s", config)),
        level_until_after_shot_s_(checked("level_until_after_shot_s", config)),
        feedback_during_manoeuvre_(checked("feedback_during_manoeuvre", config)),
        warning_threshold_(checked("warning_threshold", config)),
        mass_kg_(recoil::plugins::positive_setup_value(setup.mass_kg, "mass_kg")),
        gravity_m_s2_(recoil::plugins::positive_setup_value(setup.gravity_m_s2, "gravity_m_s2")),
        lead_time_s_(recoil::plugins::positive_setup_value(setup.lead_time_s, "lead_time_s")),
        policy_dt_s_(recoil::plugins::positive_setup_value(setup.policy_dt_s, "policy_dt_s")),
        max_collective_thrust_n_(
            recoil::plugins::positive_setup_value(setup.max_collective_thrust_n, "max_collective_thrust_n")),
        max_body_rate_rad_s_(recoil::plugins::positive_setup_value(setup.max_body_rate_rad_s, "max_body_rate_rad_s")) {
    if (setup.observation_size < RECOIL_OBS_FRAME_SIZE)
      throw std::invalid_argument("setup.observation_size must hold at least one 19-value frame");
    if (setup.action_size != RECOIL_ACTION_SIZE) throw std::invalid_argument("setup.action_size must be 3");
    if (!(accelerate_until_before_shot_s_ < start_before_shot_s_))
      throw std::invalid_argument("accelerate_until_before_shot_s (" + std::to_string(accelerate_until_before_shot_s_) +
                                  ") must be less than start_before_shot_s (" + std::to_string(start_before_shot_s_) +
                                  "): the push would never run");
  }

  void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n) const {
    for (uint32_t i = 0; i < n; ++i) {
      double* state = batch.state + static_cast<size_t>(env_index[i]) * kStateDoubles;
      state[0] = -1.0;
      state[1] = 0.0;
    }
  }

  void step(const recoil_batch& batch) const {
    for (uint32_t row = 0; row < batch.count; ++row) {
      const float* frame = batch.observation + static_cast<size_t>(row) * batch.observation_size;
      double* state = batch.state + static_cast<size_t>(row) * kStateDoubles;
      const double trigger = frame[kTriggerOffset];
      if (trigger > warning_threshold_ && !(state[1] > warning_threshold_))
        state[0] = 0.0;  // the warning opens at this step
      else if (state[0] >= 0.0)
        state[0] += policy_dt_s_;
      state[1] = trigger;

      std::array<double, 9> r;
      for (int i = 0; i < 9; ++i) r[i] = frame[kAttitudeOffset + i];
      Vec3 acceleration_m_s2;
      for (int axis = 0; axis < 3; ++axis)
        acceleration_m_s2[axis] = -position_gain_per_s2_[axis] * frame[kPositionErrorOffset + axis] -
                                  velocity_gain_per_s_[axis] * frame[kVelocityOffset + axis];
      if (state[0] >= 0.0) {
        const double to_shot_s = lead_time_s_ - state[0];
        if (to_shot_s <= start_before_shot_s_ && to_shot_s > accelerate_until_before_shot_s_) {
          // Forward along the cannon, horizontal; +x world if body x is vertical.
          double dx = r[0], dy = r[3];
          const double norm = std::hypot(dx, dy);
          if (norm > 1e-6) {
            dx /= norm;
            dy /= norm;
          } else {
            dx = 1.0;
            dy = 0.0;
          }
          acceleration_m_s2[0] = feedback_during_manoeuvre_ * acceleration_m_s2[0] + pre_acceleration_m_s2_ * dx;
          acceleration_m_s2[1] = feedback_during_manoeuvre_ * acceleration_m_s2[1] + pre_acceleration_m_s2_ * dy;
        } else if (to_shot_s <= accelerate_until_before_shot_s_ && to_shot_s > -level_until_after_shot_s_) {
          acceleration_m_s2[0] = acceleration_m_s2[1] = 0.0;
        }
      }
      const auto a = recoil::plugins::thrust_vector_action(r, acceleration_m_s2, mass_kg_, gravity_m_s2_,
                                                           max_tilt_rad_, attitude_gain_per_s_);
      float* action = batch.action + static_cast<size_t>(row) * RECOIL_ACTION_SIZE;
      action[0] = static_cast<float>(recoil::sdk::clamp(a.collective_thrust_n / max_collective_thrust_n_, -1.0, 1.0));
      action[1] = static_cast<float>(recoil::sdk::clamp(a.body_rate_rad_s[0] / max_body_rate_rad_s_, -1.0, 1.0));
      action[2] = static_cast<float>(recoil::sdk::clamp(a.body_rate_rad_s[1] / max_body_rate_rad_s_, -1.0, 1.0));
    }
  }

 private:
  static double checked(const char* key, const recoil::sdk::Config& config) {
    return recoil::plugins::checked_number(config, kKeys, key);
  }

  Vec3 position_gain_per_s2_;
  Vec3 velocity_gain_per_s_;
  double attitude_gain_per_s_;
  double max_tilt_rad_;
  double pre_acceleration_m_s2_;
  double start_before_shot_s_;
  double accelerate_until_before_shot_s_;
  double level_until_after_shot_s_;
  double feedback_during_manoeuvre_;
  double warning_threshold_;
  double mass_kg_;
  double gravity_m_s2_;
  double lead_time_s_;
  double policy_dt_s_;
  double max_collective_thrust_n_;
  double max_body_rate_rad_s_;
};

}  // namespace

RECOIL_PLUGIN(AnticipatingHold, RECOIL_KIND_POLICY, "anticipating_hold", "1.0.0",
              "position_hold plus a warning-started forward push and level-off (trigger-aware, no privileged facts)",
              kKeys, kStateDoubles)
