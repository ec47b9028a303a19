// The window during which a trigger is on: from the operator's press of fire
// (fire_time_s) up to the shot the warning announces (expected_shot_time_s),
// half-open [fire, expected). Shared by the trigger plugins so that every
// shape agrees on when the warning starts and stops.
#pragma once

#include <cmath>
#include <optional>

namespace recoil::plugins {

struct WarningWindow {
  double elapsed_s;    // time since fire was pressed, in [0, lead_s)
  double remaining_s;  // time left until the expected shot, in (0, lead_s]
  double lead_s;       // expected_shot_time_s - fire_time_s, > 0
};

// The window position at time_s, or nothing when the trigger is off: no fire
// this episode (+inf), a non-positive lead, or time_s outside the window.
inline std::optional<WarningWindow> warning_window(double time_s, double fire_time_s, double expected_shot_time_s) {
  if (!std::isfinite(fire_time_s) || !std::isfinite(expected_shot_time_s)) return std::nullopt;
  const double lead_s = expected_shot_time_s - fire_time_s;
  if (!(lead_s > 0.0) || time_s < fire_time_s || time_s >= expected_shot_time_s) return std::nullopt;
  return WarningWindow{time_s - fire_time_s, expected_shot_time_s - time_s, lead_s};
}

}  // namespace recoil::plugins
