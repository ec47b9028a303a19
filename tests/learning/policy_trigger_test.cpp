// policy.pt records the trigger a policy was trained with; flying it under
// another one is named, and a policy that never saw a trigger is never warned.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "recoil/learning/policy_file.hpp"

namespace recoil::learning {
namespace {

PolicyDescription trained_with(const std::string& plugin, const std::string& config, bool observes = true) {
  PolicyDescription d;
  d.observes_trigger = observes;
  d.trigger_plugin = plugin;
  d.trigger_config_toml = config;
  return d;
}

TEST(PolicyTrigger, SameTriggerAndConfigurationIsNoMismatch) {
  EXPECT_EQ(trigger_mismatch(trained_with("pulse", "level = 1.0"), "pulse", "level = 1.0"), "");
}

TEST(PolicyTrigger, OtherPluginOrOtherConfigurationIsNamed) {
  EXPECT_EQ(trigger_mismatch(trained_with("pulse", "level = 1.0"), "countdown", "level = 1.0"),
            "trained with trigger 'pulse', flies under 'countdown'");
  const std::string m = trigger_mismatch(trained_with("pulse", "level = 1.0"), "pulse", "level = 0.5");
  EXPECT_NE(m.find("level = 1.0"), std::string::npos) << m;
  EXPECT_NE(m.find("level = 0.5"), std::string::npos) << m;
}

TEST(PolicyTrigger, PolicyThatNeverObservesATriggerIsNeverWarned) {
  EXPECT_EQ(trigger_mismatch(trained_with("none", "", false), "pulse", "level = 1.0"), "");
}

TEST(PolicyTrigger, FileWithoutARecordedTriggerSaysSo) {
  EXPECT_NE(trigger_mismatch(trained_with("", ""), "pulse", "level = 1.0").find("does not record"), std::string::npos);
}

TEST(PolicyTrigger, TriggerSurvivesSaveAndLoad) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("policy_trigger_" + std::to_string(::getpid()) + ".pt")).string();
  PolicyDescription d = trained_with("countdown", "level = 2.0");
  d.hidden_sizes = {4};
  d.max_collective_thrust_n = 30;
  d.max_body_rate_rad_s = 3;
  d.policy_dt_s = 0.01;
  Mlp actor(d.observation_size, d.hidden_sizes, d.action_size, d.activation);
  save_policy_file(path, d, actor, std::vector<double>(19, 0.0), std::vector<double>(19, 1.0));
  const PolicyFile loaded = load_policy_file(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.description.trigger_plugin, "countdown");
  EXPECT_EQ(loaded.description.trigger_config_toml, "level = 2.0");
}

}  // namespace
}  // namespace recoil::learning
