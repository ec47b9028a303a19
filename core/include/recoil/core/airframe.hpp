// Airframe parameters (docs/model.md §1). Defaults are the paper's quadrotor.
#pragma once

#include <array>

#include "recoil/mixer.hpp"

namespace recoil {

struct AirframeParams {
  double mass_kg = 3.1;
  std::array<double, 3> inertia_kg_m2 = {0.039, 0.039, 0.061};  // principal, body frame
  double arm_length_m = 0.28;                                  // centre to rotor
  double max_rotor_speed_rad_s = 800.0;
  double thrust_coefficient = 2.5e-5;     // c_f: rotor thrust = c_f Ω², N/(rad/s)²
  double yaw_torque_per_thrust_m = 0.02;  // c_q: rotor yaw torque = c_q × rotor thrust
  double rotor_time_constant_s = 0.0;     // first-order rotor lag; 0 = ideal rotors
  double gravity_m_s2 = 9.81;

  double max_rotor_thrust_n() const { return thrust_coefficient * max_rotor_speed_rad_s * max_rotor_speed_rad_s; }
  double hover_rotor_speed_rad_s() const;  // Ω_h = sqrt(m g / 4 c_f)
  Mixer mixer() const { return Mixer(arm_length_m, yaw_torque_per_thrust_m); }
};

}  // namespace recoil
