#include "recoil/learning/train_config.hpp"

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "learning_fixture.hpp"
#include "recoil/core/diagnostics.hpp"

namespace recoil::learning {
namespace {

TEST(TrainConfig, DefaultsAreRlGamesPositionControlSettings) {
  const TrainConfig c = read_train_config(parse_scenario("[scenario]\nenvs = 1024\n", "t.toml"));
  EXPECT_EQ(c.num_envs, 1024u);
  EXPECT_EQ(c.horizon_steps, 32u);
  EXPECT_EQ(c.minibatch_size, 8192u);
  EXPECT_EQ(c.mini_epochs, 4u);
  EXPECT_DOUBLE_EQ(c.gamma, 0.99);
  EXPECT_DOUBLE_EQ(c.gae_lambda, 0.95);
  EXPECT_DOUBLE_EQ(c.clip_ratio, 0.2);
  EXPECT_DOUBLE_EQ(c.kl_threshold, 0.016);
  EXPECT_DOUBLE_EQ(c.learning_rate, 1e-4);
  EXPECT_EQ(c.schedule, LearningRateSchedule::adaptive);
  EXPECT_DOUBLE_EQ(c.entropy_coefficient, 1e-4);
  EXPECT_DOUBLE_EQ(c.critic_coefficient, 2.0);
  EXPECT_DOUBLE_EQ(c.max_grad_norm, 1.0);
  EXPECT_DOUBLE_EQ(c.bounds_loss_coefficient, 1e-4);
  EXPECT_TRUE(c.normalize_value);
  EXPECT_TRUE(c.normalize_observation);
  EXPECT_EQ(c.hidden_sizes, (std::vector<int64_t>{256, 256, 256}));
  EXPECT_EQ(c.activation, Activation::elu);
  EXPECT_EQ(c.epochs, 1000u);
  ASSERT_NE(c.resolved.get("hidden_sizes"), nullptr);
  ASSERT_NE(c.resolved.get("kl_threshold"), nullptr);
}

TEST(TrainConfig, ReadsEveryOverride) {
  const TrainConfig c = read_train_config(parse_scenario(
      "[scenario]\nenvs = 64\nseed = 9\n[train]\nhidden_sizes = [64, 32]\nactivation = \"tanh\"\nminibatch_size = 512\n",
      "t.toml", {"train.epochs=7", "train.learning_rate_schedule=constant"}));
  EXPECT_EQ(c.hidden_sizes, (std::vector<int64_t>{64, 32}));
  EXPECT_EQ(c.activation, Activation::tanh);
  EXPECT_EQ(c.epochs, 7u);
  EXPECT_EQ(c.minibatch_size, 512u);
  EXPECT_EQ(c.schedule, LearningRateSchedule::constant);
  EXPECT_EQ(c.seed, 9u);
}

TEST(TrainConfig, ErrorsNameFileLineAndKey) {
  const std::string text =
      "[scenario]\nenvs = 64\n[train]\nhorizon_steps = 32\ngama = 0.9\nclip_ratio = -1\nhidden_sizes = [64, \"x\"]\n"
      "activation = \"swish\"\nepochs = 1.5\n";
  const std::string m = test::scenario_error_messages([&] { read_train_config(parse_scenario(text, "t.toml")); });
  EXPECT_NE(m.find("t.toml:5: train.gama: unknown key (did you mean 'gamma'?)"), std::string::npos) << m;
  EXPECT_NE(m.find("t.toml:6: train.clip_ratio: must be in (0, 10]"), std::string::npos) << m;
  EXPECT_NE(m.find("t.toml:7: train.hidden_sizes: expected an array"), std::string::npos) << m;
  EXPECT_NE(m.find("t.toml:8: train.activation: \"swish\" is not one of"), std::string::npos) << m;
  EXPECT_NE(m.find("t.toml:9: train.epochs: expected an integer"), std::string::npos) << m;
}

TEST(TrainConfig, AnAnnealingMustStartBeforeTheLastEpoch) {
  const std::string m = test::scenario_error_messages([] {
    read_train_config(parse_scenario("[scenario]\nenvs = 64\n[train]\nepochs = 100\nlearning_rate_anneal_from_epoch = 100\n"
                                     "learning_rate_anneal_final_scale = 1.5\n",
                                     "t.toml"));
  });
  EXPECT_NE(m.find("t.toml:5: train.learning_rate_anneal_from_epoch: must be below train.epochs (100)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("t.toml:6: train.learning_rate_anneal_final_scale: must be in [0, 1]"), std::string::npos) << m;
  const TrainConfig c = read_train_config(parse_scenario(
      "[scenario]\nenvs = 1024\n[train]\nepochs = 100\nlearning_rate_anneal_from_epoch = 60\n", "t.toml"));
  EXPECT_EQ(c.learning_rate_anneal_from_epoch, 60u);
  EXPECT_DOUBLE_EQ(c.learning_rate_anneal_final_scale, 0.1);
}

TEST(TrainConfig, QualityTargetsNeedTheirChecksAndOneConditionTargetPerCondition) {
  const std::string m = test::scenario_error_messages([] {
    read_train_config(parse_scenario("[scenario]\nenvs = 64\n[train]\nquality_metric = \"target_ratio\"\n"
                                     "quality_conditions = [\"action.latency_steps=[2, 2]\"]\n"
                                     "[train.quality_targets]\ncondition_p_norm_m = [0.6, 0.4]\n",
                                     "t.toml"));
  });
  EXPECT_NE(m.find("t.toml:7: train.quality_targets.condition_p_norm_m: 2 targets for 1 train.quality_conditions"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("train.quality_targets: needs train.quality_scenario"), std::string::npos) << m;
  const std::string none = test::scenario_error_messages([] {
    read_train_config(parse_scenario("[scenario]\nenvs = 64\n[train]\nquality_metric = \"target_ratio\"\n", "t.toml"));
  });
  EXPECT_NE(none.find("t.toml:4: train.quality_metric: \"target_ratio\" needs at least one target"), std::string::npos)
      << none;
  const std::string negative = test::scenario_error_messages([] {
    read_train_config(parse_scenario(
        "[scenario]\nenvs = 64\n[train.quality_targets]\np_x_m = -0.1\ncondition_p_norm_m = [0.5, \"x\"]\n", "t.toml"));
  });
  EXPECT_NE(negative.find("t.toml:4: train.quality_targets.p_x_m: must be in [0, 100]"), std::string::npos) << negative;
  EXPECT_NE(negative.find("t.toml:5: train.quality_targets.condition_p_norm_m: expected an array of metres"),
            std::string::npos)
      << negative;
}

TEST(TrainConfig, AnActorAverageIsZeroOrAtLeastOneEpochAndNeedsTheChecks) {
  const std::string m = test::scenario_error_messages([] {
    read_train_config(parse_scenario("[scenario]\nenvs = 64\n[train]\nquality_actor_average_epochs = 0.5\n", "t.toml"));
  });
  EXPECT_NE(m.find("t.toml:4: train.quality_actor_average_epochs: 0 (off) or at least 1 epoch"), std::string::npos) << m;
  EXPECT_NE(m.find("train.quality_actor_average_epochs: needs train.quality_scenario"), std::string::npos) << m;
  const std::string negative = test::scenario_error_messages([] {
    read_train_config(parse_scenario("[scenario]\nenvs = 64\n[train]\nquality_actor_average_epochs = -1\n", "t.toml"));
  });
  EXPECT_NE(negative.find("t.toml:4: train.quality_actor_average_epochs: must be in [0, 10000]"), std::string::npos)
      << negative;
}

TEST(TrainConfig, FlyingTheMembersAgainNeedsTheChecksAndASeedOfItsOwn) {
  const std::string no_seed = test::scenario_error_messages([] {
    read_train_config(
        parse_scenario("[scenario]\nenvs = 256\n[train]\npopulation_selection_episodes = 128\n", "t.toml"));
  });
  EXPECT_NE(no_seed.find("t.toml:4: train.population_selection_episodes: needs train.quality_scenario"),
            std::string::npos)
      << no_seed;
  EXPECT_NE(no_seed.find("train.population_selection_episodes: needs train.population_selection_seed (> 0)"),
            std::string::npos)
      << no_seed;
  const std::string protocol = "quality_scenario = \"" + std::string(RECOIL_SOURCE_DIR) + "/scenarios/paper.toml\"\n";
  const std::string same_seed = test::scenario_error_messages([&] {
    read_train_config(parse_scenario("[scenario]\nenvs = 256\n[train]\n" + protocol +
                                         "quality_seed = 42\npopulation_selection_episodes = 128\n"
                                         "population_selection_seed = 42\n",
                                     "t.toml"));
  });
  EXPECT_NE(same_seed.find("t.toml:7: train.population_selection_seed: is train.quality_seed"), std::string::npos)
      << same_seed;
  const TrainConfig c = read_train_config(parse_scenario("[scenario]\nenvs = 256\n[train]\n" + protocol +
                                                             "quality_seed = 42\npopulation_selection_episodes = 128\n"
                                                             "population_selection_seed = 43\n",
                                                         "t.toml"));
  EXPECT_EQ(c.population_selection_episodes, 128u);
  EXPECT_EQ(c.population_selection_seed, 43u);
}

TEST(TrainConfig, MinibatchMustDivideTheBatch) {
  EXPECT_THROW(read_train_config(parse_scenario("[scenario]\nenvs = 10\n[train]\nhorizon_steps = 3\nminibatch_size = 7\n",
                                                "t.toml")),
               ScenarioError);
}

}  // namespace
// docs/scenarios.md documents every [train] key the reader accepts, and no other.
TEST(TrainConfig, EveryKeyIsDocumentedInScenariosMd) {
  const TrainConfig c = read_train_config(parse_scenario("[scenario]\nenvs = 1024\n", "t.toml"));
  std::set<std::string> keys;
  for (const auto& [key, value] : c.resolved) keys.insert(std::string(key.str()));
  // Keys resolved only when given (a training without stages writes no curriculum).
  const TrainConfig staged = read_train_config(parse_scenario(
      "[scenario]\nenvs = 1024\n[train]\nepochs = 10\n[[train.curriculum]]\nfrom_epoch = 5\nset = []\n", "t.toml"));
  ASSERT_TRUE(staged.resolved.contains("curriculum"));
  for (const auto& [key, value] : staged.resolved) keys.insert(std::string(key.str()));
  ASSERT_GE(keys.size(), 25u);

  std::ifstream file(std::string(RECOIL_SOURCE_DIR) + "/docs/scenarios.md");
  ASSERT_TRUE(file) << "docs/scenarios.md";
  std::stringstream text;
  text << file.rdbuf();
  const std::string doc = text.str();
  const size_t start = doc.find("## `[train]`");
  ASSERT_NE(start, std::string::npos);
  const std::string section = doc.substr(start, doc.find("\n## ", start + 1) - start);
  std::set<std::string> documented;
  const std::regex row(R"(\n\| `([a-z_]+)`(, `([a-z_]+)`)? \|)");
  for (auto it = std::sregex_iterator(section.begin(), section.end(), row); it != std::sregex_iterator(); ++it) {
    documented.insert((*it)[1]);
    if ((*it)[3].matched) documented.insert((*it)[3]);
  }
  for (const auto& k : keys) EXPECT_TRUE(documented.count(k)) << "train." << k << " is not in docs/scenarios.md";
  for (const auto& k : documented) EXPECT_TRUE(keys.count(k)) << "docs/scenarios.md lists train." << k << ", which no reader accepts";
}

}  // namespace recoil::learning
