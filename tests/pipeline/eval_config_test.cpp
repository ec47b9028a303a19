// EvalConfig: [eval] read with strict keys and file:line errors, policy
// choices and their settings typed once, and each policy's scenario resolved
// from the one read of the file with the precedence `recoil eval` always had.
#include <gtest/gtest.h>

#include <sstream>

#include "recoil/pipeline/eval_config.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "test_support.hpp"

namespace {

using recoil::test::ScratchDir;
namespace pipeline = recoil::pipeline;

std::string write(const ScratchDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir / name;
  recoil::test::write_file(path, text);
  return path;
}

TEST(EvalConfig, ReadsEpisodesPoliciesPathsNearTheScenarioAndTypedSettings) {
  ScratchDir dir("eval_config");
  write(dir, "p.pt", "not read here");
  write(dir, "log.csv", "samples,mean_return\n1,2\n");
  const std::string file = write(dir, "s.toml",
                                 "[eval]\nepisodes = 3\n[[eval.policy]]\nname = \"A\"\nfile = \"p.pt\"\ntrain_log = \"log.csv\"\n"
                                 "set = [\"observation.history_steps=10\", \"trigger.config.level=0.5\", \"trigger.plugin=countdown\"]\n"
                                 "[[eval.policy]]\nname = \"B\"\nfile = \"plugin:position_hold,position_gain_per_s2=0.8\"\n");
  const auto config = pipeline::read_eval_config(recoil::load_scenario(file));
  EXPECT_EQ(config.episodes, 3u);
  ASSERT_EQ(config.policies.size(), 2u);
  const auto& a = config.policies[0];
  EXPECT_EQ(a.source, pipeline::PolicySource::policy_file);
  EXPECT_EQ(a.path, dir / "p.pt");
  EXPECT_EQ(a.train_log, dir / "log.csv");
  ASSERT_EQ(a.settings.size(), 3u);
  EXPECT_EQ(a.settings[0].key, "observation.history_steps");
  EXPECT_EQ(std::get<int64_t>(a.settings[0].value), 10);
  EXPECT_DOUBLE_EQ(std::get<double>(a.settings[1].value), 0.5);
  EXPECT_EQ(std::get<std::string>(a.settings[2].value), "countdown");  // a bare word is a string
  EXPECT_EQ(a.settings[0].given, "observation.history_steps=10");
  const auto& b = config.policies[1];
  EXPECT_EQ(b.source, pipeline::PolicySource::plugin);
  EXPECT_EQ(b.path, "position_hold");
  ASSERT_EQ(b.plugin_config.size(), 1u);
  EXPECT_EQ(b.plugin_config[0].key, "policy.config.position_gain_per_s2");
  EXPECT_DOUBLE_EQ(std::get<double>(b.plugin_config[0].value), 0.8);
  EXPECT_TRUE(b.policy_file().empty());
}

TEST(EvalConfig, AnUnknownKeyIsAnErrorWithFileLineAndDidYouMean) {
  ScratchDir dir("eval_config");
  const std::string file = write(dir, "s.toml", "[eval]\nepisode = 3\n[[eval.policy]]\nname = \"A\"\nfiel = \"x.pt\"\n");
  const auto errors = recoil::test::scenario_errors([&] { pipeline::read_eval_config(recoil::load_scenario(file)); });
  EXPECT_SOME_MESSAGE(errors, file + ":2: eval.episode: unknown key (did you mean 'episodes'?)");
  EXPECT_SOME_MESSAGE(errors, file + ":5: eval.policy[0].fiel: unknown key (did you mean 'file'?)");
}

TEST(EvalConfig, ASettingThatDecidesTheEpisodesIsRefusedAtItsLine) {
  ScratchDir dir("eval_config");
  const std::string file =
      write(dir, "s.toml", "[eval]\n[[eval.policy]]\nname = \"A\"\nfile = \"plugin:position_hold\"\nset = [\"shot.lead_time_s=1\"]\n");
  const auto errors = recoil::test::scenario_errors([&] { pipeline::read_eval_config(recoil::load_scenario(file)); });
  EXPECT_SOME_MESSAGE(errors, file + ":5: eval.policy[0].set: A: policy override 'shot.lead_time_s=1': shot.* decides");
}

TEST(EvalConfig, OutOfRangeEpisodesAndAMissingFileAreErrorsWithFileLine) {
  ScratchDir dir("eval_config");
  const std::string file = write(dir, "s.toml", "[eval]\nepisodes = 0\n[[eval.policy]]\nname = \"A\"\nfile = \"none.pt\"\n");
  const auto errors = recoil::test::scenario_errors([&] { pipeline::read_eval_config(recoil::load_scenario(file)); });
  EXPECT_SOME_MESSAGE(errors, file + ":2: eval.episodes");
  EXPECT_SOME_MESSAGE(errors, file + ":5: eval.policy[0].file: A: no file");
}

TEST(PolicyChoice, CommandLineFormsAndPolicySetsAreTyped) {
  std::vector<pipeline::PolicyChoice> policies = {pipeline::parse_policy_choice("h=plugin:position_hold"),
                                                  pipeline::parse_policy_choice("s=/tmp/x_policy.so")};
  EXPECT_EQ(policies[1].source, pipeline::PolicySource::shared_object);
  pipeline::add_policy_setting(policies, "h:observation.history_steps=2");
  ASSERT_EQ(policies[0].settings.size(), 1u);
  EXPECT_EQ(std::get<int64_t>(policies[0].settings[0].value), 2);
  EXPECT_THROW(pipeline::add_policy_setting(policies, "nobody:observation.history_steps=2"), std::invalid_argument);
  EXPECT_THROW(pipeline::add_policy_setting(policies, "h:reward.max_error_m=2"), std::invalid_argument);
  EXPECT_THROW(pipeline::parse_policy_choice("no_equals_sign"), std::invalid_argument);
  EXPECT_THROW(pipeline::parse_policy_choice("x=/no/such/policy.pt"), std::invalid_argument);
  EXPECT_THROW(pipeline::parse_setting("a.b={c = 1}", "--set"), std::invalid_argument);  // a table
}

TEST(ScenarioSource, APolicysOwnSettingWinsOverTheSharedSetAndEachPolicyGetsOneEnvPerEpisode) {
  const std::string file = recoil::test::source_path("scenarios/hover_one_shot.toml");
  const pipeline::ScenarioSource source(file, {"observation.history_steps=5", "scenario.threads=1"});
  EXPECT_EQ(source.shared().observation.history_steps, 5u);
  pipeline::PolicyChoice hold = pipeline::parse_policy_choice("h=plugin:position_hold,position_gain_per_s2=0.8");
  pipeline::add_policy_setting(hold, "observation.history_steps=2");
  const recoil::Scenario flown = source.for_policy(hold, 7);
  EXPECT_EQ(flown.observation.history_steps, 2u);  // the policy's own, applied after --set
  EXPECT_EQ(flown.threads, 1u);
  EXPECT_EQ(flown.num_envs, 7u);
  EXPECT_EQ(flown.episodes, 1u);
  EXPECT_EQ(flown.policy.name_or_path, "position_hold");
  EXPECT_DOUBLE_EQ(flown.policy.config["position_gain_per_s2"].value_or(0.0), 0.8);
  // The same as the strings `recoil eval` used to build.
  const recoil::Scenario by_text =
      recoil::load_scenario(file, {"observation.history_steps=5", "scenario.threads=1", "policy.plugin=\"position_hold\"",
                                   "policy.config.position_gain_per_s2=0.8", "observation.history_steps=2",
                                   "scenario.envs=7", "scenario.episodes=1"});
  std::ostringstream a, b;
  a << by_text.resolved;
  b << flown.resolved;
  EXPECT_EQ(a.str(), b.str());
}

}  // namespace

namespace {

// The errors of the policy slot as the evaluation's VecEnv meets them.
std::vector<std::string> policy_errors(const recoil::Scenario& s) {
  auto registry = recoil::test::registry();
  recoil::Diagnostics d;
  recoil::resolve_plugin(s, registry, s.policy, RECOIL_KIND_POLICY, d);
  return d.messages();
}

}  // namespace

TEST(ScenarioSource, EachSettingsMessageNamesTheOptionThatGaveIt) {
  const std::string file = recoil::test::source_path("scenarios/hover_one_shot.toml");
  const pipeline::ScenarioSource source(file, {});
  std::vector<pipeline::PolicyChoice> policies = {pipeline::parse_policy_choice("h=plugin:position_hold")};
  pipeline::add_policy_setting(policies, "h:observation.history_stepz=2");
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { source.for_policy(policies[0], 2); }),
                      "--policy-set h: observation.history_stepz: unknown key");
  const pipeline::PolicyChoice keyed = pipeline::parse_policy_choice("k=plugin:position_hold,position_gian_per_s2=1");
  EXPECT_SOME_MESSAGE(policy_errors(source.for_policy(keyed, 2)),
                      "--policy k=plugin:position_hold,position_gian_per_s2=1: policy.config.position_gian_per_s2: unknown key");
  // [[eval.policy]] set = [...]: the scenario file's line.
  ScratchDir dir("setting_origins");
  const std::string with_eval = write(dir, "s.toml",
                                      "[eval]\nepisodes = 2\n[[eval.policy]]\nname = \"A\"\nfile = \"plugin:position_hold\"\n"
                                      "set = [\"observation.history_stepz=1\"]\n");
  const pipeline::ScenarioSource own(with_eval, {});
  const pipeline::EvalConfig config = pipeline::read_eval_config(own.shared());
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { own.for_policy(config.policies.at(0), 2); }),
                      with_eval + ":6: observation.history_stepz: unknown key");
}
