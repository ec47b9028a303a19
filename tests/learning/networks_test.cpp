// The actor's weight average (train.quality_actor_average_epochs): copy_of
// and move_average_towards, checked against the closed form of an
// exponential moving average towards fixed weights.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "recoil/learning/networks.hpp"

namespace recoil::learning {
namespace {

Mlp filled(double value) {
  Mlp mlp(3, std::vector<int64_t>{4}, 2, Activation::elu);
  torch::NoGradGuard no_grad;
  for (auto& p : mlp->parameters()) p.fill_(value);
  return mlp;
}

TEST(WeightAverage, ACopyHasTheSameWeightsInItsOwnStorage) {
  Mlp original = filled(0.25);
  Mlp copy = copy_of(original);
  ASSERT_EQ(copy->parameters().size(), original->parameters().size());
  for (size_t i = 0; i < copy->parameters().size(); ++i) {
    EXPECT_TRUE(torch::equal(copy->parameters()[i], original->parameters()[i]));
    EXPECT_NE(copy->parameters()[i].data_ptr(), original->parameters()[i].data_ptr());
  }
  {
    torch::NoGradGuard no_grad;
    original->parameters()[0].fill_(7.0);
  }
  EXPECT_FLOAT_EQ(copy->parameters()[0][0][0].item<float>(), 0.25f);
}

// From a = 1 towards b = 3 with share s = 1/4: after k steps b + (a − b)(1 − s)^k,
// so 3 − 2 · 0.75^k: 1.5, 1.875, then 3 − 2 · 0.75^10 = 2.8873730...
TEST(WeightAverage, EachStepMovesTheShareOfTheWayAsTheClosedFormSays) {
  Mlp average = filled(1.0);
  const Mlp current = filled(3.0);
  const double expected[] = {1.5, 1.875};
  for (int k = 1; k <= 10; ++k) {
    move_average_towards(average, current, 0.25);
    const double want = k <= 2 ? expected[k - 1] : 3.0 - 2.0 * std::pow(0.75, k);
    for (const auto& p : average->parameters())
      EXPECT_NEAR(p.flatten()[0].item<double>(), want, 1e-6) << "step " << k;
  }
  EXPECT_NEAR(average->parameters().back()[1].item<double>(), 2.8873729706, 1e-6);
  // The current weights are untouched.
  for (const auto& p : current->parameters()) EXPECT_FLOAT_EQ(p.flatten()[0].item<float>(), 3.0f);
}

TEST(WeightAverage, AShareOfOneGivesTheCurrentWeightsExactly) {
  Mlp average = filled(0.1);
  Mlp current = filled(0.0);
  {
    torch::NoGradGuard no_grad;
    torch::manual_seed(3);
    for (auto& p : current->parameters()) p.copy_(torch::randn(p.sizes()));
  }
  move_average_towards(average, current, 1.0);
  for (size_t i = 0; i < current->parameters().size(); ++i)
    EXPECT_TRUE(torch::equal(average->parameters()[i], current->parameters()[i]));
}

TEST(WeightAverage, OtherShapesAndSharesOutsideZeroToOneAreRefused) {
  Mlp average = filled(0.0);
  Mlp wider(3, std::vector<int64_t>{5}, 2, Activation::elu);
  Mlp deeper(3, std::vector<int64_t>{4, 4}, 2, Activation::elu);
  EXPECT_THROW(move_average_towards(average, wider, 0.5), std::invalid_argument);
  EXPECT_THROW(move_average_towards(average, deeper, 0.5), std::invalid_argument);
  EXPECT_THROW(move_average_towards(average, filled(1.0), 0.0), std::invalid_argument);
  EXPECT_THROW(move_average_towards(average, filled(1.0), 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace recoil::learning
