// policy.pt records the trigger a policy was trained with; flying it under
// another one is named, and a policy that never saw a trigger is never warned.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/policy_trigger.hpp"
#include "recoil/pipeline/policy_world.hpp"

namespace recoil::learning {
namespace {

pipeline::PolicyRecord trained_with(const std::string& plugin, const std::string& config, bool observes = true) {
  pipeline::PolicyRecord r;
  r.observes_trigger = observes;
  r.trigger_plugin = plugin;
  r.trigger_config_toml = config;
  return r;
}

// The world an evaluation flies, reduced to its trigger (the rest is not recorded above).
toml::table flown(const std::string& plugin, const std::string& config) {
  return toml::table{{"trigger", toml::table{{"plugin", plugin}, {"config", toml::parse(config)}}},
                     {"action", toml::table{{"max_collective_thrust_n", 0.0}, {"max_body_rate_rad_s", 0.0}}},
                     {"timing", toml::table{{"policy_dt_s", 0.0}}},
                     {"observation", toml::table{{"history_steps", 0}}}};
}

TEST(PolicyTrigger, SameTriggerAndConfigurationIsNoMismatch) {
  EXPECT_EQ(pipeline::world_mismatch(trained_with("pulse", "level = 1.0"), flown("pulse", "level = 1.0")), "");
}

TEST(PolicyTrigger, OtherPluginOrOtherConfigurationIsNamed) {
  EXPECT_NE(pipeline::world_mismatch(trained_with("pulse", "level = 1.0"), flown("countdown", "level = 1.0"))
                .find("trained with trigger 'pulse', flies under 'countdown'"),
            std::string::npos);
  const std::string m = pipeline::world_mismatch(trained_with("pulse", "level = 1.0"), flown("pulse", "level = 0.5"));
  EXPECT_NE(m.find("trained with trigger 'pulse' configured trigger.config.level 1 → 0.5"), std::string::npos) << m;
}

TEST(PolicyTrigger, PolicyThatNeverObservesATriggerIsNeverWarned) {
  EXPECT_EQ(pipeline::world_mismatch(trained_with("none", "", false), flown("pulse", "level = 1.0")), "");
}

TEST(PolicyTrigger, FileWithoutARecordedTriggerSaysSo) {
  EXPECT_NE(pipeline::world_mismatch(trained_with("", ""), flown("pulse", "level = 1.0")).find("does not record"),
            std::string::npos);
}

TEST(PolicyTrigger, TriggerSurvivesSaveAndLoad) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("policy_trigger_" + std::to_string(::getpid()) + ".pt")).string();
  PolicyDescription d;
  d.trigger_plugin = "countdown";
  d.trigger_config_toml = "level = 2.0";
  d.hidden_sizes = {4};
  d.max_collective_thrust_n = 30;
  d.max_body_rate_rad_s = 3;
  d.policy_dt_s = 0.01;
  Mlp actor(d.observation_size, d.hidden_sizes, d.action_size, d.activation);
  save_policy_file(path, d, actor, std::vector<double>(19, 0.0), std::vector<double>(19, 1.0));
  const pipeline::PolicyRecord loaded = read_policy_record(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.trigger_plugin, "countdown");
  EXPECT_EQ(loaded.trigger_config_toml, "level = 2.0");
}

}  // namespace
}  // namespace recoil::learning
