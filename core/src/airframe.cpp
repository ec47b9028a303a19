#include "recoil/core/airframe.hpp"

#include <cmath>

namespace recoil {

double AirframeParams::hover_rotor_speed_rad_s() const {
  return std::sqrt(mass_kg * gravity_m_s2 / (4.0 * thrust_coefficient));
}

}  // namespace recoil
