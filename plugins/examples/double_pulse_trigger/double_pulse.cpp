// trigger "double_pulse": two short beeps instead of one long pulse — one when
// the operator presses fire and one `beep_s` before the expected shot — so
// the policy hears both "armed" and "now".
//
// Keys: beep_s  length of each beep, s (default 0.05)
//       level   signal value during a beep (default 1)
// o_t is evaluated at batch.time_s (the start of the policy step).
//
// Plugin ABI 2 (RECOIL_PLUGIN exports the version of the SDK it is built
// with). A trigger reads fire_time_s and expected_shot_time_s, which ABI 2
// hands to triggers (and to privileged policies) only: it refuses a batch
// without them rather than crash, so it fails clearly under a host that
// would pass it in another slot.
#include <cmath>
#include <stdexcept>

#include <recoil/checked_config.hpp>  // checked_number: the key's declared range, re-checked here
#include <recoil/sdk.hpp>

namespace {

const recoil_config_key kKeys[] = {
    {"beep_s", RECOIL_VALUE_NUMBER, 0.05, "", 0.001, 1.0, "length of each beep, s"},
    {"level", RECOIL_VALUE_NUMBER, 1.0, "", 0.0, 10.0, "signal value during a beep"},
};

class DoublePulse {
 public:
  DoublePulse(const recoil::sdk::Config& config, const recoil_setup& setup)
      : beep_s_(recoil::plugins::checked_number(config, kKeys, "beep_s")),
        level_(recoil::plugins::checked_number(config, kKeys, "level")) {
    if (2 * beep_s_ > setup.lead_time_s)
      throw std::invalid_argument("beep_s: two beeps of " + std::to_string(beep_s_) +
                                  " s do not fit in the warning lead time of " + std::to_string(setup.lead_time_s) + " s");
  }

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  void step(const recoil_batch& batch) const {
    if (!batch.fire_time_s || !batch.expected_shot_time_s)
      throw std::invalid_argument("double_pulse runs as a trigger: the batch has no fire or expected shot times");
    for (uint32_t i = 0; i < batch.count; ++i) {
      const double t = batch.time_s[i];
      const double fire = batch.fire_time_s[i];
      const double shot = batch.expected_shot_time_s[i];
      const bool armed_beep = t >= fire && t < fire + beep_s_;
      const bool now_beep = t >= shot - beep_s_ && t < shot;
      batch.trigger[i] = std::isfinite(fire) && (armed_beep || now_beep) ? level_ : 0.0;
    }
  }

 private:
  double beep_s_;
  double level_;
};

}  // namespace

RECOIL_PLUGIN(DoublePulse, RECOIL_KIND_TRIGGER, "double_pulse", "2.0",
              "two short beeps: at fire and just before the expected shot", kKeys, 0)
