#include <atomic>

#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/policy_trigger.hpp"

namespace recoil::learning {

namespace {
std::atomic<long> reads{0};
}

pipeline::PolicyRecord read_policy_record(const std::string& policy_file) {
  ++reads;
  const PolicyDescription d = load_policy_file(policy_file).description;
  pipeline::PolicyRecord r;
  r.file = policy_file;
  r.max_collective_thrust_n = d.max_collective_thrust_n;
  r.max_body_rate_rad_s = d.max_body_rate_rad_s;
  r.policy_dt_s = d.policy_dt_s;
  r.history_steps = static_cast<uint32_t>(d.history_steps);
  r.observes_trigger = d.observes_trigger;
  r.trigger_plugin = d.trigger_plugin;
  r.trigger_config_toml = d.trigger_config_toml;
  r.disturbance_plugin = d.disturbance_plugin;
  if (!d.world_toml.empty()) {
    try {
      r.world = toml::parse(d.world_toml);
    } catch (const toml::parse_error& e) {
      throw PolicyFileError(policy_file + ": its world record is not TOML: " + std::string(e.description()));
    }
  }
  return r;
}

long policy_record_reads() { return reads.load(); }

}  // namespace recoil::learning
