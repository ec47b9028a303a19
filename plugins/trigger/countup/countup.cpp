// trigger "countup": rises linearly from 0 at fire towards level at the expected shot
//
// o_t = level * (time_s - fire_time_s) / lead inside the window, else 0:
// 0 when fire is pressed, rising towards level at the expected shot (where
// it drops back to 0).
// Keys, timing: plugins/common/shaped_trigger.hpp.
#include "shaped_trigger.hpp"

namespace {

double countup(const recoil::plugins::WarningWindow& window) { return window.elapsed_s / window.lead_s; }

using CountupTrigger = recoil::plugins::ShapedTrigger<countup>;

}  // namespace

RECOIL_PLUGIN(CountupTrigger, RECOIL_KIND_TRIGGER, "countup", "1.0.0",
              "rises linearly from 0 at fire towards level at the expected shot",
              recoil::plugins::kTriggerLevelKeys, 0)
