// trigger "pulse": the paper's pulse: level while the warning window is open, else 0
//
// o_t = level for fire_time_s <= time_s < expected_shot_time_s, else 0.
// Keys, timing: plugins/common/shaped_trigger.hpp.
#include "shaped_trigger.hpp"

namespace {

double pulse(const recoil::plugins::WarningWindow&) { return 1.0; }

using PulseTrigger = recoil::plugins::ShapedTrigger<pulse>;

}  // namespace

RECOIL_PLUGIN(PulseTrigger, RECOIL_KIND_TRIGGER, "pulse", "1.0.0",
              "the paper's pulse: level while the warning window is open, else 0",
              recoil::plugins::kTriggerLevelKeys, 0)
