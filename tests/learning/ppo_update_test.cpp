// PPO's update alone (ppo_update.hpp) on a batch small enough to follow by
// hand: zeroed networks (μ = 0, V = 0 everywhere), one minibatch, one pass.
// Adam's first step moves each parameter by lr · g / (|g| + 1e-8), so a
// parameter moves by ±lr exactly where its gradient is non-zero.
#include "recoil/learning/ppo_update.hpp"

#include <cmath>

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

namespace recoil::learning {
namespace {

const double kLogTwoPi = std::log(2.0 * M_PI);
constexpr double kLearningRate = 1e-3;
constexpr double kLogStd = -0.5;

struct Tiny {
  TrainConfig config;
  ActorCritic networks{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer;
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(7);
  PpoBatch batch;

  Tiny() {
    config.minibatch_size = 4;
    config.mini_epochs = 1;
    config.schedule = LearningRateSchedule::constant;
    config.entropy_coefficient = 0.5;
    config.critic_coefficient = 2.0;
    config.max_grad_norm = 1e9;
    networks = ActorCritic(2, 3, std::vector<int64_t>{4}, Activation::elu, kLogStd);
    {
      torch::NoGradGuard no_grad;
      for (Mlp* net : {&networks->actor, &networks->critic})
        for (torch::Tensor& p : (*net)->parameters()) p.zero_();
    }
    optimizer = std::make_unique<torch::optim::Adam>(networks->parameters(),
                                                     torch::optim::AdamOptions(kLearningRate).eps(1e-8));
    batch.observation = torch::tensor({{0.5f, -1.0f}, {1.0f, 0.0f}, {-0.5f, 2.0f}, {0.0f, 0.25f}});
    batch.action = torch::tensor({{0.5f, 0.0f, -1.0f}, {1.0f, 1.0f, 0.0f}, {0.0f, -0.5f, 0.5f}, {2.0f, 0.0f, 0.0f}});
    batch.old_mean = torch::zeros({4, 3});  // the zeroed actor's: ratio 1 everywhere
    // −log N(a; 0, σ²) summed over the 3 actions: ½ Σ a² / σ² + 3 log σ + 3 · ½ log 2π.
    const double inv_var = std::exp(-2 * kLogStd);
    const double sum_squares[4] = {1.25, 2.0, 0.5, 4.0};
    std::vector<float> nlp;
    for (double s : sum_squares) nlp.push_back(static_cast<float>(0.5 * s * inv_var + 3 * kLogStd + 1.5 * kLogTwoPi));
    batch.old_neg_log_prob = torch::tensor(nlp);
    batch.advantage = torch::ones({4});  // all equal: normalised to 0, no policy gradient
    batch.old_value = torch::zeros({4});
    batch.value_target = torch::tensor({1.0f, -2.0f, 3.0f, 0.0f});
  }

  PpoUpdateLosses update(bool warmup = false, const PpoDistillation& distillation = {}) {
    double lr = kLearningRate;
    const PpoUpdateLosses losses = ppo_update(config, networks, *optimizer, batch, warmup, distillation, generator, lr,
                                              config.max_learning_rate);
    learning_rate = lr;
    return losses;
  }
  double learning_rate = 0;
};

TEST(PpoUpdate, ReportsTheHandComputedLossesOfTheNetworksBeforeTheStep) {
  Tiny t;
  const PpoUpdateLosses losses = t.update();
  EXPECT_NEAR(losses.policy_loss, 0.0, 1e-7);            // A normalised to 0
  EXPECT_NEAR(losses.value_loss, (1 + 4 + 9 + 0) / 4.0, 1e-6);  // V = 0 = V_old: mean R²
  EXPECT_NEAR(losses.entropy, 3 * (0.5 + 0.5 * kLogTwoPi + kLogStd), 1e-6);
  EXPECT_NEAR(losses.kl, 0.0, 1e-7);  // the policy has not moved yet
}

TEST(PpoUpdate, OneAdamStepMovesWhatTheGradientReachesByTheLearningRate) {
  Tiny t;
  t.update();
  // The entropy bonus alone reaches log σ: ∂(−c_e H)/∂ log σ_k = −c_e < 0, one step up.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t.networks->log_std[k].item<double>(), kLogStd + kLearningRate, 1e-7);
  // Hidden units are elu(0) = 0, so only the critic's output bias has a gradient:
  // ∂(½ c_v mean((V − R)²))/∂b = c_v mean(V − R) = 2 · (−2/4) < 0, one step up.
  const torch::Tensor value = t.networks->critic->forward(t.batch.observation).detach();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(value[i][0].item<double>(), kLearningRate, 1e-7);
  // Equal advantages and μ inside the soft bound: the actor does not move.
  EXPECT_EQ(t.networks->actor->forward(t.batch.observation).abs().max().item<double>(), 0.0);
  EXPECT_EQ(t.learning_rate, kLearningRate);  // constant schedule
}

TEST(PpoUpdate, TheAdaptiveScheduleRaisesTheRateAfterAPassWithoutKl) {
  Tiny t;
  t.config.schedule = LearningRateSchedule::adaptive;
  t.update();
  EXPECT_DOUBLE_EQ(t.learning_rate, kLearningRate * 1.5);  // KL 0 < threshold / 2
  for (auto& group : t.optimizer->param_groups())
    EXPECT_DOUBLE_EQ(static_cast<torch::optim::AdamOptions&>(group.options()).lr(), kLearningRate * 1.5);
}

TEST(PpoUpdate, CriticWarmupMovesNeitherTheActorNorLogStdNorTheRate) {
  Tiny t;
  t.config.schedule = LearningRateSchedule::adaptive;
  PpoDistillation teach{1.0, torch::full({4, 3}, 0.5f), torch::ones({4})};
  t.update(/*warmup=*/true, teach);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(t.networks->log_std[k].item<double>(), static_cast<float>(kLogStd));
  EXPECT_EQ(t.networks->actor->forward(t.batch.observation).abs().max().item<double>(), 0.0);
  EXPECT_NEAR(t.networks->critic->forward(t.batch.observation)[0][0].item<double>(), kLearningRate, 1e-7);
  EXPECT_EQ(t.learning_rate, kLearningRate);
}

TEST(PpoUpdate, DistillationPullsTheActorTowardTheTeacherOnlyWhereInside) {
  Tiny t;
  // Target 0.5 on every action; rows 0 and 1 inside: ∂/∂b_k = w · 2 (0 − 0.5) · 2 / 4 < 0, one step up.
  PpoDistillation teach{1.0, torch::full({4, 3}, 0.5f), torch::tensor({1.0f, 1.0f, 0.0f, 0.0f})};
  t.update(false, teach);
  const torch::Tensor mean = t.networks->actor->forward(t.batch.observation).detach();
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean[i][k].item<double>(), kLearningRate, 1e-7);
  // Nowhere inside: no pull.
  Tiny u;
  u.update(false, {1.0, torch::full({4, 3}, 0.5f), torch::zeros({4})});
  EXPECT_EQ(u.networks->actor->forward(u.batch.observation).abs().max().item<double>(), 0.0);
}

TEST(PpoUpdate, TwoMinibatchesAndTwoPassesAverageTheirLosses) {
  Tiny t;
  t.config.minibatch_size = 2;
  t.config.mini_epochs = 2;
  const PpoUpdateLosses losses = t.update();
  // Entropy only depends on log σ, which rises by about lr per step: the mean of 4 steps' values.
  double expected = 0;
  for (int step = 0; step < 4; ++step) expected += 3 * (0.5 + 0.5 * kLogTwoPi + kLogStd + step * kLearningRate);
  EXPECT_NEAR(losses.entropy, expected / 4, 1e-5);
}

TEST(CompensateFirstLayers, TheNetworksGiveTheSameOutputsUnderTheNewStatistics) {
  ActorCritic networks(2, 3, std::vector<int64_t>{8}, Activation::elu, 0.0);
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(3);
  networks->initialize(generator);
  const double inf = std::numeric_limits<double>::infinity();
  const ObservationNormalization before = ObservationNormalization::from_statistics({0.0, 1.0}, {1.0, 4.0}, inf);
  const ObservationNormalization after = ObservationNormalization::from_statistics({0.5, -1.0}, {9.0, 0.25}, inf);
  const torch::Tensor raw = torch::tensor({{0.3f, -2.0f}, {4.0f, 1.0f}, {-1.0f, 0.5f}});
  torch::Tensor z_before = torch::empty_like(raw), z_after = torch::empty_like(raw);
  before.apply(raw, z_before);
  after.apply(raw, z_after);
  torch::NoGradGuard no_grad;
  const torch::Tensor actor_before = networks->actor->forward(z_before), critic_before = networks->critic->forward(z_before);
  compensate_first_layers(networks, 2, before, after);
  EXPECT_TRUE(torch::allclose(networks->actor->forward(z_after), actor_before, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(networks->critic->forward(z_after), critic_before, 1e-5, 1e-6));
}

}  // namespace
}  // namespace recoil::learning
