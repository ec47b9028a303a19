// trigger "countdown": falls linearly from level at fire to 0 at the expected shot
//
// o_t = level * (expected_shot_time_s - time_s) / lead inside the window, else 0:
// level when fire is pressed, reaching 0 at the expected shot.
// Keys, timing: plugins/common/shaped_trigger.hpp.
#include "shaped_trigger.hpp"

namespace {

double countdown(const recoil::plugins::WarningWindow& window) { return window.remaining_s / window.lead_s; }

using CountdownTrigger = recoil::plugins::ShapedTrigger<countdown>;

}  // namespace

RECOIL_PLUGIN(CountdownTrigger, RECOIL_KIND_TRIGGER, "countdown", "1.0.0",
              "falls linearly from level at fire to 0 at the expected shot",
              recoil::plugins::kTriggerLevelKeys, 0)
