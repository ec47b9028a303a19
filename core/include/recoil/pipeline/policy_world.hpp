// What a policy.pt records of the world it was trained in, and how that world
// compares with the one an evaluation flies. No libtorch here: the learning
// library reads the file (learning/policy_trigger.hpp) and hands the pipeline
// this record, once per file.
//
// "The world" is what describes the drone and its cannon, apart from any
// protocol: [airframe], the [[disturbance]] entries, [trigger], the action
// limits and scaling, [controller], timing.policy_dt_s and physics_substeps,
// observation.history_steps, shot.lead_time_s (and [payload] where a
// scenario has one). Each plugin slot with its plugin's resolved configuration.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace recoil {
class VecEnv;
}

namespace recoil::pipeline {

struct PolicyRecord {
  std::string file;  // the policy.pt, as read
  // What every policy file records: the actions' meaning, the history, the trigger.
  double max_collective_thrust_n = 0, max_body_rate_rad_s = 0, policy_dt_s = 0;
  uint32_t history_steps = 0;
  bool observes_trigger = true;
  std::string trigger_plugin, trigger_config_toml;  // "" when not recorded
  std::string disturbance_plugin;                   // "+"-joined names, "" when not recorded
  // The training world, world_of(); empty for a file written before policy
  // files recorded it: then training_world() builds what the file does carry.
  toml::table world;
};

// Reads one policy file's record; throws (naming the file) for a bad file.
using PolicyRecordReader = std::function<PolicyRecord(const std::string& policy_file)>;

// The world sections of a resolved scenario (rollout.hpp resolved_scenario:
// each plugin slot with its plugin's resolved config). `disturbance` is always
// an array of tables, one per entry.
toml::table world_of(const toml::table& resolved_scenario);
toml::table world_of(VecEnv& env);
// The world as the TOML text a policy file stores.
std::string world_toml(const toml::table& world);

// The world a policy was trained in: its recorded world, or for an older file
// the part its other entries carry (action scaling, policy rate, history,
// trigger, disturbance names).
toml::table training_world(const PolicyRecord& record);

// "" when `flown` (world_of the evaluation's resolved scenario) is the world
// the policy was trained in, else one line naming each difference. Numbers
// agree within a relative 1e-6 (configuration values, not measurements); a
// key the record does not hold is not compared; a policy that never observed
// a trigger is not compared on its trigger.
std::string world_mismatch(const PolicyRecord& record, const toml::table& flown);

// "trained with recoil_impulse, warned by pulse", "trained without a
// disturbance, no warning": for the training-curve legend; "" when not recorded.
std::string training_conditions(const PolicyRecord& record);

}  // namespace recoil::pipeline
