#include "recoil/learning/gae.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace recoil::learning {
namespace {

// Two environments, three steps, γ = 0.9, λ = 0.8; environment 1 ends at step 1.
// Hand-computed, with γλ = 0.72:
//   env 0: δ2 = 3 + 0.9·2.0 − 1.5 = 3.3           A2 = 3.3
//          δ1 = 2 + 0.9·1.5 − 1.0 = 2.35          A1 = 2.35 + 0.72·3.3   = 4.726
//          δ0 = 1 + 0.9·1.0 − 0.5 = 1.4           A0 = 1.4  + 0.72·4.726 = 4.80272
//   env 1: δ2 = 0.5 + 0.9·0.3 − 0.1 = 0.67        A2 = 0.67
//          δ1 = −1 − 0.4 = −1.4 (ended: no bootstrap, no flow from t = 2)   A1 = −1.4
//          δ0 = 1 + 0.9·0.4 − 0.2 = 1.16          A0 = 1.16 + 0.72·(−1.4) = 0.152
TEST(Gae, MatchesHandComputedValuesAndStopsAtEpisodeEnds) {
  // time-major: [t * envs + e]
  const std::vector<float> rewards = {1, 1, 2, -1, 3, 0.5f};
  const std::vector<float> values = {0.5f, 0.2f, 1.0f, 0.4f, 1.5f, 0.1f};
  const std::vector<uint8_t> ended = {0, 0, 0, 1, 0, 0};
  const std::vector<float> last_values = {2.0f, 0.3f};
  std::vector<float> advantages(6), returns(6);
  compute_gae(rewards, values, ended, last_values, 3, 2, {0.9, 0.8}, advantages, returns);

  const std::vector<double> expected = {4.80272, 0.152, 4.726, -1.4, 3.3, 0.67};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(advantages[i], expected[i], 1e-5) << "index " << i;
    EXPECT_NEAR(returns[i], expected[i] + values[i], 1e-5) << "index " << i;
  }
}

TEST(Gae, LambdaOneIsTheDiscountedReturnMinusTheValue) {
  const std::vector<float> rewards = {1, 1, 1, 1};
  const std::vector<float> values = {0, 0, 0, 0};
  const std::vector<uint8_t> ended = {0, 0, 0, 0};
  const std::vector<float> last_values = {10};
  std::vector<float> advantages(4), returns(4);
  compute_gae(rewards, values, ended, last_values, 4, 1, {0.5, 1.0}, advantages, returns);
  // return_0 = 1 + 0.5 + 0.25 + 0.125 + 0.0625 · 10
  EXPECT_NEAR(returns[0], 1.875 + 0.625, 1e-6);
  EXPECT_NEAR(returns[3], 1 + 0.5 * 10, 1e-6);
}

TEST(Gae, RejectsMismatchedSizes) {
  std::vector<float> a(4), r(4);
  EXPECT_THROW(compute_gae(std::vector<float>(3), std::vector<float>(4), std::vector<uint8_t>(4), std::vector<float>(1),
                           4, 1, {}, a, r),
               std::invalid_argument);
}

}  // namespace
}  // namespace recoil::learning
