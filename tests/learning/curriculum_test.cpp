#include "recoil/learning/curriculum.hpp"

#include <string>

#include <gtest/gtest.h>

#include "learning_fixture.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/learning/train_config.hpp"

namespace recoil::learning {
namespace {

const char* kTwoStages = R"(
[scenario]
envs = 8
[shot]
false_alarm_probability = 0.0
[train]
epochs = 300
minibatch_size = 256
[[train.curriculum]]
from_epoch = 100
set = ["shot.false_alarm_probability=0.1", "reward.squared_error_weight_per_m2=3.0"]
[[train.curriculum]]
from_epoch = 200
set = ["shot.false_alarm_probability=0.2"]
)";

TEST(Curriculum, NoStagesLeaveTheResolvedTrainTableAsBefore) {
  const TrainConfig c = read_train_config(parse_scenario("[scenario]\nenvs = 8\n[train]\nepochs = 10\nminibatch_size = 256\n", "t.toml"));
  EXPECT_TRUE(c.curriculum.empty());
  EXPECT_EQ(c.resolved.get("curriculum"), nullptr);
}

TEST(Curriculum, StagesAreReadInOrderAndResolved) {
  const TrainConfig c = read_train_config(parse_scenario(kTwoStages, "t.toml"));
  ASSERT_EQ(c.curriculum.size(), 2u);
  EXPECT_EQ(c.curriculum[0].from_epoch, 100u);
  EXPECT_EQ(c.curriculum[0].set.size(), 2u);
  EXPECT_EQ(c.curriculum[1].set, (std::vector<std::string>{"shot.false_alarm_probability=0.2"}));
  ASSERT_NE(c.resolved.get("curriculum"), nullptr);
  EXPECT_EQ(c.resolved.get("curriculum")->as_array()->size(), 2u);
}

TEST(Curriculum, AStageIsInForceForEnvironmentsBuiltAfterItsEpoch) {
  const std::vector<CurriculumStage> stages = {{100, {}}, {200, {}}};
  EXPECT_EQ(curriculum_stages_at(stages, 0), 0u);
  EXPECT_EQ(curriculum_stages_at(stages, 99), 0u);
  EXPECT_EQ(curriculum_stages_at(stages, 100), 1u);
  EXPECT_EQ(curriculum_stages_at(stages, 199), 1u);
  EXPECT_EQ(curriculum_stages_at(stages, 250), 2u);
  EXPECT_TRUE(curriculum_starts_after(stages, 100));
  EXPECT_TRUE(curriculum_starts_after(stages, 200));
  EXPECT_FALSE(curriculum_starts_after(stages, 150));
  EXPECT_FALSE(curriculum_starts_after({}, 100));
}

TEST(Curriculum, StagesAreCumulativeOverrides) {
  const Scenario base = parse_scenario(kTwoStages, "t.toml");
  const std::vector<Scenario> s = curriculum_scenarios(base, read_train_config(base).curriculum);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].shot.false_alarm_probability, 0.0);
  EXPECT_DOUBLE_EQ(s[0].reward.squared_error_weight_per_m2, 0.0);
  EXPECT_DOUBLE_EQ(s[1].shot.false_alarm_probability, 0.1);
  EXPECT_DOUBLE_EQ(s[1].reward.squared_error_weight_per_m2, 3.0);
  EXPECT_DOUBLE_EQ(s[2].shot.false_alarm_probability, 0.2);       // the later stage wins
  EXPECT_DOUBLE_EQ(s[2].reward.squared_error_weight_per_m2, 3.0);  // the earlier stage's still holds
}

TEST(Curriculum, AStageThatChangesWhatThePolicyCommandsIsRefusedNamingIt) {
  const Scenario base = parse_scenario(std::string(kTwoStages) +
                                           "[[train.curriculum]]\nfrom_epoch = 250\n"
                                           "set = [\"action.max_body_rate_rad_s=6\"]\n",
                                       "t.toml");
  const std::string text =
      test::scenario_error_messages([&] { curriculum_scenarios(base, read_train_config(base).curriculum); });
  EXPECT_NE(text.find("train.curriculum[2]"), std::string::npos) << text;
  EXPECT_NE(text.find("action.max_body_rate_rad_s"), std::string::npos) << text;
}

TEST(Curriculum, BadStagesAreErrorsNamingTheKey) {
  const char* text = R"(
[scenario]
envs = 8
[train]
epochs = 300
minibatch_size = 256
[[train.curriculum]]
from_epoch = 200
set = ["shot.false_alarm_probability=0.1"]
[[train.curriculum]]
from_epoch = 100
set = ["no equals sign"]
[[train.curriculum]]
from_epoch = 300
sett = []
[[train.curriculum]]
from_epoch = 299
set = ["train.epochs=10"]
)";
  const std::string messages =
      test::scenario_error_messages([&] { read_train_config(parse_scenario(text, "t.toml")); });
  EXPECT_NE(messages.find("train.curriculum[1].set"), std::string::npos) << messages;
  EXPECT_NE(messages.find("train.curriculum[2].from_epoch"), std::string::npos) << messages;
  EXPECT_NE(messages.find("train.curriculum[2].sett: unknown key"), std::string::npos) << messages;
  EXPECT_NE(messages.find("train.curriculum[3].set: train.epochs=10: a stage sets the episodes"), std::string::npos)
      << messages;
}

}  // namespace
}  // namespace recoil::learning
