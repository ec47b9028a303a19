// policy "position_hold": a classical cascaded position hold, the baseline a
// learnt policy has to beat. Reads only observation frame 0 (e_p, v, R row-major
// body→world, ω, o_t; it ignores o_t and the history) and writes normalised
// actions (f_a / max_collective_thrust_n, ω_ref x, y / max_body_rate_rad_s),
// clamped to [-1, 1].
//
//   a    = -kp ⊙ e_p - kd ⊙ v               desired acceleration, world (m/s²)
//   F    = m (a + g ẑ)                      desired thrust vector, world (N)
//   f_a  = F · z_B - m g                    collective without gravity compensation
//   z_d  = F / |F|, tilt from ẑ limited to max_tilt_rad
//   e    = Rᵀ (z_B × z_d)                   tilt error, body frame (sin of the angle)
//   ω_ref x,y = k_att e x,y                 (yaw is left to the host: ω_ref z = 0)
// Position loop defaults: ω_n = sqrt(2) rad/s, ζ ≈ 0.85 in x, y (critically damped
// in z, 1.5 rad/s), attitude loop 6 /s: ~4x faster than the position loop.
//
// Keys: position_gain_per_s2 (kp x,y), position_gain_z_per_s2 (kp z), 1/s²;
//       velocity_gain_per_s (kd x,y), velocity_gain_z_per_s (kd z), 1/s;
//       attitude_gain_per_s (k_att), 1/s; max_tilt_rad (rad). No state.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "recoil/checked_config.hpp"
#include "paired_math.hpp"
#include "recoil/sdk.hpp"
#include "vec3.hpp"

namespace {

const recoil_config_key kKeys[] = {
    {"position_gain_per_s2", RECOIL_VALUE_NUMBER, 2.0, "", 0.0, 100.0, "x, y position gain kp (m/s² per m)"},
    {"position_gain_z_per_s2", RECOIL_VALUE_NUMBER, 2.25, "", 0.0, 100.0, "z position gain kp (m/s² per m)"},
    {"velocity_gain_per_s", RECOIL_VALUE_NUMBER, 2.4, "", 0.0, 100.0, "x, y velocity gain kd (m/s² per m/s)"},
    {"velocity_gain_z_per_s", RECOIL_VALUE_NUMBER, 3.0, "", 0.0, 100.0, "z velocity gain kd (m/s² per m/s)"},
    {"attitude_gain_per_s", RECOIL_VALUE_NUMBER, 6.0, "", 0.0, 100.0, "tilt error to body rate (rad/s per rad)"},
    {"max_tilt_rad", RECOIL_VALUE_NUMBER, 0.6, "", 0.0, 1.5, "largest commanded tilt from vertical (rad)"},
};

using recoil::plugins::cross;
using recoil::plugins::dot;
using recoil::plugins::Vec3;

// Offsets in an observation frame (plugin_abi.h).
constexpr uint32_t kPositionErrorOffset = 0;
constexpr uint32_t kVelocityOffset = 3;
constexpr uint32_t kAttitudeOffset = 6;  // R, row-major, body to world

class PositionHold {
 public:
  // Per-environment arithmetic with no state: safe to run on disjoint ranges at once.
  static constexpr uint32_t kFlags = RECOIL_FLAG_PARALLEL_POLICY;

  PositionHold(const recoil::sdk::Config& config, const recoil_setup& setup)
      : position_gain_per_s2_{checked("position_gain_per_s2", config), checked("position_gain_per_s2", config),
                              checked("position_gain_z_per_s2", config)},
        velocity_gain_per_s_{checked("velocity_gain_per_s", config), checked("velocity_gain_per_s", config),
                             checked("velocity_gain_z_per_s", config)},
        attitude_gain_per_s_(checked("attitude_gain_per_s", config)),
        max_tilt_rad_(checked("max_tilt_rad", config)),
        sin_max_tilt_(std::sin(max_tilt_rad_)),
        cos_max_tilt_(std::cos(max_tilt_rad_)),
        mass_kg_(recoil::plugins::positive_setup_value(setup.mass_kg, "mass_kg")),
        gravity_m_s2_(recoil::plugins::positive_setup_value(setup.gravity_m_s2, "gravity_m_s2")),
        max_collective_thrust_n_(
            recoil::plugins::positive_setup_value(setup.max_collective_thrust_n, "max_collective_thrust_n")),
        max_body_rate_rad_s_(recoil::plugins::positive_setup_value(setup.max_body_rate_rad_s, "max_body_rate_rad_s")) {
    if (setup.observation_size < RECOIL_OBS_FRAME_SIZE)
      throw std::invalid_argument("setup.observation_size must hold at least one 19-value frame");
    if (setup.action_size != RECOIL_ACTION_SIZE) throw std::invalid_argument("setup.action_size must be 3");
  }

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  // In blocks of rows, one stage of the law at a time, and the divisions and
  // square roots of a stage over the whole block at once (paired_math.hpp):
  // each row's law was one chain of square roots and divisions that kept the
  // processor from overlapping rows (~19 ns per row in `recoil bench`
  // before). Every row's arithmetic is unchanged, bit for bit.
  void step(const recoil_batch& batch) const {
    constexpr uint32_t kBlock = 32;
    Vec3 thrust_vector_n[kBlock], desired_body_z[kBlock];
    double horizontal_n[kBlock], inverse_norm[kBlock], collective[kBlock], rate[2 * kBlock];
    for (uint32_t first = 0; first < batch.count; first += kBlock) {
      const uint32_t rows = std::min(kBlock, batch.count - first);
      auto frame = [&](uint32_t i) { return batch.observation + static_cast<size_t>(first + i) * batch.observation_size; };
      for (uint32_t i = 0; i < rows; ++i) thrust_vector_n[i] = thrust_vector(frame(i), collective[i]);
      // The desired thrust direction (tilt_limited_direction(), in stages).
      for (uint32_t i = 0; i < rows; ++i) {
        const Vec3& f = thrust_vector_n[i];
        horizontal_n[i] = f[0] * f[0] + f[1] * f[1];
      }
      recoil::plugins::square_root_all(horizontal_n, rows);
      for (uint32_t i = 0; i < rows; ++i) {
        const Vec3& f = thrust_vector_n[i];
        inverse_norm[i] = horizontal_n[i] * horizontal_n[i] + f[2] * f[2];
      }
      recoil::plugins::square_root_all(inverse_norm, rows);
      recoil::plugins::reciprocal_all(inverse_norm, rows);
      for (uint32_t i = 0; i < rows; ++i)
        desired_body_z[i] = tilt_limited_direction(thrust_vector_n[i], horizontal_n[i], inverse_norm[i]);
      for (uint32_t i = 0; i < rows; ++i) {
        const std::array<double, 2> w = body_rates(frame(i), desired_body_z[i]);
        rate[2 * i] = w[0];
        rate[2 * i + 1] = w[1];
      }
      recoil::plugins::divide_all(collective, rows, max_collective_thrust_n_);
      recoil::plugins::divide_all(rate, 2 * static_cast<size_t>(rows), max_body_rate_rad_s_);
      for (uint32_t i = 0; i < rows; ++i) {
        float* action = batch.action + static_cast<size_t>(first + i) * RECOIL_ACTION_SIZE;
        action[0] = static_cast<float>(recoil::sdk::clamp(collective[i], -1.0, 1.0));
        action[1] = static_cast<float>(recoil::sdk::clamp(rate[2 * i], -1.0, 1.0));
        action[2] = static_cast<float>(recoil::sdk::clamp(rate[2 * i + 1], -1.0, 1.0));
      }
    }
  }

 private:
  // R, body to world, row-major, from an observation frame.
  static std::array<double, 9> attitude(const float* frame) {
    std::array<double, 9> r;
    for (int i = 0; i < 9; ++i) r[i] = frame[kAttitudeOffset + i];
    return r;
  }

  // The desired thrust vector F (world, N), and the collective f_a = F · z_B − m g.
  Vec3 thrust_vector(const float* frame, double& collective_thrust_n) const {
    const std::array<double, 9> r = attitude(frame);
    const Vec3 body_z = {r[2], r[5], r[8]};
    Vec3 thrust_vector_n;
    for (int axis = 0; axis < 3; ++axis) {
      const double acceleration_m_s2 = -position_gain_per_s2_[axis] * frame[kPositionErrorOffset + axis] -
                                       velocity_gain_per_s_[axis] * frame[kVelocityOffset + axis];
      thrust_vector_n[axis] = mass_kg_ * (acceleration_m_s2 + (axis == 2 ? gravity_m_s2_ : 0.0));
    }
    collective_thrust_n = dot(thrust_vector_n, body_z) - mass_kg_ * gravity_m_s2_;
    return thrust_vector_n;
  }

  // ω_ref x, y (rad/s) turning body z toward desired_body_z.
  std::array<double, 2> body_rates(const float* frame, const Vec3& desired_body_z) const {
    const std::array<double, 9> r = attitude(frame);
    const Vec3 body_z = {r[2], r[5], r[8]};
    Vec3 tilt_error_world = cross(body_z, desired_body_z);
    // Past 90° of error sin falls again; command the full unit error instead.
    if (dot(body_z, desired_body_z) < 0.0) {
      const double error_sin = std::sqrt(dot(tilt_error_world, tilt_error_world));
      if (error_sin > 0.0)
        for (double& component : tilt_error_world) component /= error_sin;
      else
        tilt_error_world = {r[0], r[3], r[6]};  // upside down: roll about body x
    }
    // Rᵀ v: the columns of R dotted with v.
    const double tilt_error_body_x =
        r[0] * tilt_error_world[0] + r[3] * tilt_error_world[1] + r[6] * tilt_error_world[2];
    const double tilt_error_body_y =
        r[1] * tilt_error_world[0] + r[4] * tilt_error_world[1] + r[7] * tilt_error_world[2];
    return {attitude_gain_per_s_ * tilt_error_body_x, attitude_gain_per_s_ * tilt_error_body_y};
  }

  // Unit vector along the desired thrust, leaning at most max_tilt_rad from
  // vertical. When the desired thrust points down (a free fall is asked for)
  // or vanishes, staying upright is the safe choice for the tilt. No trig per
  // step (it was ~40 % of this policy's cost in the hot loop): the tilt is
  // within the limit iff h cos θ_max <= F_z sin θ_max (F_z > 0, θ_max < π/2),
  // and then the direction is F / |F|; past it, the limit's (sin, cos).
  // horizontal_n = |(F_x, F_y)| and inverse_norm = 1 / sqrt(horizontal_n² + F_z²),
  // as computed for the block in step().
  Vec3 tilt_limited_direction(const Vec3& thrust_vector_n, double horizontal_n, double inverse_norm) const {
    if (thrust_vector_n[2] <= 0.0 || horizontal_n == 0.0) return {0.0, 0.0, 1.0};
    if (horizontal_n * cos_max_tilt_ <= thrust_vector_n[2] * sin_max_tilt_)
      return {thrust_vector_n[0] * inverse_norm, thrust_vector_n[1] * inverse_norm, thrust_vector_n[2] * inverse_norm};
    const double horizontal_scale = sin_max_tilt_ / horizontal_n;
    return {thrust_vector_n[0] * horizontal_scale, thrust_vector_n[1] * horizontal_scale, cos_max_tilt_};
  }

  static double checked(const char* key, const recoil::sdk::Config& config) {
    return recoil::plugins::checked_number(config, kKeys, key);
  }

  Vec3 position_gain_per_s2_;
  Vec3 velocity_gain_per_s_;
  double attitude_gain_per_s_;
  double max_tilt_rad_;
  double sin_max_tilt_, cos_max_tilt_;  // of max_tilt_rad_, once
  double mass_kg_;
  double gravity_m_s2_;
  double max_collective_thrust_n_;
  double max_body_rate_rad_s_;
};

}  // namespace

RECOIL_PLUGIN(PositionHold, RECOIL_KIND_POLICY, "position_hold", "1.0.0",
              "cascaded classical position hold (baseline), ignores the trigger", kKeys, 0)
