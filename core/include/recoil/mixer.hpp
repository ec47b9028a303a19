// The X-frame rotor mixer of docs/model.md §1, header-only so that plugins (rate
// controllers) and the host use the same numbers.
//
// Rotor positions (d45 = d cos 45°): 1 (+d45,+d45), 2 (−,+), 3 (−,−), 4 (+,−);
// yaw reaction torque +c_q f on rotors 1 and 3, −c_q f on 2 and 4.
//   [f_a]   [  1     1     1     1  ] [f1]
//   [τ_x] = [ d45   d45  −d45  −d45 ] [f2]
//   [τ_y]   [−d45   d45   d45  −d45 ] [f3]
//   [τ_z]   [ c_q  −c_q   c_q  −c_q ] [f4]
#pragma once

#include <array>
#include <cmath>

namespace recoil {

// Collective thrust along body z and body torques.
struct Wrench {
  double thrust_n = 0;
  std::array<double, 3> torque_nm = {0, 0, 0};
};

class Mixer {
 public:
  Mixer(double arm_length_m, double yaw_torque_per_thrust_m)
      : d45_m_(arm_length_m * std::sqrt(0.5)), c_q_m_(yaw_torque_per_thrust_m) {}

  Wrench wrench_from_thrusts(const std::array<double, 4>& f) const {
    Wrench w;
    w.thrust_n = f[0] + f[1] + f[2] + f[3];
    w.torque_nm[0] = d45_m_ * (f[0] + f[1] - f[2] - f[3]);
    w.torque_nm[1] = d45_m_ * (-f[0] + f[1] + f[2] - f[3]);
    w.torque_nm[2] = c_q_m_ * (f[0] - f[1] + f[2] - f[3]);
    return w;
  }

  // Exact inverse of wrench_from_thrusts, before any saturation. The matrix
  // has orthogonal rows, so its inverse is Mᵀ with row i scaled by 1/‖row_i‖².
  std::array<double, 4> thrusts_from_wrench(const Wrench& w) const {
    const double a = w.thrust_n / 4.0;
    const double x = w.torque_nm[0] / (4.0 * d45_m_);
    const double y = w.torque_nm[1] / (4.0 * d45_m_);
    const double z = w.torque_nm[2] / (4.0 * c_q_m_);
    return {a + x - y + z, a + x + y - z, a - x + y + z, a - x - y - z};
  }

 private:
  double d45_m_;
  double c_q_m_;
};

}  // namespace recoil
