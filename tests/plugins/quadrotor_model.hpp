// A small reference model of the airframe for closed-loop plugin tests,
// independent of the simulator's Bullet world: docs/model.md §1 Newton–Euler with ideal
// rotors (rotor speed = command), integrated with RK4 at a fine internal step.
//   p̈ = −g ẑ + (1/m) R (f_a ẑ_B + f_d),   J ω̇ = τ_a − ω × Jω,   q̇ = ½ q ⊗ (0, ω)
#pragma once

#include <array>
#include <cmath>

#include "recoil/mixer.hpp"
#include "recoil/plugin_abi.h"

namespace recoil::test {

using Vec3 = std::array<double, 3>;

struct RigidBodyState {
  Vec3 position_m = {0, 0, 0};
  Vec3 velocity_m_s = {0, 0, 0};
  std::array<double, 4> attitude_wxyz = {1, 0, 0, 0};  // body to world
  Vec3 body_rate_rad_s = {0, 0, 0};
};

// Body-to-world rotation matrix, row-major.
inline std::array<double, 9> rotation_matrix(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

class QuadrotorModel {
 public:
  explicit QuadrotorModel(const recoil_setup& setup, int internal_steps = 10)
      : setup_(setup), mixer_(setup.arm_length_m, setup.yaw_torque_per_thrust_m), internal_steps_(internal_steps) {}

  // The wrench the rotors produce at these speeds.
  Wrench wrench(const std::array<double, 4>& rotor_speed_rad_s) const {
    std::array<double, 4> thrust_n;
    for (int i = 0; i < 4; ++i) thrust_n[i] = setup_.thrust_coefficient * rotor_speed_rad_s[i] * rotor_speed_rad_s[i];
    return mixer_.wrench_from_thrusts(thrust_n);
  }

  // Advances `state` by dt_s holding rotor speeds and the body-frame
  // disturbance force constant.
  void step(RigidBodyState& state, const std::array<double, 4>& rotor_speed_rad_s, const Vec3& disturbance_body_n,
            double dt_s) const {
    const Wrench w = wrench(rotor_speed_rad_s);
    const double h = dt_s / internal_steps_;
    for (int i = 0; i < internal_steps_; ++i) {
      const Derivative k1 = derivative(state, w, disturbance_body_n);
      const Derivative k2 = derivative(advanced(state, k1, h / 2), w, disturbance_body_n);
      const Derivative k3 = derivative(advanced(state, k2, h / 2), w, disturbance_body_n);
      const Derivative k4 = derivative(advanced(state, k3, h), w, disturbance_body_n);
      Derivative sum;
      for (int k = 0; k < 3; ++k) {
        sum.velocity[k] = k1.velocity[k] + 2 * k2.velocity[k] + 2 * k3.velocity[k] + k4.velocity[k];
        sum.acceleration[k] = k1.acceleration[k] + 2 * k2.acceleration[k] + 2 * k3.acceleration[k] + k4.acceleration[k];
        sum.angular_acceleration[k] = k1.angular_acceleration[k] + 2 * k2.angular_acceleration[k] +
                                      2 * k3.angular_acceleration[k] + k4.angular_acceleration[k];
      }
      for (int k = 0; k < 4; ++k)
        sum.attitude_rate[k] =
            k1.attitude_rate[k] + 2 * k2.attitude_rate[k] + 2 * k3.attitude_rate[k] + k4.attitude_rate[k];
      state = advanced(state, sum, h / 6);
      normalise(state.attitude_wxyz);
    }
  }

 private:
  struct Derivative {
    Vec3 velocity = {0, 0, 0};
    Vec3 acceleration = {0, 0, 0};
    std::array<double, 4> attitude_rate = {0, 0, 0, 0};
    Vec3 angular_acceleration = {0, 0, 0};
  };

  Derivative derivative(const RigidBodyState& s, const Wrench& w, const Vec3& disturbance_body_n) const {
    Derivative d;
    const std::array<double, 9> r = rotation_matrix(s.attitude_wxyz);
    const Vec3 force_body_n = {disturbance_body_n[0], disturbance_body_n[1], disturbance_body_n[2] + w.thrust_n};
    for (int row = 0; row < 3; ++row) {
      d.velocity[row] = s.velocity_m_s[row];
      d.acceleration[row] =
          (r[3 * row] * force_body_n[0] + r[3 * row + 1] * force_body_n[1] + r[3 * row + 2] * force_body_n[2]) /
          setup_.mass_kg;
    }
    d.acceleration[2] -= setup_.gravity_m_s2;
    const double qw = s.attitude_wxyz[0], qx = s.attitude_wxyz[1], qy = s.attitude_wxyz[2], qz = s.attitude_wxyz[3];
    const double wx = s.body_rate_rad_s[0], wy = s.body_rate_rad_s[1], wz = s.body_rate_rad_s[2];
    d.attitude_rate = {0.5 * (-qx * wx - qy * wy - qz * wz), 0.5 * (qw * wx + qy * wz - qz * wy),
                       0.5 * (qw * wy - qx * wz + qz * wx), 0.5 * (qw * wz + qx * wy - qy * wx)};
    const double* j = setup_.inertia_kg_m2;
    const Vec3 momentum = {j[0] * wx, j[1] * wy, j[2] * wz};
    const Vec3 gyroscopic = {wy * momentum[2] - wz * momentum[1], wz * momentum[0] - wx * momentum[2],
                             wx * momentum[1] - wy * momentum[0]};
    for (int k = 0; k < 3; ++k) d.angular_acceleration[k] = (w.torque_nm[k] - gyroscopic[k]) / j[k];
    return d;
  }

  static RigidBodyState advanced(const RigidBodyState& s, const Derivative& d, double h) {
    RigidBodyState next = s;
    for (int k = 0; k < 3; ++k) {
      next.position_m[k] += h * d.velocity[k];
      next.velocity_m_s[k] += h * d.acceleration[k];
      next.body_rate_rad_s[k] += h * d.angular_acceleration[k];
    }
    for (int k = 0; k < 4; ++k) next.attitude_wxyz[k] += h * d.attitude_rate[k];
    return next;
  }

  static void normalise(std::array<double, 4>& q) {
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& c : q) c /= norm;
  }

  recoil_setup setup_;
  Mixer mixer_;
  int internal_steps_;
};

}  // namespace recoil::test
