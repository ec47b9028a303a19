// trigger "countup": rises linearly from 0 at fire towards level at the expected shot
//
// Keys: level  signal value while the warning is fully on (dimensionless, default 1).
// No state.
//
// Timing: o_t is evaluated at batch.time_s, the time at the START of the
// interval the batch covers. The host calls triggers once per policy step,
// after physics, so that is the time at which the policy observes o_t. The
// warning window is [fire_time_s, expected_shot_time_s) with lead =
// expected_shot_time_s - fire_time_s; fire_time_s = +inf gives o_t = 0.
//
// o_t = level * (time_s - fire_time_s) / lead inside the window, else 0:
// 0 when fire is pressed, rising towards level at the expected shot (where
// it drops back to 0).
#include "checked_config.hpp"
#include "recoil/sdk.hpp"
#include "warning_window.hpp"

namespace {

const recoil_config_key kKeys[] = {
    {"level", RECOIL_VALUE_NUMBER, 1.0, "", 0.0, 10.0, "signal value while the warning is fully on"},
};

class CountupTrigger {
 public:
  CountupTrigger(const recoil::sdk::Config& config, const recoil_setup&)
      : level_(recoil::plugins::checked_number(config, kKeys, "level")) {}

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  void step(const recoil_batch& batch) const {
    for (uint32_t row = 0; row < batch.count; ++row) {
      const auto window =
          recoil::plugins::warning_window(batch.time_s[row], batch.fire_time_s[row], batch.expected_shot_time_s[row]);
      batch.trigger[row] = window ? level_ * window->elapsed_s / window->lead_s : 0.0;
    }
  }

 private:
  double level_;
};

}  // namespace

RECOIL_PLUGIN(CountupTrigger, RECOIL_KIND_TRIGGER, "countup", "1.0.0",
              "rises linearly from 0 at fire towards level at the expected shot", kKeys, 0)
