// Hover trim (hover_trim.hpp, `recoil trim`, train.trim_hover): the actor's
// mean action at the exact hover state becomes the hover action, every other
// action moves by the same constant, and a trimmed policy holds the set point.
#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/hover_trim.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::learning {
namespace {

// A random actor with one history frame (38 inputs) and statistics that are not the identity.
PolicyFile random_policy() {
  auto generator = at::make_generator<at::CPUGeneratorImpl>(5);
  PolicyFile p;
  p.description.observation_size = 2 * RECOIL_OBS_FRAME_SIZE;
  p.description.history_steps = 1;
  p.description.hidden_sizes = {16};
  p.description.max_collective_thrust_n = 30;
  p.description.max_body_rate_rad_s = 3;
  p.description.policy_dt_s = 0.01;
  p.description.observes_trigger = true;
  p.description.normalize_observation = true;
  p.actor = Mlp(p.description.observation_size, p.description.hidden_sizes, 3, Activation::elu);
  p.actor->initialize(generator, 1.0);
  for (int64_t k = 0; k < p.description.observation_size; ++k) {
    p.observation_mean.push_back(0.1 * std::sin(1.0 + k));
    p.observation_variance.push_back(0.5 + 0.25 * std::cos(2.0 * k));
  }
  return p;
}

torch::Tensor mean_actions(const PolicyFile& policy, const torch::Tensor& raw) {
  torch::NoGradGuard no_grad;
  torch::Tensor normalized = torch::empty_like(raw);
  policy_normalization(policy).apply(raw, normalized);
  Mlp actor = policy.actor;
  return actor->forward(normalized);
}

TEST(HoverTrim, TheMeanActionAtHoverBecomesZeroAndEveryOtherMovesByTheSame) {
  const PolicyFile policy = random_policy();
  std::vector<torch::Tensor> before;
  for (const auto& t : policy.actor->parameters()) before.push_back(t.clone());
  const auto offset = hover_action(policy);
  ASSERT_GT(std::abs(offset[0]) + std::abs(offset[1]) + std::abs(offset[2]), 0.05) << "a random actor should be off hover";

  const PolicyFile trimmed = trimmed_at_hover(policy);
  for (double a : hover_action(trimmed)) EXPECT_NEAR(a, 0.0, 1e-6);
  auto generator = at::make_generator<at::CPUGeneratorImpl>(9);
  const torch::Tensor raw = torch::randn({32, policy.description.observation_size}, generator);
  const torch::Tensor shift = mean_actions(trimmed, raw) - mean_actions(policy, raw);
  for (int64_t k = 0; k < 3; ++k)
    EXPECT_LT((shift.select(1, k) + offset[k]).abs().max().item<double>(), 1e-6) << "action " << k;
  const auto after = policy.actor->parameters();
  for (size_t i = 0; i < before.size(); ++i) EXPECT_TRUE(torch::equal(before[i], after[i])) << "the original changed";
  EXPECT_NE(trimmed.description.trained_on.find("trimmed at hover"), std::string::npos);
}

// The frame the trim calls hover is the one the environment writes at the set point.
TEST(HoverTrim, TheHoverFrameIsWhatTheEnvironmentObservesAtTheSetPoint) {
  const std::string text = test::learning_scenario_text(2, 10);
  PluginRegistry registry = test::test_registry();
  const Scenario still = test::learning_scenario(
      text, {"initial.position_m=[0, 0, 0]", "initial.velocity_m_s=[0, 0, 0]", "initial.attitude_rad=[0, 0, 0]",
             "initial.body_rate_rad_s=[0, 0, 0]", "trigger.plugin=none"},
      test::scratch_folder("hover_frame"));
  VecEnv env(still, registry, false);
  env.reset_all();
  const auto frame = hover_frame();
  for (uint32_t k = 0; k < RECOIL_OBS_FRAME_SIZE; ++k) EXPECT_EQ(env.buffers().observation[k], frame[k]) << k;
}

// The shipped IT-Policy settles 1.1 cm beside the set point in still air
// (its mean action at hover is not hover); trimmed, it stays on it.
TEST(HoverTrim, ATrimmedPolicyHoldsTheSetPointInStillAir) {
  const std::string source = RECOIL_SOURCE_DIR;
  const std::string trimmed_file = test::scratch_folder("trimmed") + "/it_policy_trimmed.pt";
  const PolicyFile shipped = load_policy_file(source + "/scenarios/policies/it_policy.pt");
  const PolicyFile trimmed = trimmed_at_hover(shipped);
  save_policy_file(trimmed_file, trimmed.description, trimmed.actor, trimmed.observation_mean,
                   trimmed.observation_variance);
  PluginRegistry registry = test::test_registry();
  const pipeline::ScenarioSource still(source + "/scenarios/paper.toml",
                                       {"disturbance.plugin=none", "trigger.plugin=none", "scenario.threads=1"});
  double norm[2];
  for (int t = 0; t < 2; ++t) {
    pipeline::PolicyChoice choice;
    choice.name = t ? "trimmed" : "shipped";
    choice.source = pipeline::PolicySource::policy_file;
    choice.path = t ? trimmed_file : source + "/scenarios/policies/it_policy.pt";
    const PolicyEvaluation run = evaluate_policy(still.for_policy(choice, 1), choice.name, {}, &registry);
    const EpisodeMetrics& m = run.episodes.at(0);
    norm[t] = m.p_norm;
  }
  std::cout << "still air, RMSE ||p||: shipped " << norm[0] << " m, trimmed " << norm[1] << " m\n";
  EXPECT_GT(norm[0], 0.008);   // measured: 0.012 m
  EXPECT_LT(norm[1], 0.0005);  // measured: < 0.0005 m
}

// train.trim_hover changes no training: its policy.pt is the trim of the
// policy.pt the same run writes without it, tensor for tensor.
TEST(HoverTrim, ATrainingWithTrimHoverWritesTheTrimOfTheSameRun) {
  const std::string text = test::learning_scenario_text(16, 50);
  PluginRegistry registry = test::test_registry();
  TrainOptions options;
  options.progress = false;
  std::string dirs[2];
  for (int trim = 0; trim < 2; ++trim) {
    dirs[trim] = test::scratch_folder(trim ? "trimmed_run" : "plain_run");
    options.out_dir = dirs[trim];
    std::vector<std::string> run = {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.threads=2",
                                    "train.epochs=2", "train.learning_rate_schedule=constant",
                                    "train.learning_rate=1e-2"};
    if (trim) run.push_back("train.trim_hover=true");
    train(test::learning_scenario(text, run, dirs[trim]), registry, options);
  }
  const PolicyFile plain = load_policy_file(dirs[0] + "/policy.pt");
  const PolicyFile trimmed = load_policy_file(dirs[1] + "/policy.pt");
  const auto offset = hover_action(plain);
  ASSERT_GT(std::abs(offset[0]) + std::abs(offset[1]) + std::abs(offset[2]), 1e-4) << "nothing to trim";
  for (double a : hover_action(trimmed)) EXPECT_NEAR(a, 0.0, 1e-6);
  const auto expected = trimmed_at_hover(plain).actor->parameters(), written = trimmed.actor->parameters();
  ASSERT_EQ(expected.size(), written.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_TRUE(torch::equal(expected[i], written[i])) << "tensor " << i;
  EXPECT_EQ(plain.observation_mean, trimmed.observation_mean);
}

}  // namespace
}  // namespace recoil::learning
