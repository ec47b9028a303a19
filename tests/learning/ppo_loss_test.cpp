#include "recoil/learning/ppo_loss.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "recoil/learning/networks.hpp"

namespace recoil::learning {
namespace {

const double kHalfLogTwoPi = 0.5 * std::log(2.0 * M_PI);

torch::Tensor column(std::initializer_list<double> values) {
  return torch::tensor(std::vector<double>(values), torch::kFloat32).reshape({-1, 1});
}
torch::Tensor vector(std::initializer_list<double> values) {
  return torch::tensor(std::vector<double>(values), torch::kFloat32);
}

// Three samples, one action dimension, ε = 0.2; new policy μ = (0.3, −0.2, 1.3),
// log σ = 0.1; old policy μ_old = (0, 0, 1.2), log σ_old = 0. Hand-computed:
//   ratios 1.545757, 1.395388, 0.889725
//   sample 0: A = 1,  ratio > 1.2 → clipped: −1.2
//   sample 1: A = −2, ratio > 1.2 → the pessimistic unclipped term: 2.790776
//   sample 2: A = 0.5, inside the clip range: −0.444862
//   policy  = (−1.2 + 2.790776 − 0.444862) / 3 = 0.381971
//   value (clipped, v_old = 0.5): (1.69 + 1.69 + 0.0025) / 3 = 1.1275   (unclipped would be 0.6675)
//   entropy = 0.1 + ½ + ½ log 2π = 1.518939
//   bounds  = (1.3 − 1.1)² / 3 = 0.013333
//   kl      = mean(−0.1 + ½(e^0.2 + (μ − μ_old)²) − ½) = 0.034035
//   total   = policy + ½·2·value − 1e-4 entropy + 1e-4 bounds = 1.509321
struct TinyBatch {
  torch::Tensor mean = column({0.3, -0.2, 1.3});
  torch::Tensor log_std = vector({0.1});
  torch::Tensor value = vector({1.0, 0.0, 0.4});
  PpoSamples samples;
  TinyBatch() {
    samples.action = column({1.5, -1.5, 1.0});
    samples.old_mean = column({0.0, 0.0, 1.2});
    samples.old_log_std = vector({0.0});
    samples.old_neg_log_prob = gaussian_neg_log_prob(samples.action, samples.old_mean, samples.old_log_std);
    samples.advantage = vector({1.0, -2.0, 0.5});
    samples.old_value = vector({0.5, 0.5, 0.5});
    samples.value_target = vector({2.0, -1.0, 0.45});
  }
};

TEST(PpoLoss, GaussianNegLogProbIsTheTextbookDensity) {
  const torch::Tensor nlp = gaussian_neg_log_prob(torch::tensor({{1.0f, -2.0f}}), torch::tensor({{0.5f, 0.0f}}),
                                                  torch::tensor({0.0f, std::log(2.0f)}));
  // ½(0.5)² + ½ log 2π  +  ½(2/2)² + log 2 + ½ log 2π
  EXPECT_NEAR(nlp.item<double>(), 0.125 + 0.5 + std::log(2.0) + 2 * kHalfLogTwoPi, 1e-6);
}

TEST(PpoLoss, MatchesHandComputedValuesOnATinyBatch) {
  TinyBatch b;
  const PpoCoefficients c{0.2, true, 2.0, 1e-4, 1e-4, 1.1};
  const PpoLoss loss = ppo_loss(b.mean, b.log_std, b.value, b.samples, c);
  EXPECT_NEAR(loss.policy.item<double>(), 0.3819711720702559, 1e-6);
  EXPECT_NEAR(loss.value.item<double>(), 1.1275, 1e-6);
  EXPECT_NEAR(loss.entropy.item<double>(), 1.5189385332046728, 1e-6);
  EXPECT_NEAR(loss.bounds.item<double>(), 0.013333333333333327, 1e-6);
  EXPECT_NEAR(loss.kl.item<double>(), 0.0340347124134183, 1e-6);
  EXPECT_NEAR(loss.total.item<double>(), 1.5093206115502689, 1e-6);
}

TEST(PpoLoss, UnclippedValueLossIsPlainSquaredError) {
  TinyBatch b;
  const PpoCoefficients c{0.2, false, 2.0, 1e-4, 1e-4, 1.1};
  EXPECT_NEAR(ppo_loss(b.mean, b.log_std, b.value, b.samples, c).value.item<double>(), 0.6675, 1e-6);
}

TEST(PpoLoss, IdenticalPoliciesHaveZeroKlAndUnitRatio) {
  TinyBatch b;
  EXPECT_NEAR(gaussian_kl(b.samples.old_mean, b.samples.old_log_std, b.samples.old_mean, b.samples.old_log_std).item<double>(),
              0.0, 1e-7);
  // At the old policy the surrogate is −mean(A).
  const PpoLoss loss = ppo_loss(b.samples.old_mean, b.samples.old_log_std, b.value, b.samples, PpoCoefficients{});
  EXPECT_NEAR(loss.policy.item<double>(), -(1.0 - 2.0 + 0.5) / 3, 1e-6);
}

TEST(PpoLoss, GradientsReachMeanLogStdAndValue) {
  TinyBatch b;
  b.mean.requires_grad_(true);
  b.log_std.requires_grad_(true);
  b.value.requires_grad_(true);
  ppo_loss(b.mean, b.log_std, b.value, b.samples, PpoCoefficients{}).total.backward();
  EXPECT_TRUE(b.mean.grad().defined());
  EXPECT_TRUE(b.log_std.grad().defined());
  EXPECT_TRUE(b.value.grad().defined());
  // Sample 0 is clipped (ratio > 1 + ε with A > 0): its policy gradient is the bounds term only (0 here).
  EXPECT_NEAR(b.mean.grad()[0][0].item<double>(), 0.0, 1e-7);
}

TEST(Networks, BatchedInferenceMatchesTheDifferentiableForward) {
  auto generator = at::make_generator<at::CPUGeneratorImpl>(3);
  Mlp mlp(19, std::vector<int64_t>{32, 16}, 3, Activation::elu);
  mlp->initialize(generator, 1.0);
  const torch::Tensor input = torch::randn({10, 19}, generator);
  MlpInference inference(mlp, 10);
  const torch::Tensor expected = mlp->forward(input).detach();
  EXPECT_TRUE(torch::allclose(inference.run(input), expected, 1e-6, 1e-6));
}

TEST(Networks, NormalizationClampsAndMasks) {
  ObservationNormalization n = ObservationNormalization::from_statistics({1.0, 0.0}, {4.0, 1.0}, 5.0);
  n.mask_entry(1);
  const torch::Tensor raw = torch::tensor({{3.0f, 7.0f}, {100.0f, -7.0f}});
  torch::Tensor out = torch::empty_like(raw);
  n.apply(raw, out);
  EXPECT_NEAR(out[0][0].item<double>(), 2.0 / std::sqrt(4.0 + kNormalizationEpsilon), 1e-6);
  EXPECT_EQ(out[1][0].item<float>(), 5.0f);
  EXPECT_EQ(out[0][1].item<float>(), 0.0f);
  EXPECT_EQ(out[1][1].item<float>(), 0.0f);
}

}  // namespace
}  // namespace recoil::learning
