// A trigger whose signal is level × Shape(window) while the warning window is
// open and 0 otherwise: the common body of the pulse, countdown and countup
// plugins, which differ only in Shape. Each stays a library of its own.
//
// Keys: level  signal value while the warning is fully on (dimensionless, default 1).
// No state.
//
// Timing: o_t is evaluated at batch.time_s, the time at the START of the
// interval the batch covers. The host calls triggers once per policy step,
// after physics, so that is the time at which the policy observes o_t. The
// warning window is [fire_time_s, expected_shot_time_s) with lead =
// expected_shot_time_s - fire_time_s; fire_time_s = +inf gives o_t = 0.
#pragma once

#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"
#include "warning_window.hpp"

namespace recoil::plugins {

inline constexpr recoil_config_key kTriggerLevelKeys[] = {
    {"level", RECOIL_VALUE_NUMBER, 1.0, "", 0.0, 10.0, "signal value while the warning is fully on"},
};

// Shape maps the position in the window to the signal's fraction of level.
template <double (*Shape)(const WarningWindow&)>
class ShapedTrigger {
 public:
  ShapedTrigger(const sdk::Config& config, const recoil_setup&)
      : level_(checked_number(config, kTriggerLevelKeys, "level")) {}

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  void step(const recoil_batch& batch) const {
    for (uint32_t row = 0; row < batch.count; ++row) {
      const auto window = warning_window(batch.time_s[row], batch.fire_time_s[row], batch.expected_shot_time_s[row]);
      batch.trigger[row] = window ? level_ * Shape(*window) : 0.0;
    }
  }

 private:
  double level_;
};

}  // namespace recoil::plugins
