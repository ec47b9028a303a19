// The checks of the plugins' outputs against their ranges in plugin_abi.h
// (vec_env.hpp lists them) and the messages of a refused one: the tests
// themselves are in the loops of vec_env.cpp, folded into one comparison
// per environment; what is here runs only once a test has failed.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "vec_env_internal.hpp"

namespace recoil {

namespace {

// One message for every plugin output the host refuses (a value outside the
// range plugin_abi.h gives its kind, NaN and infinities included), off the hot path:
// "<plugin>: returned a non-finite action for env 2 at t = 0.2 s: action[1] = nan (actions must be ...)".
[[noreturn, gnu::cold, gnu::noinline]] void refuse_output(const std::string& plugin, const char* what, uint32_t env,
                                                         double time_s, const std::string& element, double value,
                                                         const char* unit, const std::string& contract) {
  std::ostringstream m;
  m << plugin << ": returned " << (std::isfinite(value) ? "the out-of-range " : "a non-finite ") << what << " for env "
    << env << " at t = " << time_s << " s: " << element << " = " << value << unit << " (" << contract << ")";
  throw PluginError(m.str());
}

}  // namespace

// o_t goes into the observation as a float: it must be finite and of a size
// a network can take (kMaxTrigger), checked like every other plugin output.
void VecEnv::check_trigger(uint32_t first, uint32_t count) const {
  for (uint32_t e = first; e < first + count; ++e) {
    const double o = buffers_.trigger[e];
    if (!(std::abs(o) <= kMaxTrigger))
      refuse_output(trigger_->instance->label(), "trigger", e, buffers_.time_s[e], "o_t", o, "",
                    "o_t must be finite and in [-1e6, 1e6]");
  }
}

void VecEnv::refuse_action(uint32_t env) const {
  const float* a = &buffers_.action[RECOIL_ACTION_SIZE * env];
  uint32_t k = 0;
  while (k + 1 < RECOIL_ACTION_SIZE && std::abs(a[k]) <= 1.0f + kActionTolerance) ++k;
  refuse_output(policy_->instance->label(), "action", env, buffers_.time_s[env], "action[" + std::to_string(k) + "]",
                a[k], "", "actions must be finite and in [-1, 1]");
}

void VecEnv::refuse_rotor_speed(uint32_t env) const {
  const double max_speed = scenario_.airframe.max_rotor_speed_rad_s;
  const double* command = &buffers_.rotor_speed_cmd_rad_s[static_cast<size_t>(rotor_count_) * env];
  uint32_t r = 0;
  while (r + 1 < rotor_count_ && std::abs(command[r] - std::clamp(command[r], 0.0, max_speed)) <= rotor_speed_tolerance_)
    ++r;
  std::ostringstream contract;
  contract << "rotor speeds must be finite and in [0, " << max_speed << "] rad/s, airframe.max_rotor_speed_rad_s";
  // Under `recoil sitl` the host writes the commands (set_host_rotor_commands), not the controller.
  refuse_output(host_rotor_commands_ ? std::string("the host's rotor command") : controller_->instance->label(),
                "rotor speed", env, buffers_.time_s[env],
                "rotor " + std::to_string(r + 1), command[r], " rad/s", contract.str());
}

void VecEnv::refuse_disturbance(const PluginSlot& slot, const double* force_body_n, const double* torque_body_nm,
                                uint32_t env) const {
  int k = 0;
  while (k < 6 && std::isfinite(k < 3 ? force_body_n[k] : torque_body_nm[k - 3])) ++k;
  k = std::min(k, 5);
  const char* axis[] = {"x", "y", "z"};
  refuse_output(slot.instance->label(), "force or torque", env, buffers_.time_s[env],
                std::string(k < 3 ? "force_body_n." : "torque_body_nm.") + axis[k % 3],
                k < 3 ? force_body_n[k] : torque_body_nm[k - 3], k < 3 ? " N" : " N m",
                "forces and torques must be finite");
}

}  // namespace recoil
