// Rotor thrust allocation with saturation for the X quadrotor: turns a wrench
// into four rotor thrusts in [0, max_rotor_thrust_n], giving up what matters
// least first. Priority: roll/pitch torque (attitude) > collective thrust
// (altitude) > yaw torque (heading, slow and harmless here).
//   1. the wrench as commanded, if every rotor fits;
//   2. else keep the collective and scale the yaw torque down as far as needed;
//   3. else no yaw, and shift the collective to the nearest value at which the
//      roll/pitch torque fits, then add back whatever yaw still fits;
//   4. else (roll/pitch alone needs more than the thrust range) scale the
//      roll/pitch torque down until it spans exactly [0, max] and centre the
//      collective. Scaling, not clipping each rotor: clipping keeps the larger
//      axis and can zero the smaller one (a big pitch demand would leave no
//      roll at all); scaling keeps the direction of the torque, so both signs
//      survive and neither axis starves.
#pragma once

#include <algorithm>
#include <array>

#include "recoil/mixer.hpp"

namespace recoil::plugins {

struct ThrustAllocation {
  std::array<double, 4> rotor_thrust_n = {0, 0, 0, 0};
  double yaw_torque_fraction = 1.0;  // share of the commanded yaw torque delivered, [0, 1]
  bool roll_pitch_reduced = false;   // step 4: roll/pitch torque not delivered in full
};

inline ThrustAllocation allocate_rotor_thrusts(const Mixer& mixer, const Wrench& wrench, double max_rotor_thrust_n) {
  const double collective_per_rotor_n = wrench.thrust_n / 4.0;
  std::array<double, 4> roll_pitch_n =
      mixer.thrusts_from_wrench(Wrench{0.0, {wrench.torque_nm[0], wrench.torque_nm[1], 0.0}});
  const std::array<double, 4> yaw_n = mixer.thrusts_from_wrench(Wrench{0.0, {0.0, 0.0, wrench.torque_nm[2]}});

  const auto compose = [&](double collective_n, double yaw_fraction) {
    std::array<double, 4> thrust_n;
    for (int i = 0; i < 4; ++i) thrust_n[i] = collective_n + roll_pitch_n[i] + yaw_fraction * yaw_n[i];
    return thrust_n;
  };
  const auto fits = [&](const std::array<double, 4>& thrust_n) {
    return std::all_of(thrust_n.begin(), thrust_n.end(), [&](double f) { return f >= 0.0 && f <= max_rotor_thrust_n; });
  };
  // Largest yaw fraction in [0, 1] keeping every rotor in range, given that the
  // collective and roll/pitch parts alone fit.
  const auto largest_yaw_fraction = [&](double collective_n) {
    double fraction = 1.0;
    for (int i = 0; i < 4; ++i) {
      const double base_n = collective_n + roll_pitch_n[i];
      if (yaw_n[i] > 0.0) fraction = std::min(fraction, (max_rotor_thrust_n - base_n) / yaw_n[i]);
      if (yaw_n[i] < 0.0) fraction = std::min(fraction, base_n / -yaw_n[i]);
    }
    return std::clamp(fraction, 0.0, 1.0);
  };

  ThrustAllocation allocation;
  allocation.rotor_thrust_n = compose(collective_per_rotor_n, 1.0);
  if (fits(allocation.rotor_thrust_n)) return allocation;

  if (fits(compose(collective_per_rotor_n, 0.0))) {
    allocation.yaw_torque_fraction = largest_yaw_fraction(collective_per_rotor_n);
    allocation.rotor_thrust_n = compose(collective_per_rotor_n, allocation.yaw_torque_fraction);
  } else {
    const auto [lowest, highest] = std::minmax_element(roll_pitch_n.begin(), roll_pitch_n.end());
    const double lowest_n = *lowest, highest_n = *highest;
    const double collective_min_n = -lowest_n;                       // lowest rotor at 0
    const double collective_max_n = max_rotor_thrust_n - highest_n;  // highest rotor at the maximum
    if (collective_min_n <= collective_max_n) {
      const double collective_n = std::clamp(collective_per_rotor_n, collective_min_n, collective_max_n);
      allocation.yaw_torque_fraction = largest_yaw_fraction(collective_n);
      allocation.rotor_thrust_n = compose(collective_n, allocation.yaw_torque_fraction);
    } else {
      // Scaled, the roll/pitch part spans exactly max_rotor_thrust_n: the
      // lowest rotor sits at 0 and the highest at the maximum.
      const double roll_pitch_scale = max_rotor_thrust_n / (highest_n - lowest_n);
      const double collective_n = -roll_pitch_scale * lowest_n;
      for (double& f : roll_pitch_n) f *= roll_pitch_scale;
      allocation.yaw_torque_fraction = 0.0;
      allocation.roll_pitch_reduced = true;
      allocation.rotor_thrust_n = compose(collective_n, 0.0);
    }
  }
  // Only rounding at the bounds is left to remove.
  for (double& f : allocation.rotor_thrust_n) f = std::clamp(f, 0.0, max_rotor_thrust_n);
  return allocation;
}

}  // namespace recoil::plugins
