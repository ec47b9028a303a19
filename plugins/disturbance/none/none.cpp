// disturbance "none": no recoil; writes zero force and torque. No keys, no state.
// Used for nominal training and for episodes that must not be kicked.
#include <algorithm>

#include "recoil/sdk.hpp"

namespace {

class NoDisturbance {
 public:
  NoDisturbance(const recoil::sdk::Config&, const recoil_setup&) {}

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  void step(const recoil_batch& batch) const {
    std::fill(batch.force_body_n, batch.force_body_n + 3 * static_cast<size_t>(batch.count), 0.0);
    std::fill(batch.torque_body_nm, batch.torque_body_nm + 3 * static_cast<size_t>(batch.count), 0.0);
  }
};

}  // namespace

RECOIL_PLUGIN_NO_CONFIG(NoDisturbance, RECOIL_KIND_DISTURBANCE, "none", "1.0.0",
                        "no disturbance: zero force and torque", 0)
