// The attitude half of position_hold's law, for policies that compute their
// own desired acceleration: from a desired world acceleration to the
// normalised action (collective thrust, body-rate references x, y).
//
//   F    = m (a + g ẑ)                      desired thrust vector, world (N)
//   f_a  = F · z_B - m g                    collective without gravity compensation
//   z_d  = F / |F|, tilt from ẑ limited to max_tilt_rad
//   e    = Rᵀ (z_B × z_d)                   tilt error, body frame (sin of the angle)
//   ω_ref x,y = k_att e x,y
// (plugins/policy/position_hold keeps its own copy, with the tilt limit computed
// without trig; this one keeps the trig so that the tuned controllers' numbers
// stay those of their tuning logs.)
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "vec3.hpp"

namespace recoil::plugins {

struct ThrustVectorAction {
  double collective_thrust_n;  // without gravity compensation
  std::array<double, 2> body_rate_rad_s;
};

// r: R body to world, row-major (observation frame indices 6..14).
inline ThrustVectorAction thrust_vector_action(const std::array<double, 9>& r, const Vec3& acceleration_m_s2,
                                               double mass_kg, double gravity_m_s2, double max_tilt_rad,
                                               double attitude_gain_per_s) {
  const Vec3 body_z = {r[2], r[5], r[8]};
  const Vec3 thrust_vector_n = {mass_kg * acceleration_m_s2[0], mass_kg * acceleration_m_s2[1],
                                mass_kg * (acceleration_m_s2[2] + gravity_m_s2)};
  const double collective_thrust_n = dot(thrust_vector_n, body_z) - mass_kg * gravity_m_s2;

  // Desired thrust direction, leaning at most max_tilt_rad; upright when the
  // thrust asked for points down or vanishes.
  Vec3 desired_body_z = {0.0, 0.0, 1.0};
  const double horizontal_n = std::hypot(thrust_vector_n[0], thrust_vector_n[1]);
  if (thrust_vector_n[2] > 0.0 && horizontal_n > 0.0) {
    const double tilt_rad = std::min(std::atan2(horizontal_n, thrust_vector_n[2]), max_tilt_rad);
    const double horizontal_scale = std::sin(tilt_rad) / horizontal_n;
    desired_body_z = {thrust_vector_n[0] * horizontal_scale, thrust_vector_n[1] * horizontal_scale, std::cos(tilt_rad)};
  }
  Vec3 tilt_error_world = cross(body_z, desired_body_z);
  const double error_sin = std::sqrt(dot(tilt_error_world, tilt_error_world));
  if (dot(body_z, desired_body_z) < 0.0) {  // past 90° sin falls again: the full unit error
    if (error_sin > 0.0)
      for (double& component : tilt_error_world) component /= error_sin;
    else
      tilt_error_world = {r[0], r[3], r[6]};
  }
  const double tilt_error_body_x = r[0] * tilt_error_world[0] + r[3] * tilt_error_world[1] + r[6] * tilt_error_world[2];
  const double tilt_error_body_y = r[1] * tilt_error_world[0] + r[4] * tilt_error_world[1] + r[7] * tilt_error_world[2];
  return {collective_thrust_n, {attitude_gain_per_s * tilt_error_body_x, attitude_gain_per_s * tilt_error_body_y}};
}

}  // namespace recoil::plugins
