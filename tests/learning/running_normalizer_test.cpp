#include "recoil/learning/running_normalizer.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace recoil::learning {
namespace {

// Mean and population variance in two passes over everything at once.
void two_pass(const std::vector<float>& data, size_t width, std::vector<double>& mean, std::vector<double>& variance) {
  const size_t rows = data.size() / width;
  mean.assign(width, 0.0);
  variance.assign(width, 0.0);
  for (size_t r = 0; r < rows; ++r)
    for (size_t k = 0; k < width; ++k) mean[k] += data[r * width + k];
  for (auto& m : mean) m /= rows;
  for (size_t r = 0; r < rows; ++r)
    for (size_t k = 0; k < width; ++k) variance[k] += std::pow(data[r * width + k] - mean[k], 2);
  for (auto& v : variance) v /= rows;
}

TEST(RunningNormalizer, BatchedStatisticsMatchATwoPassComputation) {
  const size_t width = 3;
  std::mt19937 rng(7);
  std::normal_distribution<float> normal(0.f, 1.f);
  std::vector<float> data;
  for (int r = 0; r < 1000; ++r) {
    data.push_back(1000.f + 0.01f * normal(rng));  // large offset, tiny spread: naive sums lose it
    data.push_back(-3.f + 2.f * normal(rng));
    data.push_back(r % 2 ? 1.f : 0.f);
  }
  RunningNormalizer n(width);
  // Uneven batches, including a single row.
  const std::vector<size_t> batches = {1, 7, 100, 392, 500};
  size_t row = 0;
  for (size_t b : batches) {
    n.update(data.data() + row * width, b);
    row += b;
  }
  ASSERT_EQ(row, 1000u);
  std::vector<double> mean, variance;
  two_pass(data, width, mean, variance);
  EXPECT_DOUBLE_EQ(n.count(), 1000.0);
  const std::vector<double> v = n.variance();
  for (size_t k = 0; k < width; ++k) {
    EXPECT_NEAR(n.mean()[k], mean[k], 1e-9 * std::max(1.0, std::abs(mean[k]))) << k;
    EXPECT_NEAR(v[k], variance[k], 1e-9 * std::max(1e-4, variance[k])) << k;
  }
  EXPECT_NEAR(v[2], 0.25, 1e-12);
}

TEST(RunningNormalizer, IsTheIdentityBeforeAnyData) {
  RunningNormalizer n(2);
  EXPECT_EQ(n.mean(), (std::vector<double>{0, 0}));
  EXPECT_EQ(n.variance(), (std::vector<double>{1, 1}));
}

TEST(RunningNormalizer, RestoreRoundTripsAndChecksWidth) {
  RunningNormalizer a(2);
  const std::vector<float> rows = {1, 2, 3, 5, -1, 0};
  a.update(rows.data(), 3);
  RunningNormalizer b(2);
  b.restore(a.count(), a.mean(), a.squared_deviations());
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.variance(), a.variance());
  EXPECT_THROW(b.restore(1, {0}, {0}), std::invalid_argument);
}

}  // namespace
}  // namespace recoil::learning
