#include "recoil/deploy/training_setup.hpp"

#include <cmath>
#include <sstream>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/number_text.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil::deploy {

namespace {

std::array<double, 2> range_of(const DrawRange& range) { return {range.min, range.max}; }

TrainedPlugin trained_plugin(const ResolvedPlugin& resolved) {
  TrainedPlugin plugin;
  const recoil_plugin& d = resolved.library->descriptor();
  plugin.name = d.name;
  plugin.summary = d.summary ? d.summary : "";
  for (uint32_t k = 0; k < d.config_key_count; ++k) {
    const recoil_config_key& key = d.config_keys[k];
    PluginSetting setting;
    setting.key = key.name;
    setting.doc = key.doc ? key.doc : "";
    setting.is_number = key.type != RECOIL_VALUE_STRING;
    if (setting.is_number) setting.number = resolved.config.numbers.at(k);
    else setting.text = resolved.config.texts.at(k);
    plugin.settings.push_back(std::move(setting));
  }
  return plugin;
}

std::string exact_text(double value) { return number_text(value, NumberFormat::significant(17)); }

// A TOML table's text on one line, for a one-line error.
std::string one_line(std::string text) {
  while (!text.empty() && text.back() == '\n') text.pop_back();
  for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at)) text.replace(at, 1, "; ");
  return text;
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)); }

}  // namespace

TrainingSetup load_training_setup(const std::string& scenario_file, const std::vector<std::string>& overrides) {
  try {
    const Scenario s = load_scenario(scenario_file, overrides);
    TrainingSetup t;
    t.scenario_file = scenario_file;
    t.overrides = overrides;
    t.scenario_name = s.name;
    const AirframeParams& a = s.airframe;
    t.mass_kg = a.mass_kg;
    t.gravity_m_s2 = a.gravity_m_s2;
    t.inertia_kg_m2 = a.inertia_kg_m2;
    t.rotor_layout = a.rotor_layout;
    t.rotor_position_m = a.rotor_position_m;
    t.rotor_spin = a.rotor_spin;
    t.thrust_coefficient = a.thrust_coefficient;
    t.yaw_torque_per_thrust_m = a.yaw_torque_per_thrust_m;
    t.max_rotor_speed_rad_s = a.max_rotor_speed_rad_s;
    t.rotor_time_constant_s = a.rotor_time_constant_s;
    t.mass_scale = range_of(s.variation.mass_scale);
    t.inertia_scale = range_of(s.variation.inertia_scale);
    t.thrust_coefficient_scale = range_of(s.variation.thrust_coefficient_scale);
    t.extra_rotor_time_constant_s = range_of(s.variation.extra_rotor_time_constant_s);
    t.policy_dt_s = s.timing.policy_dt_s;
    t.physics_substeps = s.timing.physics_substeps;
    t.max_collective_thrust_n = s.action.max_collective_thrust_n;
    t.max_body_rate_rad_s = s.action.max_body_rate_rad_s;
    t.yaw_rate_rad_s = s.action.yaw_rate_rad_s;
    t.latency_min_steps = s.action.latency_min_steps;
    t.latency_max_steps = s.action.latency_max_steps;
    t.history_steps = s.observation.history_steps;
    t.position_noise_m = s.observation.position_noise_m;
    t.velocity_noise_m_s = s.observation.velocity_noise_m_s;
    t.attitude_noise = s.observation.attitude_noise;
    t.body_rate_noise_rad_s = s.observation.body_rate_noise_rad_s;
    t.initial_position_m = s.initial.position_m;
    t.initial_velocity_m_s = s.initial.velocity_m_s;
    t.initial_attitude_rad = s.initial.attitude_rad;
    t.initial_body_rate_rad_s = s.initial.body_rate_rad_s;
    t.shot_enabled = s.shot.enabled;
    t.lead_time_s = s.shot.lead_time_s;
    t.jitter_s = s.shot.jitter_s;
    t.fire_time_min_s = s.shot.fire_time_min_s;
    t.fire_time_max_s = s.shot.fire_time_max_s;
    t.false_alarm_probability = s.shot.false_alarm_probability;
    t.unannounced_probability = s.shot.unannounced_probability;
    t.lead_error_s = range_of(s.shot.lead_error_s);
    t.disturbance_names = s.disturbance_names();

    // The plugins as the training opened them: their resolved keys and defaults.
    PluginRegistry registry(s.plugin_search_path);
    Diagnostics diagnostics;
    const ResolvedPlugin trigger = resolve_plugin(s, registry, RECOIL_KIND_TRIGGER, diagnostics);
    const ResolvedPlugin controller = resolve_plugin(s, registry, RECOIL_KIND_CONTROLLER, diagnostics);
    diagnostics.throw_if_any();
    t.trigger = trained_plugin(trigger);
    t.controller = trained_plugin(controller);
    std::ostringstream config;  // as the trainer writes it into the policy file
    config << toml::toml_formatter(trigger.config.resolved);
    t.trigger_config_toml = config.str();
    return t;
  } catch (const ExportError&) {
    throw;
  } catch (const std::exception& e) {
    throw ExportError(e.what());
  }
}

std::string training_setup_mismatch(const DensePolicy& p, const TrainingSetup& t) {
  const std::string policy = p.source_file;
  auto differs = [&](const std::string& key, const std::string& scenario, const std::string& recorded) {
    std::ostringstream text;  // (a stream: GCC 12 warns falsely on chained string +)
    text << t.scenario_file << ": " << key << " = " << scenario << ", but " << policy << " was trained with "
         << recorded << " (give the scenario it was trained in, with the --set overrides of its training)";
    return text.str();
  };
  auto quoted = [](const std::string& text) {
    std::ostringstream out;
    out << "'" << text << "'";
    return out.str();
  };
  auto braced = [](const std::string& text) {
    std::ostringstream out;
    out << "{" << one_line(text) << "}";
    return out.str();
  };
  if (static_cast<int64_t>(t.history_steps) != p.history_steps)
    return differs("observation.history_steps", std::to_string(t.history_steps), std::to_string(p.history_steps));
  if (!same(t.policy_dt_s, p.policy_dt_s))
    return differs("timing.policy_dt_s", exact_text(t.policy_dt_s), exact_text(p.policy_dt_s));
  if (!same(t.max_collective_thrust_n, p.max_collective_thrust_n))
    return differs("action.max_collective_thrust_n", exact_text(t.max_collective_thrust_n),
                   exact_text(p.max_collective_thrust_n));
  if (!same(t.max_body_rate_rad_s, p.max_body_rate_rad_s))
    return differs("action.max_body_rate_rad_s", exact_text(t.max_body_rate_rad_s), exact_text(p.max_body_rate_rad_s));
  const bool scenario_warns = t.trigger.name != "none";
  if (scenario_warns != p.observes_trigger)
    return differs("trigger.plugin", quoted(t.trigger.name),
                   p.observes_trigger ? "a trigger it observes" : "no trigger (it never observed o_t)");
  if (!p.trigger_plugin.empty() && p.trigger_plugin != t.trigger.name)
    return differs("trigger.plugin", quoted(t.trigger.name), quoted(p.trigger_plugin));
  if (!p.trigger_plugin.empty() && p.trigger_config_toml != t.trigger_config_toml)
    return differs("trigger.config", braced(t.trigger_config_toml), braced(p.trigger_config_toml));
  if (!p.disturbance_plugin.empty() && p.disturbance_plugin != t.disturbance_names)
    return differs("disturbance.plugin", quoted(t.disturbance_names), quoted(p.disturbance_plugin));
  return "";
}

}  // namespace recoil::deploy
