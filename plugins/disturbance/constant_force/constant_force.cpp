// disturbance "constant_force": a steady force and torque in the body frame at
// the centre of mass, the same in every step of every episode (a steady push,
// a payload offset, a crude headwind). Stacked with recoil_impulse in
// [[disturbance]] entries, the host adds the two. No state; it delivers no
// shot, so its privileged facts stay 0.
//
// Keys: force_x_n, force_y_n, force_z_n (N, body frame), torque_x_nm,
// torque_y_nm, torque_z_nm (N m, body frame); all default 0.
#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"

namespace {

const recoil_config_key kKeys[] = {
    {"force_x_n", RECOIL_VALUE_NUMBER, 0.0, "", -1.0e4, 1.0e4, "force along body x (N)"},
    {"force_y_n", RECOIL_VALUE_NUMBER, 0.0, "", -1.0e4, 1.0e4, "force along body y (N)"},
    {"force_z_n", RECOIL_VALUE_NUMBER, 0.0, "", -1.0e4, 1.0e4, "force along body z (N)"},
    {"torque_x_nm", RECOIL_VALUE_NUMBER, 0.0, "", -1.0e3, 1.0e3, "torque about body x (N m)"},
    {"torque_y_nm", RECOIL_VALUE_NUMBER, 0.0, "", -1.0e3, 1.0e3, "torque about body y (N m)"},
    {"torque_z_nm", RECOIL_VALUE_NUMBER, 0.0, "", -1.0e3, 1.0e3, "torque about body z (N m)"},
};

class ConstantForce {
 public:
  ConstantForce(const recoil::sdk::Config& config, const recoil_setup&)
      : force_n_{checked("force_x_n", config), checked("force_y_n", config), checked("force_z_n", config)},
        torque_nm_{checked("torque_x_nm", config), checked("torque_y_nm", config), checked("torque_z_nm", config)} {}

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  void step(const recoil_batch& batch) const {
    for (uint32_t row = 0; row < batch.count; ++row)
      for (int k = 0; k < 3; ++k) {
        batch.force_body_n[3 * static_cast<size_t>(row) + k] = force_n_[k];
        batch.torque_body_nm[3 * static_cast<size_t>(row) + k] = torque_nm_[k];
      }
  }

 private:
  static double checked(const char* key, const recoil::sdk::Config& config) {
    return recoil::plugins::checked_number(config, kKeys, key);
  }
  double force_n_[3];
  double torque_nm_[3];
};

}  // namespace

RECOIL_PLUGIN(ConstantForce, RECOIL_KIND_DISTURBANCE, "constant_force", "1.0.0",
              "a steady body-frame force and torque (stack it with recoil_impulse)", kKeys, 0)
