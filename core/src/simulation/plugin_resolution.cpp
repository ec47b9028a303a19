// Which plugin each slot of a scenario flies (a name or a path), its checked
// configuration, and the fixed facts (recoil_setup) every plugin is created with.
#include <string>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil {

recoil_setup make_setup(const Scenario& scenario) {
  recoil_setup s{};
  s.struct_size = sizeof(recoil_setup);
  s.num_envs = scenario.num_envs;
  const AirframeParams& a = scenario.airframe;
  s.mass_kg = a.mass_kg;
  for (int i = 0; i < 3; ++i) s.inertia_kg_m2[i] = a.inertia_kg_m2[i];
  s.arm_length_m = a.arm_length_m;
  s.thrust_coefficient = a.thrust_coefficient;
  s.yaw_torque_per_thrust_m = a.yaw_torque_per_thrust_m;
  s.max_rotor_speed_rad_s = a.max_rotor_speed_rad_s;
  s.gravity_m_s2 = a.gravity_m_s2;
  s.policy_dt_s = scenario.timing.policy_dt_s;
  s.physics_dt_s = scenario.timing.physics_dt_s();
  s.lead_time_s = scenario.shot.lead_time_s;
  s.observation_size = scenario.observation_size();
  s.action_size = RECOIL_ACTION_SIZE;
  s.max_collective_thrust_n = scenario.action.max_collective_thrust_n;
  s.max_body_rate_rad_s = scenario.action.max_body_rate_rad_s;
  s.rotor_count = a.rotor_count();
  s.rotor_position_m = a.rotor_position_m.data();
  s.rotor_spin = a.rotor_spin.data();
  return s;
}

ResolvedPlugin resolve_plugin(const Scenario& scenario, PluginRegistry& registry, recoil_plugin_kind kind,
                              Diagnostics& diagnostics) {
  const PluginChoice& choice = kind == RECOIL_KIND_DISTURBANCE ? scenario.disturbances.at(0)
                               : kind == RECOIL_KIND_TRIGGER   ? scenario.trigger
                               : kind == RECOIL_KIND_CONTROLLER ? scenario.controller
                                                                : scenario.policy;
  return resolve_plugin(scenario, registry, choice, kind, diagnostics);
}

std::vector<std::pair<recoil_plugin_kind, ResolvedPlugin>> resolve_plugins(const Scenario& scenario,
                                                                           PluginRegistry& registry, bool with_policy,
                                                                           Diagnostics& diagnostics) {
  std::vector<std::pair<recoil_plugin_kind, ResolvedPlugin>> resolved;
  for (const PluginChoice& choice : scenario.disturbances)
    resolved.emplace_back(RECOIL_KIND_DISTURBANCE,
                          resolve_plugin(scenario, registry, choice, RECOIL_KIND_DISTURBANCE, diagnostics));
  for (auto kind : {RECOIL_KIND_TRIGGER, RECOIL_KIND_CONTROLLER, RECOIL_KIND_POLICY})
    if (kind != RECOIL_KIND_POLICY || with_policy)
      resolved.emplace_back(kind, resolve_plugin(scenario, registry, kind, diagnostics));
  return resolved;
}

ResolvedPlugin resolve_plugin(const Scenario& scenario, PluginRegistry& registry, const PluginChoice& choice,
                              recoil_plugin_kind kind, Diagnostics& diagnostics) {
  ResolvedPlugin resolved;
  std::string name_or_path = choice.name_or_path;
  const bool is_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".so");
  if (is_path) name_or_path = resolve_near(scenario.base_dir, name_or_path);
  try {
    resolved.library = registry.find(kind, name_or_path);
  } catch (const PluginError& e) {
    diagnostics.error(choice.location + ": " + e.what());
    return resolved;
  }
  resolved.config = check_plugin_config(resolved.library->descriptor(), choice.config, scenario.file,
                                        choice.slot.empty() ? kind_name(kind) : choice.slot, scenario.base_dir,
                                        diagnostics, &choice.config_origins);
  return resolved;
}

}  // namespace recoil
