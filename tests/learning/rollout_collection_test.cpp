// Rollout collection alone (rollout_collection.hpp): one epoch of a small
// hover scenario, checked against the Gaussian's density and the critic.
#include "recoil/learning/rollout_collection.hpp"

#include <cmath>

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/rollout_buffer.hpp"

namespace recoil::learning {
namespace {

constexpr uint32_t kEnvs = 8, kSteps = 12, kEpisodeSteps = 5;

struct Rollout {
  Scenario scenario;
  PluginRegistry registry = test::test_registry();
  TrainConfig config;
  ActorCritic networks{nullptr};
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(5);
  std::unique_ptr<VecEnv> env;
  RolloutBuffer buffer{kSteps, kEnvs, 19, 3};
  ObservationNormalization normalization = ObservationNormalization::from_statistics(
      std::vector<double>(19, 0.1), std::vector<double>(19, 4.0), 5.0);

  explicit Rollout(double log_std) {
    scenario = test::learning_scenario(test::learning_scenario_text(kEnvs, kEpisodeSteps), {},
                                       test::scratch_folder("rollout"));
    config.horizon_steps = kSteps;
    config.stagger_episode_starts = false;
    networks = ActorCritic(19, 3, std::vector<int64_t>{8}, Activation::elu, log_std);
    networks->initialize(generator);
    env = std::make_unique<VecEnv>(scenario, registry, /*load_policy=*/false);
    env->reset_all();
  }
};

TEST(RolloutCollection, RecordsTheSamplesDensityTheCriticsValuesAndTheNormalisedObservations) {
  Rollout r(-0.7);
  const std::vector<float> first_observation = r.env->buffers().observation;
  RolloutCollector collector(r.config, r.networks, r.scenario.airframe, kEnvs, 19);
  const ValueScale scale{2.0f, 3.0f};
  double sim_s = 0;
  const RolloutEpisodes counted =
      collector.collect(*r.env, r.buffer, r.normalization, scale, r.generator, nullptr, 1, sim_s);
  EXPECT_GT(sim_s, 0);
  // Every environment ends its 5-step episodes at steps 5 and 10 (none crashes that soon from hover).
  EXPECT_EQ(counted.episodes, 2 * kEnvs);
  EXPECT_DOUBLE_EQ(counted.length_sum, 2.0 * kEnvs * kEpisodeSteps);
  EXPECT_TRUE(std::equal(first_observation.begin(), first_observation.end(), r.buffer.observation.begin()));

  const double log_sigma = -0.7, sigma = std::exp(log_sigma);
  torch::NoGradGuard no_grad;
  const torch::Tensor raw = torch::from_blob(r.buffer.observation.data(), {kSteps * kEnvs, 19});
  torch::Tensor normalized = torch::empty_like(raw);
  r.normalization.apply(raw, normalized);
  EXPECT_TRUE(torch::equal(collector.normalized_observations(), normalized));
  const torch::Tensor mean = r.networks->actor->forward(normalized);
  const torch::Tensor value = r.networks->critic->forward(normalized).select(1, 0);
  for (size_t i = 0; i < r.buffer.samples(); ++i) {
    double nlp = 3 * (log_sigma + 0.5 * std::log(2 * M_PI));
    for (size_t k = 0; k < 3; ++k) {
      const double d = (r.buffer.action[3 * i + k] - r.buffer.action_mean[3 * i + k]) / sigma;
      nlp += 0.5 * d * d;
      EXPECT_NEAR(r.buffer.action_mean[3 * i + k], mean[i][k].item<double>(), 1e-5);
    }
    EXPECT_NEAR(r.buffer.neg_log_prob[i], nlp, 1e-4) << "sample " << i;
    EXPECT_NEAR(r.buffer.value[i], 2.0 + 3.0 * value[i].item<double>(), 1e-4) << "sample " << i;
    EXPECT_EQ(r.buffer.episode_ended[i], (i / kEnvs + 1) % kEpisodeSteps == 0) << "sample " << i;
  }
  EXPECT_FALSE(collector.privileged_facts().defined());
}

TEST(RolloutCollection, TheSamplesSpreadAroundTheMeanByTheirStandardDeviation) {
  Rollout r(std::log(0.5));
  RolloutCollector collector(r.config, r.networks, r.scenario.airframe, kEnvs, 19);
  double sim_s = 0;
  collector.collect(*r.env, r.buffer, r.normalization, {}, r.generator, nullptr, 1, sim_s);
  double sum = 0, squares = 0;
  const size_t n = r.buffer.action.size();
  for (size_t i = 0; i < n; ++i) {
    const double e = (r.buffer.action[i] - r.buffer.action_mean[i]) / 0.5;  // ~ N(0, 1)
    sum += e;
    squares += e * e;
  }
  // 288 draws: the mean within 4 standard errors of 0, the variance within 30 % of 1.
  EXPECT_NEAR(sum / n, 0.0, 4.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(squares / n, 1.0, 0.3);
}

TEST(RolloutCollection, WithATeacherTheNoiseFreeObservationsAreStored) {
  Rollout r(-1.0);
  RolloutCollector collector(r.config, r.networks, r.scenario.airframe, kEnvs, 19);
  std::vector<float> clean(r.buffer.observation.size(), -99.0f);
  double sim_s = 0;
  collector.collect(*r.env, r.buffer, r.normalization, {}, r.generator, clean.data(), 1, sim_s);
  // The scenario has no sensor noise: the clean observations are the observations.
  for (size_t i = 0; i < clean.size(); ++i) ASSERT_NEAR(clean[i], r.buffer.observation[i], 1e-6) << i;
}

}  // namespace
}  // namespace recoil::learning
