#include "recoil/learning/learning_rate_schedule.hpp"

#include <gtest/gtest.h>

namespace recoil::learning {
namespace {

TEST(AdaptiveLearningRate, ShrinksGrowsOrKeepsByKl) {
  const AdaptiveLearningRate rule{0.016, 1e-6, 1e-2};
  EXPECT_DOUBLE_EQ(rule.next(1e-4, 0.033), 1e-4 / 1.5);  // > 2 · threshold
  EXPECT_DOUBLE_EQ(rule.next(1e-4, 0.007), 1e-4 * 1.5);  // < threshold / 2
  EXPECT_DOUBLE_EQ(rule.next(1e-4, 0.016), 1e-4);        // in between
  EXPECT_DOUBLE_EQ(rule.next(1e-4, 0.032), 1e-4);        // the bounds themselves keep the rate
  EXPECT_DOUBLE_EQ(rule.next(1e-4, 0.008), 1e-4);
}

TEST(AdaptiveLearningRate, StaysWithinItsBounds) {
  const AdaptiveLearningRate rule{0.016, 1e-6, 1e-2};
  EXPECT_DOUBLE_EQ(rule.next(1.2e-6, 1.0), 1e-6);
  EXPECT_DOUBLE_EQ(rule.next(9e-3, 0.0), 1e-2);
  double lr = 1e-4;
  for (int i = 0; i < 100; ++i) lr = rule.next(lr, 0.0);
  EXPECT_DOUBLE_EQ(lr, 1e-2);
  for (int i = 0; i < 100; ++i) lr = rule.next(lr, 1.0);
  EXPECT_DOUBLE_EQ(lr, 1e-6);
}

TEST(LearningRateAnnealing, IsOneUpToItsEpochThenFallsLinearlyToItsFinalScaleAtTheLastEpoch) {
  const LearningRateAnnealing annealing{700, 1000, 0.1};
  EXPECT_DOUBLE_EQ(annealing.factor(1), 1.0);
  EXPECT_DOUBLE_EQ(annealing.factor(700), 1.0);             // the from-epoch's own update is not annealed
  EXPECT_DOUBLE_EQ(annealing.factor(850), 1.0 - 0.9 * 0.5);  // half-way: 0.55
  EXPECT_DOUBLE_EQ(annealing.factor(1000), 0.1);
  EXPECT_DOUBLE_EQ(annealing.factor(1200), 0.1);  // beyond the last epoch (a resumed, lengthened run) it stays
}

TEST(LearningRateAnnealing, FromEpochZeroNeverAnneals) {
  const LearningRateAnnealing none{0, 1000, 0.1};
  for (uint32_t epoch : {1u, 500u, 1000u}) EXPECT_DOUBLE_EQ(none.factor(epoch), 1.0);
}

}  // namespace
}  // namespace recoil::learning
