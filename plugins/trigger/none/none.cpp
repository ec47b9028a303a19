// trigger "none": o_t = 0 always, for policies trained without the warning
// (Nominal and I-Policy). The observation keeps its o_t entry, always 0, so
// every policy sees the same 19-value frame. No keys, no state.
//
// Timing, for symmetry with the other triggers: evaluated at batch.time_s, the
// START of the interval the batch covers (the value does not depend on it).
#include <algorithm>

#include "recoil/sdk.hpp"

namespace {

class NoTrigger {
 public:
  NoTrigger(const recoil::sdk::Config&, const recoil_setup&) {}

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  void step(const recoil_batch& batch) const { std::fill(batch.trigger, batch.trigger + batch.count, 0.0); }
};

}  // namespace

RECOIL_PLUGIN_NO_CONFIG(NoTrigger, RECOIL_KIND_TRIGGER, "none", "1.0.0", "no warning: o_t = 0 always", 0)
