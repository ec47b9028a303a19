// What a pilot needs to know of the scenario a policy was trained in, as
// plain typed values: the airframe (mass, rotors), the rate loop and its
// gains, the warning (trigger shape, lead time T_t), the latency, the ranges
// of the initial state and the observation noise. A policy file records only
// part of it (observation, action scaling, policy rate, trigger, disturbance);
// the rest comes from the training scenario given to `recoil export
// --scenario`, which is checked against what the policy does record.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "recoil/deploy/dense_policy.hpp"

namespace recoil::deploy {

// One configuration key of a plugin, resolved (defaults filled in).
struct PluginSetting {
  std::string key;
  bool is_number = true;
  double number = 0;  // is_number
  std::string text;   // !is_number
  std::string doc;    // the plugin's own one-line description
};

struct TrainedPlugin {
  std::string name, summary;
  std::vector<PluginSetting> settings;
};

struct TrainingSetup {
  std::string scenario_file;             // as given
  std::vector<std::string> overrides;    // the --set KEY=VALUE strings
  std::string scenario_name;

  // The nominal airframe: what the controller and the policy were built for.
  double mass_kg = 0, gravity_m_s2 = 0;
  std::array<double, 3> inertia_kg_m2{};
  std::string rotor_layout;
  std::vector<double> rotor_position_m;  // [3 N], body frame, m
  std::vector<double> rotor_spin;        // [N], +1 or -1
  double thrust_coefficient = 0, yaw_torque_per_thrust_m = 0, max_rotor_speed_rad_s = 0, rotor_time_constant_s = 0;
  // Drawn per episode around the nominal airframe (scale factors; extra rotor lag, s).
  std::array<double, 2> mass_scale{1, 1}, inertia_scale{1, 1}, thrust_coefficient_scale{1, 1};
  std::array<double, 2> extra_rotor_time_constant_s{0, 0};

  double policy_dt_s = 0;
  uint32_t physics_substeps = 1;
  double max_collective_thrust_n = 0, max_body_rate_rad_s = 0, yaw_rate_rad_s = 0;
  uint32_t latency_min_steps = 0, latency_max_steps = 0;

  uint32_t history_steps = 0;
  double position_noise_m = 0, velocity_noise_m_s = 0, attitude_noise = 0, body_rate_noise_rad_s = 0;
  // Uniform half-ranges of the initial state around hover at the set point.
  std::array<double, 3> initial_position_m{}, initial_velocity_m_s{}, initial_attitude_rad{}, initial_body_rate_rad_s{};

  bool shot_enabled = true;
  double lead_time_s = 0, jitter_s = 0, fire_time_min_s = 0, fire_time_max_s = 0;
  double false_alarm_probability = 0, unannounced_probability = 0;
  std::array<double, 2> lead_error_s{0, 0};

  std::string disturbance_names;  // "recoil_impulse", "a+b"
  TrainedPlugin trigger, controller;
  std::string trigger_config_toml;  // the trigger's resolved configuration, as `recoil train` records it

  uint32_t rotor_count() const { return static_cast<uint32_t>(rotor_spin.size()); }
  double hover_thrust_n() const { return mass_kg * gravity_m_s2; }
  double max_rotor_thrust_n() const { return thrust_coefficient * max_rotor_speed_rad_s * max_rotor_speed_rad_s; }
  double rate_loop_dt_s() const { return policy_dt_s / physics_substeps; }
};

// Reads the scenario (with its --set overrides) and its trigger's and
// controller's resolved configurations (the plugins are opened, as `recoil
// validate` does). Throws ExportError with the scenario's own diagnostics.
TrainingSetup load_training_setup(const std::string& scenario_file, const std::vector<std::string>& overrides);

// "" if the setup agrees with everything the policy file records; else one
// line naming the first key that differs, its value in each.
std::string training_setup_mismatch(const DensePolicy& policy, const TrainingSetup& setup);

}  // namespace recoil::deploy
