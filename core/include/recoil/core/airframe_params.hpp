// Airframe parameters (docs/model.md §1): what [airframe] resolves to, read by
// the configuration and flown by the simulation. Defaults are the paper's quadrotor.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "recoil/mixer.hpp"

namespace recoil {

// The named rotor layouts of `airframe.rotors`.
const std::vector<std::string>& rotor_layout_names();
// Fills the rotors of a named layout with arm length d (centre to rotor);
// false if `name` is not a layout.
bool named_rotor_layout(const std::string& name, double arm_length_m, std::vector<double>& rotor_position_m,
                        std::vector<double>& rotor_spin);

struct AirframeParams {
  AirframeParams();

  double mass_kg = 3.1;
  std::array<double, 3> inertia_kg_m2 = {0.039, 0.039, 0.061};  // principal, body frame
  double arm_length_m = 0.28;  // centre to rotor (of a named layout; the largest |(x, y)| of a list)
  double max_rotor_speed_rad_s = 800.0;
  double thrust_coefficient = 2.5e-5;     // c_f: rotor thrust = c_f Ω², N/(rad/s)²
  double yaw_torque_per_thrust_m = 0.02;  // c_q: rotor yaw torque = c_q × rotor thrust
  double rotor_time_constant_s = 0.0;     // first-order rotor lag; 0 = ideal rotors
  double gravity_m_s2 = 9.81;
  // The rotors: a named layout ("quad_x", "quad_plus", "hex_x") or "list".
  std::string rotor_layout = "quad_x";
  std::vector<double> rotor_position_m;  // [3 N] body frame, m
  std::vector<double> rotor_spin;        // [N] ±1: yaw reaction torque = spin c_q f

  uint32_t rotor_count() const { return static_cast<uint32_t>(rotor_spin.size()); }
  double max_rotor_thrust_n() const { return thrust_coefficient * max_rotor_speed_rad_s * max_rotor_speed_rad_s; }
  double max_thrust_n() const { return rotor_count() * max_rotor_thrust_n(); }  // every rotor at full speed
  double weight_n() const { return mass_kg * gravity_m_s2; }
  // Ω_h of rotor i at hover: sqrt(m g / N c_f) for a symmetric layout.
  double hover_rotor_speed_rad_s(uint32_t rotor = 0) const;
  // Throws std::invalid_argument for a degenerate geometry.
  Mixer mixer() const {
    return Mixer(rotor_position_m.data(), rotor_spin.data(), rotor_count(), yaw_torque_per_thrust_m);
  }
};

}  // namespace recoil
