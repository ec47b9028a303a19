// controller "rate_pid": PX4-shaped body-rate loop for the airframe in
// recoil_setup (mass, inertia, rotor positions and spins, c_f, c_q, max rotor speed).
//
// Input command = (f_a N, without gravity compensation; ω_ref x, y, z rad/s body).
//   e       = ω_ref - ω
//   α       = Kp ⊙ e + Ki ⊙ ∫e dt - Kd ⊙ dω/dt      (angular acceleration, rad/s²)
//   τ       = J ⊙ α + ω × (J ω)                     (cancels the gyroscopic term)
//   thrust  = f_a + m g                             (gravity compensation along body z)
// The derivative acts on the measured rate, not on the error, so a step in
// ω_ref gives no kick. Gains are angular acceleration per unit of error and are
// multiplied by the inertia, so they carry over to another airframe.
// Rotor thrusts (one per rotor of the setup, 4 to 8): recoil::Mixer, built from
// the rotor geometry, thrusts_from_wrench with saturation that keeps
// roll/pitch first, collective second, yaw last (thrust_allocation.hpp); rotor
// speed Ω = sqrt(f / c_f) in [0, max_rotor_speed]. Attitude is not used.
//
// Anti-windup: |∫e| <= integral_limit_rad per axis, and integration stops on an
// axis whose torque the rotors could not deliver in this step (roll/pitch when
// scaled down, yaw when its torque was reduced).
//
// Keys (defaults tuned for the 3.1 kg frame at physics_dt_s = 10 ms; a 1 rad/s
// roll-rate step settles within 5 % in 0.10 s with ~3 % overshoot):
//   kp_xy_per_s, kp_z_per_s      proportional gain, 1/s (kp * physics_dt_s must be < 1)
//   ki_xy_per_s2, ki_z_per_s2    integral gain, 1/s²
//   kd_xy, kd_z                  derivative gain on measured rate, dimensionless
//   integral_limit_rad           bound of each integrator, rad
// State per environment: [∫e x, y, z (rad), previous ω x, y, z (rad/s), previous ω valid (0/1)].
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "recoil/checked_config.hpp"
#include "recoil/mixer.hpp"
#include "recoil/sdk.hpp"
#include "paired_math.hpp"
#include "thrust_allocation.hpp"
#include "vec3.hpp"

namespace {

constexpr uint32_t kStateDoubles = 7;
constexpr uint32_t kIntegralOffset = 0;
constexpr uint32_t kPreviousRateOffset = 3;
constexpr uint32_t kPreviousRateValidOffset = 6;

const recoil_config_key kKeys[] = {
    {"kp_xy_per_s", RECOIL_VALUE_NUMBER, 25.0, "", 0.0, 1000.0, "roll/pitch rate P gain (rad/s² per rad/s)"},
    {"kp_z_per_s", RECOIL_VALUE_NUMBER, 15.0, "", 0.0, 1000.0, "yaw rate P gain (rad/s² per rad/s)"},
    {"ki_xy_per_s2", RECOIL_VALUE_NUMBER, 20.0, "", 0.0, 1.0e4, "roll/pitch rate I gain (rad/s² per rad)"},
    {"ki_z_per_s2", RECOIL_VALUE_NUMBER, 10.0, "", 0.0, 1.0e4, "yaw rate I gain (rad/s² per rad)"},
    {"kd_xy", RECOIL_VALUE_NUMBER, 0.02, "", 0.0, 0.9, "roll/pitch D gain on measured rate (dimensionless)"},
    {"kd_z", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 0.9, "yaw D gain on measured rate (dimensionless)"},
    {"integral_limit_rad", RECOIL_VALUE_NUMBER, 0.5, "", 0.0, 10.0, "bound of each rate-error integrator (rad)"},
};

using recoil::plugins::cross;
using recoil::plugins::divide;
using recoil::plugins::DoublePair;
using recoil::plugins::square_root;
using recoil::plugins::Vec3;

class RatePid {
 public:
  RatePid(const recoil::sdk::Config& config, const recoil_setup& setup)
      : mass_kg_(recoil::plugins::positive_setup_value(setup.mass_kg, "mass_kg")),
        inertia_kg_m2_{recoil::plugins::positive_setup_value(setup.inertia_kg_m2[0], "inertia_kg_m2[0]"),
                       recoil::plugins::positive_setup_value(setup.inertia_kg_m2[1], "inertia_kg_m2[1]"),
                       recoil::plugins::positive_setup_value(setup.inertia_kg_m2[2], "inertia_kg_m2[2]")},
        gravity_m_s2_(setup.gravity_m_s2),
        thrust_coefficient_(recoil::plugins::positive_setup_value(setup.thrust_coefficient, "thrust_coefficient")),
        max_rotor_speed_rad_s_(
            recoil::plugins::positive_setup_value(setup.max_rotor_speed_rad_s, "max_rotor_speed_rad_s")),
        max_rotor_thrust_n_(thrust_coefficient_ * max_rotor_speed_rad_s_ * max_rotor_speed_rad_s_),
        mixer_(setup.rotor_position_m, setup.rotor_spin, setup.rotor_count,
               recoil::plugins::positive_setup_value(setup.yaw_torque_per_thrust_m, "yaw_torque_per_thrust_m")),
        kp_per_s_{checked("kp_xy_per_s", config), checked("kp_xy_per_s", config), checked("kp_z_per_s", config)},
        ki_per_s2_{checked("ki_xy_per_s2", config), checked("ki_xy_per_s2", config), checked("ki_z_per_s2", config)},
        kd_{checked("kd_xy", config), checked("kd_xy", config), checked("kd_z", config)},
        integral_limit_rad_(checked("integral_limit_rad", config)) {
    if (!(std::isfinite(gravity_m_s2_) && gravity_m_s2_ >= 0.0))
      throw std::invalid_argument("setup.gravity_m_s2 must be finite and >= 0");
    const double physics_dt_s = recoil::plugins::positive_setup_value(setup.physics_dt_s, "physics_dt_s");
    // The discrete loop ω+ = ω + dt Kp e has its pole at 1 - Kp dt: past 1 it rings.
    for (const char* key : {"kp_xy_per_s", "kp_z_per_s"})
      if (config.number(key) * physics_dt_s >= 1.0)
        throw std::invalid_argument(std::string("config key '") + key + "' times setup.physics_dt_s = " +
                                    recoil::plugins::number_text(config.number(key) * physics_dt_s) +
                                    " must be < 1 for a stable discrete rate loop");
    if (mass_kg_ * gravity_m_s2_ > mixer_.rotor_count() * max_rotor_thrust_n_)
      throw std::invalid_argument("setup: weight m g exceeds the rotors' total thrust N c_f max_rotor_speed²");
  }

  void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
      double* state = batch.state + static_cast<size_t>(env_index[i]) * kStateDoubles;
      for (uint32_t k = 0; k < kStateDoubles; ++k) state[k] = 0.0;
    }
  }

  // In blocks of rows, one stage of the law at a time (rate change, torque,
  // allocation, integrators, rotor speeds): each row's law is a chain of
  // divisions and a square root that kept the processor from overlapping
  // rows; in short loops of independent rows it does (this plugin took ~30 ns
  // per row in `recoil bench` before, ~18 after). Every row's arithmetic is
  // unchanged, bit for bit.
  void step(const recoil_batch& batch) const {
    if (!(batch.dt_s > 0.0)) throw std::invalid_argument("batch.dt_s must be > 0");
    if (batch.rotor_count != mixer_.rotor_count())
      throw std::invalid_argument("batch.rotor_count differs from setup.rotor_count");
    const double dt_s = batch.dt_s;
    const uint32_t rotors = mixer_.rotor_count();
    constexpr uint32_t kBlock = 32;
    Vec3 rate_change_rad_s2[kBlock], error_rad_s[kBlock];
    double torque_nm[kBlock][3], collective_thrust_n[kBlock];  // not recoil::Wrench: its zeroing was a memset per block
    double divided_torque[2][2 * kBlock];  // τx / 4d, τy / 4d per row; τz / 4 c_q
    bool roll_pitch_reduced[kBlock], yaw_reduced[kBlock];
    for (uint32_t first = 0; first < batch.count; first += kBlock) {
      const uint32_t rows = std::min(kBlock, batch.count - first);
      auto rate = [&](uint32_t i) { return batch.body_rate_rad_s + 3 * static_cast<size_t>(first + i); };
      auto state = [&](uint32_t i) { return batch.state + static_cast<size_t>(first + i) * kStateDoubles; };

      // dω/dt of the measured rate (0 on an episode's first step).
      for (uint32_t i = 0; i < rows; ++i)
        for (int axis = 0; axis < 3; ++axis)
          rate_change_rad_s2[i][axis] = rate(i)[axis] - (state(i) + kPreviousRateOffset)[axis];
      recoil::plugins::divide_all(&rate_change_rad_s2[0][0], 3 * static_cast<size_t>(rows), dt_s);
      for (uint32_t i = 0; i < rows; ++i)
        if (state(i)[kPreviousRateValidOffset] == 0.0) rate_change_rad_s2[i] = {0.0, 0.0, 0.0};
      // The wrench: PID torque plus the gyroscopic term, and the collective.
      for (uint32_t i = 0; i < rows; ++i) {
        const double* command = batch.command + 4 * static_cast<size_t>(first + i);
        const Vec3 rate_rad_s = {rate(i)[0], rate(i)[1], rate(i)[2]};
        const double* integral_rad = state(i) + kIntegralOffset;
        for (int axis = 0; axis < 3; ++axis) {
          error_rad_s[i][axis] = command[1 + axis] - rate_rad_s[axis];
          const double angular_acceleration_rad_s2 = kp_per_s_[axis] * error_rad_s[i][axis] +
                                                     ki_per_s2_[axis] * integral_rad[axis] -
                                                     kd_[axis] * rate_change_rad_s2[i][axis];
          torque_nm[i][axis] = inertia_kg_m2_[axis] * angular_acceleration_rad_s2;
        }
        const Vec3 angular_momentum = {inertia_kg_m2_[0] * rate_rad_s[0], inertia_kg_m2_[1] * rate_rad_s[1],
                                       inertia_kg_m2_[2] * rate_rad_s[2]};
        const Vec3 gyroscopic_nm = cross(rate_rad_s, angular_momentum);
        for (int axis = 0; axis < 3; ++axis) torque_nm[i][axis] += gyroscopic_nm[axis];
        collective_thrust_n[i] = command[0] + mass_kg_ * gravity_m_s2_;
      }
      // The rotor thrusts (into the output for now; the speeds at the end).
      // On the X quadrotor the torques are first divided by 4 d and 4 c_q
      // for the whole block (thrust_allocation.hpp).
      const bool quad_x = mixer_.is_quad_x();
      if (quad_x) {
        for (uint32_t i = 0; i < rows; ++i) {
          divided_torque[0][2 * i] = torque_nm[i][0];
          divided_torque[0][2 * i + 1] = torque_nm[i][1];
          divided_torque[1][i] = torque_nm[i][2];
        }
        recoil::plugins::divide_all(divided_torque[0], 2 * static_cast<size_t>(rows), 4.0 * mixer_.allocation(1, 0));
        recoil::plugins::divide_all(divided_torque[1], rows, 4.0 * mixer_.allocation(3, 0));
      }
      for (uint32_t i = 0; i < rows; ++i) {
        double* thrust_n = batch.rotor_speed_cmd_rad_s + rotors * static_cast<size_t>(first + i);
        roll_pitch_reduced[i] = yaw_reduced[i] = false;
        if (quad_x && recoil::plugins::quad_x_thrusts_fit_divided(collective_thrust_n[i], divided_torque[0][2 * i],
                                                                  divided_torque[0][2 * i + 1], divided_torque[1][i],
                                                                  max_rotor_thrust_n_, thrust_n))
          continue;
        const recoil::Wrench wrench{collective_thrust_n[i], {torque_nm[i][0], torque_nm[i][1], torque_nm[i][2]}};
        const recoil::plugins::ThrustAllocation allocation =
            recoil::plugins::allocate_rotor_thrusts(mixer_, wrench, max_rotor_thrust_n_);
        for (uint32_t r = 0; r < rotors; ++r) thrust_n[r] = allocation.rotor_thrust_n[r];
        roll_pitch_reduced[i] = allocation.roll_pitch_reduced;
        yaw_reduced[i] = allocation.yaw_torque_fraction < 1.0;
      }
      // Anti-windup: an axis the rotors could not deliver does not integrate.
      for (uint32_t i = 0; i < rows; ++i) {
        double* integral_rad = state(i) + kIntegralOffset;
        double* previous_rate_rad_s = state(i) + kPreviousRateOffset;
        const bool axis_saturated[3] = {roll_pitch_reduced[i], roll_pitch_reduced[i], yaw_reduced[i]};
        for (int axis = 0; axis < 3; ++axis) {
          if (!axis_saturated[axis])
            integral_rad[axis] = recoil::sdk::clamp(integral_rad[axis] + error_rad_s[i][axis] * dt_s,
                                                    -integral_limit_rad_, integral_limit_rad_);
          previous_rate_rad_s[axis] = rate(i)[axis];
        }
        state(i)[kPreviousRateValidOffset] = 1.0;
      }
      // Ω = sqrt(f / c_f) for the block's rotors, many at a time (paired_math.hpp: the same bits).
      double* speed = batch.rotor_speed_cmd_rad_s + rotors * static_cast<size_t>(first);
      const size_t values = static_cast<size_t>(rows) * rotors;
      recoil::plugins::divide_all(speed, values, thrust_coefficient_);
      recoil::plugins::square_root_all(speed, values);
      for (size_t v = 0; v < values; ++v) speed[v] = below_max_speed(speed[v]);
    }
  }

 private:
  // std::fmin(speed, max) without the libm call (it showed in the hot loop's
  // profile), NaN included: a NaN speed gives the maximum, as fmin does.
  double below_max_speed(double speed_rad_s) const {
    return speed_rad_s < max_rotor_speed_rad_s_ ? speed_rad_s : max_rotor_speed_rad_s_;
  }

  static double checked(const char* key, const recoil::sdk::Config& config) {
    return recoil::plugins::checked_number(config, kKeys, key);
  }

  double mass_kg_;
  Vec3 inertia_kg_m2_;
  double gravity_m_s2_;
  double thrust_coefficient_;
  double max_rotor_speed_rad_s_;
  double max_rotor_thrust_n_;
  recoil::Mixer mixer_;
  Vec3 kp_per_s_;
  Vec3 ki_per_s2_;
  Vec3 kd_;
  double integral_limit_rad_;
};

}  // namespace

RECOIL_PLUGIN(RatePid, RECOIL_KIND_CONTROLLER, "rate_pid", "1.0.0",
              "PX4-shaped body-rate PID with gravity compensation and priority-based rotor saturation", kKeys,
              kStateDoubles)
