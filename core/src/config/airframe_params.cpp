#include "recoil/core/airframe_params.hpp"

#include <cmath>
#include <numbers>

namespace recoil {

const std::vector<std::string>& rotor_layout_names() {
  static const std::vector<std::string> names = {"quad_x", "quad_plus", "hex_x"};
  return names;
}

bool named_rotor_layout(const std::string& name, double arm_length_m, std::vector<double>& rotor_position_m,
                        std::vector<double>& rotor_spin) {
  rotor_position_m.clear();
  rotor_spin.clear();
  const auto add = [&](double x, double y, double spin) {
    rotor_position_m.insert(rotor_position_m.end(), {x, y, 0.0});
    rotor_spin.push_back(spin);
  };
  if (name == "quad_x") {
    // The same product as the fixed X mixer (d cos 45°), so the numbers stay bit for bit.
    const double a = arm_length_m * std::sqrt(0.5);
    add(a, a, 1);
    add(-a, a, -1);
    add(-a, -a, 1);
    add(a, -a, -1);
  } else if (name == "quad_plus") {
    add(arm_length_m, 0, 1);
    add(0, arm_length_m, -1);
    add(-arm_length_m, 0, 1);
    add(0, -arm_length_m, -1);
  } else if (name == "hex_x") {
    // Counter-clockwise from 30° (front left), alternating spins.
    for (int k = 0; k < 6; ++k) {
      const double angle = std::numbers::pi / 6 + k * std::numbers::pi / 3;
      add(arm_length_m * std::cos(angle), arm_length_m * std::sin(angle), k % 2 == 0 ? 1 : -1);
    }
  } else {
    return false;
  }
  return true;
}

AirframeParams::AirframeParams() { named_rotor_layout(rotor_layout, arm_length_m, rotor_position_m, rotor_spin); }

double AirframeParams::hover_rotor_speed_rad_s(uint32_t rotor) const {
  const Mixer m = mixer();
  const double weight = m.collective_weight(rotor);
  // Written as before for equal shares, so the quad_x numbers do not move.
  if (weight == 1.0) return std::sqrt(mass_kg * gravity_m_s2 / (rotor_count() * thrust_coefficient));
  return std::sqrt(mass_kg * gravity_m_s2 * weight / (rotor_count() * thrust_coefficient));
}

}  // namespace recoil
