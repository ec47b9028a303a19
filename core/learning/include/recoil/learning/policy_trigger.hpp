// Whether a policy file flies under the trigger it was trained with. A header
// without libtorch, for the commands that only need this answer.
#pragma once

#include <string>

namespace recoil::learning {

// "" if the policy in `policy_file` was trained with `flown_plugin` and the
// same resolved configuration (TOML), or never observes a trigger; else one
// line saying how they differ. Throws PolicyFileError for a bad file.
std::string policy_trigger_mismatch(const std::string& policy_file, const std::string& flown_plugin,
                                    const std::string& flown_config_toml);

// "trained with recoil_impulse, warned by pulse", "trained without a
// disturbance, no warning", ...: for figure legends; "" when not recorded.
std::string policy_training_conditions(const std::string& policy_file);

}  // namespace recoil::learning
