// Distillation alone (distillation.hpp): teachers read from policy files
// whose actors command constants, so targets and ranges follow by hand.
#include "recoil/learning/distillation.hpp"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::learning {
namespace {

constexpr int64_t kObservation = 19;  // one frame, no history; o_t is entry 18

PolicyDescription description() {
  PolicyDescription d;
  d.observation_size = kObservation;
  d.hidden_sizes = {2};
  d.max_collective_thrust_n = 60;
  d.max_body_rate_rad_s = 3;
  d.policy_dt_s = 0.01;
  d.observation_clip = 2.0;
  return d;
}

// A policy whose mean action is `bias` everywhere; statistics N(0, 1), clip 2.
std::string constant_policy(const std::string& folder, const std::string& name, std::vector<float> bias,
                            PolicyDescription d = description()) {
  Mlp actor(d.observation_size, d.hidden_sizes, 3, d.activation);
  {
    torch::NoGradGuard no_grad;
    for (torch::Tensor& p : actor->parameters()) p.zero_();
    actor->bias(1).copy_(torch::tensor(bias));
  }
  const std::string path = folder + "/" + name + ".pt";
  save_policy_file(path, d, actor, std::vector<double>(d.observation_size, 0.0),
                   std::vector<double>(d.observation_size, 1.0));
  return path;
}

// Row 0 all zeros (inside the clip range, o_t = 0), row 1 with a 3 (outside),
// row 2 with o_t = 1 (inside, warned), row 3 with −1.5 (inside).
void fill(std::vector<float>& observations) {
  std::fill(observations.begin(), observations.end(), 0.0f);
  observations[1 * kObservation + 4] = 3.0f;
  observations[2 * kObservation + 18] = 1.0f;
  observations[3 * kObservation + 0] = -1.5f;
}

std::vector<float> values(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

TEST(Distillation, TheTargetIsTheTeachersClampedActionAndInsideItsClipRange) {
  const std::string folder = test::scratch_folder("teachers");
  TrainConfig config;
  config.teacher_policy_path = constant_policy(folder, "teacher", {0.5f, 2.0f, -0.3f});
  Distillation distillation(config, "train.toml", description(), 4);
  EXPECT_LT(distillation.inside_share(), 0);  // no targets yet
  fill(distillation.observations());
  torch::Tensor target, inside;
  distillation.targets(target, inside);
  for (int64_t row = 0; row < 4; ++row)
    EXPECT_EQ(values(target[row]), (std::vector<float>{0.5f, 1.0f, -0.3f}));  // 2 clamped to 1
  EXPECT_EQ(values(inside), (std::vector<float>{1, 0, 1, 1}));
  EXPECT_DOUBLE_EQ(distillation.inside_share(), 0.75);

  config.teacher_range = TrainConfig::TeacherRange::teacher_during_warning;  // also o_t ≠ 0
  distillation.targets(target, inside);
  EXPECT_EQ(values(inside), (std::vector<float>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(distillation.inside_share(), 0.25);
}

TEST(Distillation, TheFallbackTeachesEverySampleTheRangeLeavesOut) {
  const std::string folder = test::scratch_folder("teachers");
  TrainConfig config;
  config.teacher_policy_path = constant_policy(folder, "teacher", {0.5f, 0.5f, 0.5f});
  config.fallback_teacher_policy_path = constant_policy(folder, "fallback", {-0.25f, -0.25f, -0.25f});
  Distillation distillation(config, "train.toml", description(), 4);
  fill(distillation.observations());
  torch::Tensor target, inside;
  distillation.targets(target, inside);
  EXPECT_EQ(values(target.select(1, 0)), (std::vector<float>{0.5f, -0.25f, 0.5f, 0.5f}));
  EXPECT_EQ(values(inside), (std::vector<float>{1, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(distillation.inside_share(), 0.75);
}

TEST(Distillation, TheWeightFadesLinearlyFromTheFirstActorUpdateToTheLastEpoch) {
  TrainConfig config;
  config.teacher_weight = 10;
  EXPECT_EQ(teacher_weight_at(config, 7), 10);
  config.teacher_fade = true;
  config.critic_warmup_epochs = 2;
  config.epochs = 12;
  EXPECT_DOUBLE_EQ(teacher_weight_at(config, 2), 10);
  EXPECT_DOUBLE_EQ(teacher_weight_at(config, 7), 5);  // 10 · (12 − 7) / (12 − 2)
  EXPECT_DOUBLE_EQ(teacher_weight_at(config, 12), 0);
}

TEST(Distillation, ATeacherWithAnotherObservationOrAHistoryIsRefusedNamingTheKey) {
  const std::string folder = test::scratch_folder("teachers");
  PolicyDescription other = description();
  other.policy_dt_s = 0.02;
  other.observes_trigger = false;
  const std::vector<std::string> problems = policy_incompatibilities(other, description());
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "never observed a trigger, this scenario has one");
  EXPECT_EQ(problems[1], "another policy rate than this scenario's [timing]");

  PolicyDescription with_history = description();
  with_history.history_steps = 1;
  with_history.observation_size = 2 * kObservation;
  TrainConfig config;
  config.teacher_policy_path = constant_policy(folder, "history", {0, 0, 0}, with_history);
  try {
    Distillation(config, "train.toml", with_history, 4);
    FAIL() << "a teacher with a history was accepted";
  } catch (const TrainError& e) {
    EXPECT_NE(std::string(e.what()).find("train.toml: train.teacher_policy: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must have no history"), std::string::npos) << e.what();
  }
  config.teacher_policy_path = constant_policy(folder, "slow", {0, 0, 0}, other);
  EXPECT_THROW(Distillation(config, "train.toml", description(), 4), TrainError);
}

TEST(Distillation, InsideTheClipRangeMeansEveryNormalisedEntry) {
  const ObservationNormalization n = ObservationNormalization::from_statistics({1.0, 0.0}, {4.0, 1.0}, 1.5);
  // (x − μ) / sqrt(σ² + 1e-5): row 0 (2.9 → 0.95, 1.4 → 1.4), row 1 (−3 → −2.0), row 2 second entry 1.6.
  const torch::Tensor raw = torch::tensor({{2.9f, 1.4f}, {-3.0f, 0.0f}, {1.0f, 1.6f}});
  EXPECT_EQ(values(inside_clip_range(raw, n)), (std::vector<float>{1, 0, 0}));
  const ObservationNormalization unclipped =
      ObservationNormalization::from_statistics({0.0, 0.0}, {1.0, 1.0}, std::numeric_limits<double>::infinity());
  EXPECT_EQ(values(inside_clip_range(raw, unclipped)), (std::vector<float>{1, 1, 1}));
}

}  // namespace
}  // namespace recoil::learning
