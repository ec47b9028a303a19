// Rotor thrust allocation with saturation for any rotor geometry of
// recoil::Mixer: turns a wrench into N rotor thrusts in [0, max_rotor_thrust_n],
// giving up what matters least first. Priority: roll/pitch torque (attitude) > collective thrust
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
// "Collective" below is the per-rotor collective c: rotor i gets c w_i, with
// w_i = Mixer::collective_weight(i) (1 on every rotor of a symmetric layout,
// for which this is exactly the X-quadrotor arithmetic of before).
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include "paired_math.hpp"
#include "recoil/mixer.hpp"

namespace recoil::plugins {

struct ThrustAllocation {
  RotorValues rotor_thrust_n{};      // the first mixer.rotor_count() used
  double yaw_torque_fraction = 1.0;  // share of the commanded yaw torque delivered, [0, 1]
  bool roll_pitch_reduced = false;   // step 4: roll/pitch torque not delivered in full
};

// Step 1 on the X quadrotor, the case of almost every step: writes the four
// rotor thrusts of the wrench as commanded and returns true if every one is in
// [0, max_rotor_thrust_n]; else returns false (thrust_n then holds nothing
// useful) and allocate_rotor_thrusts() gives up what fits least. The same sums
// as compose() in there, to the last bit, without its arrays and weights,
// small enough to inline into a controller's loop (the whole allocation
// showed as ~200 instructions per step in the hot loop's profile).
inline bool quad_x_thrusts_fit(const Mixer& mixer, const Wrench& wrench, double max_rotor_thrust_n, double* thrust_n);

// The same from the wrench's torques already divided: x = τx / (4 d),
// y = τy / (4 d), z = τz / (4 c_q), with d = mixer.allocation(1, 0) and c_q =
// mixer.allocation(3, 0) (a controller divides a whole batch at once).
inline bool quad_x_thrusts_fit_divided(double collective_thrust_n, double x, double y, double z,
                                       double max_rotor_thrust_n, double* thrust_n) {
  // Mixer::thrusts_from_wrench of {0, {τx, τy, 0}} and of {0, {0, 0, τz}},
  // operation for operation, with the divisions of zero by 4 d and 4 c_q
  // (both > 0: +0 exactly) left out.
  const double roll_pitch_n[4] = {((0.0 + x) - y) + 0.0, ((0.0 + x) + y) - 0.0, ((0.0 - x) + y) + 0.0,
                                  ((0.0 - x) - y) - 0.0};
  const double yaw_n[4] = {0.0 + z, 0.0 - z, 0.0 + z, 0.0 - z};
  const double collective_per_rotor_n = collective_thrust_n / 4;
  bool fits = true;
  for (int i = 0; i < 4; ++i) {
    const double f = collective_per_rotor_n + roll_pitch_n[i] + yaw_n[i];
    thrust_n[i] = f;
    fits = fits && f >= 0.0 && f <= max_rotor_thrust_n;
  }
  return fits;
}

inline bool quad_x_thrusts_fit(const Mixer& mixer, const Wrench& wrench, double max_rotor_thrust_n, double* thrust_n) {
  const double d45_m = mixer.allocation(1, 0), yaw_torque_per_thrust_m = mixer.allocation(3, 0);
  const DoublePair xy = divide({wrench.torque_nm[0], wrench.torque_nm[1]}, {4.0 * d45_m, 4.0 * d45_m});
  return quad_x_thrusts_fit_divided(wrench.thrust_n, xy.first, xy.second,
                                    wrench.torque_nm[2] / (4.0 * yaw_torque_per_thrust_m), max_rotor_thrust_n,
                                    thrust_n);
}

inline ThrustAllocation allocate_rotor_thrusts(const Mixer& mixer, const Wrench& wrench, double max_rotor_thrust_n) {
  if (mixer.is_quad_x()) {
    ThrustAllocation allocation;
    if (quad_x_thrusts_fit(mixer, wrench, max_rotor_thrust_n, allocation.rotor_thrust_n.data())) return allocation;
  }
  const uint32_t n = mixer.rotor_count();
  const double collective_per_rotor_n = wrench.thrust_n / n;
  RotorValues roll_pitch_n = mixer.thrusts_from_wrench_n(Wrench{0.0, {wrench.torque_nm[0], wrench.torque_nm[1], 0.0}});
  const RotorValues yaw_n = mixer.thrusts_from_wrench_n(Wrench{0.0, {0.0, 0.0, wrench.torque_nm[2]}});
  RotorValues weight{};
  bool equal_weights = true;
  for (uint32_t i = 0; i < n; ++i) {
    weight[i] = mixer.collective_weight(i);
    equal_weights = equal_weights && weight[i] == 1.0;
  }

  const auto compose = [&](double collective_n, double yaw_fraction) {
    RotorValues thrust_n{};
    for (uint32_t i = 0; i < n; ++i)
      thrust_n[i] = (equal_weights ? collective_n : collective_n * weight[i]) + roll_pitch_n[i] + yaw_fraction * yaw_n[i];
    return thrust_n;
  };
  const auto fits = [&](const RotorValues& thrust_n) {
    return std::all_of(thrust_n.begin(), thrust_n.begin() + n,
                       [&](double f) { return f >= 0.0 && f <= max_rotor_thrust_n; });
  };
  // Largest yaw fraction in [0, 1] keeping every rotor in range, given that the
  // collective and roll/pitch parts alone fit.
  const auto largest_yaw_fraction = [&](double collective_n) {
    double fraction = 1.0;
    for (uint32_t i = 0; i < n; ++i) {
      const double base_n = (equal_weights ? collective_n : collective_n * weight[i]) + roll_pitch_n[i];
      if (yaw_n[i] > 0.0) fraction = std::min(fraction, (max_rotor_thrust_n - base_n) / yaw_n[i]);
      if (yaw_n[i] < 0.0) fraction = std::min(fraction, base_n / -yaw_n[i]);
    }
    return std::clamp(fraction, 0.0, 1.0);
  };
  // The per-rotor collectives at which the roll/pitch part scaled by `scale`
  // fits on every rotor: [low, high], empty if low > high (w_i > 0, checked by
  // the scenario reader: every rotor pushes at hover).
  const auto collective_range = [&](double scale) {
    double low = -std::numeric_limits<double>::infinity(), high = std::numeric_limits<double>::infinity();
    for (uint32_t i = 0; i < n; ++i) {
      low = std::max(low, -scale * roll_pitch_n[i] / weight[i]);
      high = std::min(high, (max_rotor_thrust_n - scale * roll_pitch_n[i]) / weight[i]);
    }
    return std::pair{low, high};
  };

  ThrustAllocation allocation;
  allocation.rotor_thrust_n = compose(collective_per_rotor_n, 1.0);
  if (fits(allocation.rotor_thrust_n)) return allocation;

  if (fits(compose(collective_per_rotor_n, 0.0))) {
    allocation.yaw_torque_fraction = largest_yaw_fraction(collective_per_rotor_n);
    allocation.rotor_thrust_n = compose(collective_per_rotor_n, allocation.yaw_torque_fraction);
  } else if (equal_weights) {
    const auto [lowest, highest] = std::minmax_element(roll_pitch_n.begin(), roll_pitch_n.begin() + n);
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
      for (uint32_t i = 0; i < n; ++i) roll_pitch_n[i] *= roll_pitch_scale;
      allocation.yaw_torque_fraction = 0.0;
      allocation.roll_pitch_reduced = true;
      allocation.rotor_thrust_n = compose(collective_n, 0.0);
    }
  } else {
    // Unequal shares: the same steps, with the ranges found per rotor.
    const auto [low, high] = collective_range(1.0);
    if (low <= high) {
      const double collective_n = std::clamp(collective_per_rotor_n, low, high);
      allocation.yaw_torque_fraction = largest_yaw_fraction(collective_n);
      allocation.rotor_thrust_n = compose(collective_n, allocation.yaw_torque_fraction);
    } else {
      // The largest roll/pitch scale that still fits, by bisection (the range shrinks as the scale grows).
      double fits_scale = 0.0, fails_scale = 1.0;
      for (int iteration = 0; iteration < 60; ++iteration) {
        const double mid = 0.5 * (fits_scale + fails_scale);
        const auto [lo, hi] = collective_range(mid);
        (lo <= hi ? fits_scale : fails_scale) = mid;
      }
      const auto [lo, hi] = collective_range(fits_scale);
      for (uint32_t i = 0; i < n; ++i) roll_pitch_n[i] *= fits_scale;
      allocation.yaw_torque_fraction = 0.0;
      allocation.roll_pitch_reduced = true;
      allocation.rotor_thrust_n = compose(std::clamp(collective_per_rotor_n, lo, std::max(lo, hi)), 0.0);
    }
  }
  // Only rounding at the bounds is left to remove.
  for (uint32_t i = 0; i < n; ++i) allocation.rotor_thrust_n[i] = std::clamp(allocation.rotor_thrust_n[i], 0.0, max_rotor_thrust_n);
  return allocation;
}

}  // namespace recoil::plugins
