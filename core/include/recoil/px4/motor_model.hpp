// `recoil sitl`'s motor model, shared with the test fixture that flies
// PX4's side of the loop in `recoil rollout` (header-only, no dependency).
#pragma once

#include <cmath>
#include <cstdint>

namespace recoil::px4 {

// The motor model: rotor r's speed command from the output on channel
// motor_channels[r], held in [0, 1]. Disarmed (mode without
// MAV_MODE_FLAG_SAFETY_ARMED) or a NaN output: the rotor is stopped.
inline constexpr uint32_t kModeFlagSafetyArmed = 128;
inline double motor_speed_rad_s(double output, bool armed, double idle_rad_s, double max_rad_s) {
  if (!armed || std::isnan(output)) return 0.0;
  return idle_rad_s + std::fmin(std::fmax(output, 0.0), 1.0) * (max_rad_s - idle_rad_s);
}

}  // namespace recoil::px4
