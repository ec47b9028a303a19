// policy.pt: what the `mlp` policy plugin needs to fly a trained policy, and
// nothing of the training. A libtorch archive (zip) holding
//   format = "recoil-mlp-policy", format_version,
//   observation_size, history_steps, action_size, hidden_sizes, activation,
//   observes_trigger, the action scaling and policy rate it was trained with,
//   normalize_observation, observation_mean / observation_variance (float64)
//   and observation_clip,
//   the actor MLP's weights ("actor"),
//   and, since recoil 0.2, "world": the training world as TOML (policy_world.hpp).
// The plugin flies the deterministic mean action. A policy trained without a
// trigger (trigger "none": o_t = 0 throughout) reads o_t as 0 whatever the
// scenario's trigger does, so every policy can fly the same evaluation.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/learning/activation.hpp"
#include "recoil/learning/networks.hpp"

namespace recoil::learning {

inline constexpr int64_t kPolicyFormatVersion = 1;
inline constexpr const char* kPolicyFormat = "recoil-mlp-policy";
// What load_policy_file accepts, far beyond any trained network (2 × 64 here,
// 3 × 256 in the paper): a corrupt or hostile header is refused, not allocated.
inline constexpr int64_t kMaxPolicyLayerWidth = 65536;
inline constexpr int64_t kMaxPolicyParameters = 50'000'000;

class PolicyFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PolicyDescription {
  int64_t observation_size = 19;
  int64_t history_steps = 0;
  int64_t action_size = 3;
  std::vector<int64_t> hidden_sizes;
  Activation activation = Activation::elu;
  bool observes_trigger = true;
  double max_collective_thrust_n = 0, max_body_rate_rad_s = 0, policy_dt_s = 0;  // the actions' meaning
  bool normalize_observation = true;  // false: the actor reads raw observations
  double observation_clip = 5.0;
  std::string trained_on;         // free text for people: scenario, plugins, epochs
  // The trigger it was trained with and that trigger's resolved configuration
  // (TOML); "" when not recorded (files written before recoil recorded it).
  std::string trigger_plugin, trigger_config_toml;
  std::string disturbance_plugin;  // what it was trained against ("" when not recorded)
  // The world it was trained in (pipeline/policy_world.hpp world_of) as TOML;
  // "" in files written before recoil recorded it.
  std::string world_toml;
};

struct PolicyFile {
  PolicyDescription description;
  Mlp actor{nullptr};
  std::vector<double> observation_mean, observation_variance;
};

// Writes atomically (temporary file, then rename). Throws PolicyFileError.
void save_policy_file(const std::string& path, const PolicyDescription& description, const Mlp& actor,
                      const std::vector<double>& observation_mean, const std::vector<double>& observation_variance);

// Reads and checks a policy file; every problem is a PolicyFileError naming the file.
PolicyFile load_policy_file(const std::string& path);

// The normalisation the policy was trained with, o_t masked if it never saw a trigger.
ObservationNormalization policy_normalization(const PolicyFile& policy);

}  // namespace recoil::learning
