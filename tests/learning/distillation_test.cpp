// Distillation (distillation.hpp): first alone, with teachers read from
// policy files whose actors command constants, so targets and ranges follow
// by hand; then in short trainings.
#include "recoil/learning/distillation.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "mean_action.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/learning/train_config.hpp"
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

  TrainConfig warning = config;
  warning.teacher_range = TrainConfig::TeacherRange::teacher_during_warning;  // also o_t ≠ 0
  Distillation during_warning(warning, "train.toml", description(), 4);
  fill(during_warning.observations());
  during_warning.targets(target, inside);
  EXPECT_EQ(values(inside), (std::vector<float>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(during_warning.inside_share(), 0.25);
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

TEST(Distillation, OutsideTheInitialPolicysRangeIsWhereItsClipRangeEnds) {
  const std::string folder = test::scratch_folder("teachers");
  TrainConfig config;
  config.teacher_policy_path = constant_policy(folder, "teacher", {0.5f, 0.5f, 0.5f});
  config.initial_policy_path = constant_policy(folder, "initial", {0.0f, 0.0f, 0.0f});  // N(0, 1), clip 2
  config.teacher_range = TrainConfig::TeacherRange::outside_initial_policy;
  Distillation distillation(config, "train.toml", description(), 4);
  fill(distillation.observations());
  torch::Tensor target, inside;
  distillation.targets(target, inside);
  EXPECT_EQ(values(inside), (std::vector<float>{0, 1, 0, 0}));  // only row 1 leaves the initial policy's range
  EXPECT_DOUBLE_EQ(distillation.inside_share(), 0.25);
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

// ---- in trainings ----------------------------------------------------------

// The mean |action − the teacher's| of the policy in `folder` on `states`.
double distance_to(const std::string& folder, const torch::Tensor& states, const torch::Tensor& taught) {
  return (mean_action(load_policy_file(folder + "/policy.pt"), states) - taught).abs().mean().item<double>();
}

// The teachers the trainings below learn from.
class DistillationTraining : public test::ShortTraining {
 protected:
  // A teacher that knows only a level hover at the set point (one epoch of
  // five-step episodes from rest); its policy file.
  std::string narrow_teacher(const std::string& name) {
    return train_into(name, {"train.epochs=1", "initial.position_m=[0, 0, 0]", "initial.velocity_m_s=[0, 0, 0]",
                             "initial.attitude_rad=[0, 0, 0]", "timing.episode_steps=5"}) +
           "/policy.pt";
  }
  // A teacher trained fast (three epochs at a constant 1e-2); its policy file.
  std::string fast_teacher(const std::string& name) {
    return train_into(name, {"train.epochs=3", "train.learning_rate_schedule=constant", "train.learning_rate=1e-2"}) +
           "/policy.pt";
  }

  // Two trainings, with `run` and with `run` then `taught_settings`: each
  // one's mean |action − the actions of `taught_file`| on 256 states around
  // that policy's (seed `states_seed`, 3 σ). {without, with}.
  std::array<double, 2> distances_without_and_with(const std::string& taught_file, uint64_t states_seed,
                                                   const std::vector<std::string>& run,
                                                   const std::vector<std::string>& taught_settings) {
    const PolicyFile taught_policy = load_policy_file(taught_file);
    const torch::Tensor states = states_around(taught_policy, states_seed, 256, 3.0);
    const torch::Tensor taught = mean_action(taught_policy, states).clamp(-1.0, 1.0);
    std::vector<std::string> with = run;
    with.insert(with.end(), taught_settings.begin(), taught_settings.end());
    return {distance_to(train_into("without", run), states, taught), distance_to(train_into("with", with), states, taught)};
  }

  static std::vector<torch::Tensor> actor_of(const std::string& folder) {
    return load_policy_file(folder + "/policy.pt").actor->parameters();
  }
};


// train.teacher_policy: with a weight that outweighs PPO, a few epochs bring
// the actor's mean action close to the teacher's on the teacher's own states;
// without the teacher the same training stays far from it.
TEST_F(DistillationTraining, PullsTheActorTowardTheTeacherInsideItsRange) {
  const std::string teacher_file = fast_teacher("teacher");
  const auto distance = distances_without_and_with(teacher_file, 11, {"train.epochs=6", "scenario.seed=5"},
                                                   {"train.teacher_policy=" + teacher_file, "train.teacher_weight=1000"});
  std::cout << "mean |action - teacher's|: untaught " << distance[0] << ", taught " << distance[1] << "\n";
  EXPECT_LT(distance[1], 0.25 * distance[0]);
}

// Samples outside the teacher's range add nothing: a teacher that only knows
// a level hover at the set point, against a training with every state far
// from it, leaves the training bit for bit as without the teacher.
TEST_F(DistillationTraining, ATeacherOutsideItsRangeChangesNothing) {
  const std::string teacher_file = narrow_teacher("narrow_teacher");
  std::vector<torch::Tensor> actors[2];
  for (const bool with_teacher : {false, true}) {
    std::vector<std::string> run = {"train.epochs=3", "initial.position_m=[3, 3, 3]",
                                    "initial.attitude_rad=[0.5, 0.5, 0.5]"};
    if (with_teacher) run.insert(run.end(), {"train.teacher_policy=" + teacher_file, "train.teacher_weight=1000"});
    actors[with_teacher] = actor_of(train_into(with_teacher ? "with" : "without", run));
  }
  ASSERT_EQ(actors[0].size(), actors[1].size());
  for (size_t i = 0; i < actors[0].size(); ++i) EXPECT_TRUE(torch::equal(actors[0][i], actors[1][i])) << "actor tensor " << i;
}

// train.fallback_teacher_policy teaches where the first teacher's range does
// not reach: with a first teacher that knows only a level hover, the actor
// moves to the fallback's actions.
TEST_F(DistillationTraining, TheFallbackTeachesWhereTheTeacherCannot) {
  const std::string narrow_file = narrow_teacher("narrow");
  const std::string fallback_file = fast_teacher("fallback");
  const auto distance = distances_without_and_with(
      fallback_file, 19,
      {"train.epochs=6", "scenario.seed=5", "train.teacher_policy=" + narrow_file, "train.teacher_weight=1000"},
      {"train.fallback_teacher_policy=" + fallback_file});
  std::cout << "mean |action - fallback's|: without it " << distance[0] << ", with it " << distance[1] << "\n";
  EXPECT_LT(distance[1], 0.5 * distance[0]);
}

// teacher_range = "teacher_during_warning": without a trigger (o_t = 0
// throughout) no sample is in the warning, so a teacher that knows these
// states well still changes nothing; with the plain range it does.
TEST_F(DistillationTraining, DuringTheWarningOnlyMeansNothingWithoutAWarning) {
  const std::string teacher_file = train_into("teacher", {"train.epochs=2"}) + "/policy.pt";
  std::vector<torch::Tensor> actors[3];
  const char* ranges[3] = {"", "teacher_during_warning", "teacher"};
  for (int i = 0; i < 3; ++i) {
    std::vector<std::string> run = {"train.epochs=2", "scenario.seed=5"};
    if (i > 0)
      run.insert(run.end(), {"train.teacher_policy=" + teacher_file, "train.teacher_weight=1000",
                             std::string("train.teacher_range=") + ranges[i]});
    actors[i] = actor_of(train_into(std::string("student_") + std::to_string(i), run));
  }
  bool plain_range_moved = false;
  for (size_t k = 0; k < actors[0].size(); ++k) {
    EXPECT_TRUE(torch::equal(actors[0][k], actors[1][k])) << "actor tensor " << k;
    plain_range_moved = plain_range_moved || !torch::equal(actors[0][k], actors[2][k]);
  }
  EXPECT_TRUE(plain_range_moved) << "the teacher should act where its range alone decides";
}

// teacher_range = "outside_initial_policy": the teacher acts where the
// initial policy is blind. Started from a policy that only knows a level
// hover, on wide episodes (every sample outside its range), the actor moves
// to the teacher's actions.
TEST_F(DistillationTraining, OutsideTheInitialPolicysRangeTheTeacherTeaches) {
  const std::string narrow_file = narrow_teacher("narrow");
  const std::string teacher_file = fast_teacher("teacher");
  const auto distance = distances_without_and_with(
      teacher_file, 13,
      {"train.epochs=6", "train.initial_policy=" + narrow_file, "train.update_observation_statistics=true"},
      {"train.teacher_policy=" + teacher_file, "train.teacher_weight=1000", "train.teacher_range=outside_initial_policy"});
  std::cout << "mean |action - teacher's|: untaught " << distance[0] << ", taught " << distance[1] << "\n";
  EXPECT_LT(distance[1], 0.5 * distance[0]);  // measured: 0.35
}

TEST(Distillation, RefusesAMissingOrIncompatibleTeacher) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  const std::vector<std::string> base = {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.epochs=1"};
  TrainOptions options;
  options.progress = false;
  const std::string with_history = test::scratch_folder("history_teacher");
  options.out_dir = with_history;
  std::vector<std::string> history = base;
  history.push_back("observation.history_steps=1");
  train(test::learning_scenario(text, history, with_history), registry, options);

  const std::string student = test::scratch_folder("student");
  options.out_dir = student;
  for (const auto& [extra, expected] : std::vector<std::pair<std::string, std::string>>{
           {"observation.history_steps=0", "observation size"},     // another observation than this scenario's
           {"observation.history_steps=1", "must have no history"}}) {  // the same, but a teacher reads the present
    std::vector<std::string> run = base;
    run.insert(run.end(), {extra, "train.teacher_policy=" + with_history + "/policy.pt"});
    std::filesystem::remove_all(student);
    try {
      train(test::learning_scenario(text, run, student), registry, options);
      FAIL() << "the teacher should be refused (" << extra << ")";
    } catch (const TrainError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("train.teacher_policy"), std::string::npos) << e.what();
    }
  }
  try {
    read_train_config(test::learning_scenario(text, {"train.teacher_policy=no_such.pt"}, student));
    FAIL() << "a missing teacher must be an error";
  } catch (const ScenarioError& e) {
    const std::string m = e.messages().front();
    EXPECT_NE(m.find("train.teacher_policy"), std::string::npos) << m;
    EXPECT_NE(m.find("no such file"), std::string::npos) << m;
  }  for (const auto& [key, expected] : std::vector<std::pair<std::string, std::string>>{
           {"train.teacher_range=inside", "is not a teacher range"},
           {"train.teacher_range=outside_initial_policy", "needs train.initial_policy"},
           {"train.initial_observation_statistics=" + with_history + "/policy.pt", "needs train.initial_policy"},
           {"train.fallback_teacher_policy=" + with_history + "/policy.pt", "needs train.teacher_policy"}}) {
    try {
      read_train_config(test::learning_scenario(text, {key}, student));
      FAIL() << key << " should be refused";
    } catch (const ScenarioError& e) {
      const std::string m = e.messages().front();
      EXPECT_NE(m.find(expected), std::string::npos) << m;
      EXPECT_NE(m.find(":"), std::string::npos) << m;
    }
  }
}

}  // namespace
}  // namespace recoil::learning
