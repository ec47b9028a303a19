#include "recoil/learning/rollout_collection.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include <ATen/ATen.h>
#include <torch/utils.h>

#include "recoil/learning/privileged_facts.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::learning {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

const double kHalfLogTwoPi = 0.5 * std::log(2.0 * M_PI);

}  // namespace

RolloutCollector::RolloutCollector(const TrainConfig& config, ActorCritic networks, const AirframeParams& nominal,
                                   uint32_t envs, int64_t observation_size)
    : config_(config), networks_(std::move(networks)), nominal_(nominal), envs_(envs), observation_size_(observation_size) {
  const int64_t samples = static_cast<int64_t>(config.horizon_steps) * envs;
  actor_inference_ = std::make_unique<MlpInference>(networks_->actor, envs);
  critic_inference_ = std::make_unique<MlpInference>(networks_->critic, envs);
  normalized_observations_ = torch::empty({samples, observation_size});
  last_normalized_ = torch::empty({static_cast<int64_t>(envs), observation_size});
  if (config.privileged_critic) {
    privileged_facts_ = torch::zeros({samples, static_cast<int64_t>(kPrivilegedFactCount)});
    last_privileged_facts_ = torch::zeros({static_cast<int64_t>(envs), static_cast<int64_t>(kPrivilegedFactCount)});
    critic_input_ = torch::empty({static_cast<int64_t>(envs), observation_size + kPrivilegedFactCount});
  }
  noise_ = torch::empty({static_cast<int64_t>(envs), RECOIL_ACTION_SIZE});
  noise_squared_ = torch::empty({static_cast<int64_t>(envs), RECOIL_ACTION_SIZE});
}

RolloutCollector::~RolloutCollector() = default;

void RolloutCollector::write_facts(const VecEnv& env, torch::Tensor& out) const {
  float* row = out.data_ptr<float>();
  for (uint32_t e = 0; e < envs_; ++e, row += kPrivilegedFactCount)
    write_privileged_facts(env.buffers(), nominal_, e, row);
}

// The normalised observation, then the facts (if privileged).
const torch::Tensor& RolloutCollector::critic_input(const torch::Tensor& normalized, const torch::Tensor& facts) {
  if (!config_.privileged_critic) return normalized;
  critic_input_.narrow(1, 0, observation_size_).copy_(normalized);
  critic_input_.narrow(1, observation_size_, kPrivilegedFactCount).copy_(facts);
  return critic_input_;
}

RolloutEpisodes RolloutCollector::collect(VecEnv& env, RolloutBuffer& buffer,
                                          const ObservationNormalization& normalization, ValueScale value_scale,
                                          at::Generator& generator, float* clean_observations, uint32_t epoch,
                                          double& sim_s) {
  torch::NoGradGuard no_grad;
  const uint32_t n = envs_;
  const uint32_t obs = static_cast<uint32_t>(observation_size_);
  const torch::Tensor log_std = networks_->log_std.detach();
  const torch::Tensor std_dev = log_std.exp();
  const float neg_log_prob_offset =
      static_cast<float>(log_std.sum().item<double>() + RECOIL_ACTION_SIZE * kHalfLogTwoPi);
  const float value_mean = value_scale.mean, value_std = value_scale.std;

  RolloutEpisodes counted;
  uint32_t diverged = 0, ended_episodes = 0;
  EpisodeSummary first_diverged{};
  std::vector<int64_t> time_limited;
  time_limited.reserve(n);

  for (uint32_t t = 0; t < config_.horizon_steps; ++t) {
    EnvBuffers& b = env.buffers();
    float* observation = buffer.observation_at(t);
    std::memcpy(observation, b.observation.data(), sizeof(float) * n * obs);
    if (clean_observations) {
      float* clean = clean_observations + static_cast<size_t>(t) * n * obs;
      for (uint32_t e = 0; e < n; ++e) env.noise_free_frame(e, clean + static_cast<size_t>(e) * obs);
    }
    torch::Tensor normalized = normalized_observations_.narrow(0, static_cast<int64_t>(t) * n, n);
    normalization.apply(torch::from_blob(observation, {n, obs}), normalized);

    const torch::Tensor& mean = actor_inference_->run(normalized);
    torch::Tensor facts;
    if (config_.privileged_critic) {
      facts = privileged_facts_.narrow(0, static_cast<int64_t>(t) * n, n);
      write_facts(env, facts);
    }
    const torch::Tensor& value = critic_inference_->run(critic_input(normalized, facts));

    // a = μ + σ ε; −log π(a) = ½ Σ ε² + Σ log σ + k ½ log 2π, of the unclipped a.
    noise_.normal_(0.0, 1.0, generator);
    float* action = buffer.action_at(t);
    torch::Tensor action_out = torch::from_blob(action, {n, RECOIL_ACTION_SIZE});
    at::addcmul_out(action_out, mean, noise_, std_dev);
    torch::from_blob(buffer.action_mean.data() + static_cast<size_t>(t) * n * RECOIL_ACTION_SIZE,
                     {n, RECOIL_ACTION_SIZE})
        .copy_(mean);
    at::mul_out(noise_squared_, noise_, noise_);
    torch::Tensor neg_log_prob = torch::from_blob(buffer.neg_log_prob.data() + static_cast<size_t>(t) * n, {n});
    at::sum_out(neg_log_prob, noise_squared_, {1});
    neg_log_prob.mul_(0.5f).add_(neg_log_prob_offset);
    torch::Tensor value_out = torch::from_blob(buffer.value.data() + static_cast<size_t>(t) * n, {n});
    value_out.copy_(value.select(1, 0)).mul_(value_std).add_(value_mean);

    // The environment clamps to [−1, 1] in place; the buffer keeps the sample.
    std::memcpy(b.action.data(), action, sizeof(float) * n * RECOIL_ACTION_SIZE);
    const auto step_start = Clock::now();
    env.step();
    sim_s += seconds_since(step_start);

    float* reward = buffer.reward.data() + static_cast<size_t>(t) * n;
    uint8_t* ended = buffer.episode_ended.data() + static_cast<size_t>(t) * n;
    std::memcpy(reward, b.reward.data(), sizeof(float) * n);
    time_limited.clear();
    for (uint32_t e = 0; e < n; ++e) {
      ended[e] = b.ended[e] != EpisodeEnd::running;
      if (b.ended[e] == EpisodeEnd::time_limit) time_limited.push_back(e);
    }
    if (!time_limited.empty()) bootstrap_truncated(env, time_limited, reward, value_scale, normalization, facts);
    for (const EpisodeSummary& episode : env.ended_episodes()) {
      if (episode.end == EpisodeEnd::diverged && diverged++ == 0) first_diverged = episode;
      // After a rebuild with staggered starts the first episode is partial: not counted.
      ++ended_episodes;
      if (config_.stagger_episode_starts && episode.episode == 0) continue;
      counted.return_sum += episode.return_sum;
      counted.length_sum += episode.steps;
      ++counted.episodes;
    }
  }

  if (diverged > 0) {
    // A run-away state is no experience to learn from: stop before the update.
    std::ostringstream m;
    m << "the simulation diverged in " << diverged << " of the " << ended_episodes << " episodes that ended in epoch "
      << epoch << " (the first: env " << first_diverged.env << " at t = " << first_diverged.time_s << " s, "
      << first_diverged.detail << "); no policy.pt written";
    throw TrainDiverged(m.str());
  }
  normalization.apply(torch::from_blob(env.buffers().observation.data(), {n, obs}), last_normalized_);
  if (config_.privileged_critic) write_facts(env, last_privileged_facts_);
  const torch::Tensor& last_value = critic_inference_->run(critic_input(last_normalized_, last_privileged_facts_));
  torch::from_blob(buffer.last_value.data(), {n}).copy_(last_value.select(1, 0)).mul_(value_std).add_(value_mean);
  return counted;
}

// Rare (about one environment per step), so allocating is fine. A privileged
// critic reads the facts of the step before (`facts`, the environments have
// restarted since): one policy step early, at the end of an episode whose
// shot is long past.
void RolloutCollector::bootstrap_truncated(const VecEnv& env, const std::vector<int64_t>& envs, float* reward,
                                           ValueScale value_scale, const ObservationNormalization& normalization,
                                           const torch::Tensor& facts) {
  const torch::Tensor index = torch::tensor(envs, torch::kLong);
  const torch::Tensor final_observation =
      torch::from_blob(const_cast<float*>(env.buffers().final_observation.data()),
                       {static_cast<int64_t>(envs_), observation_size_})
          .index_select(0, index);
  torch::Tensor normalized = torch::empty_like(final_observation);
  normalization.apply(final_observation, normalized);
  if (config_.privileged_critic) normalized = torch::cat({normalized, facts.index_select(0, index)}, 1);
  const torch::Tensor value = networks_->critic->forward(normalized).select(1, 0).contiguous();
  const float* v = value.data_ptr<float>();
  for (size_t i = 0; i < envs.size(); ++i)
    reward[envs[i]] += static_cast<float>(config_.gamma) * (v[i] * value_scale.std + value_scale.mean);
}

MeanActionEvaluation::MeanActionEvaluation(const Scenario& fixed, PluginRegistry& registry, Mlp actor)
    : episodes_(fixed.num_envs), observation_size_(fixed.observation_size()) {
  env_ = std::make_unique<VecEnv>(fixed, registry, /*load_policy=*/false);
  inference_ = std::make_unique<MlpInference>(std::move(actor), episodes_);
  normalized_ = torch::empty({static_cast<int64_t>(episodes_), observation_size_});
}

MeanActionEvaluation::~MeanActionEvaluation() = default;

double MeanActionEvaluation::run(const ObservationNormalization& normalization) {
  torch::NoGradGuard no_grad;
  const uint32_t n = episodes_;
  VecEnv& env = *env_;
  env.reset_all();
  std::vector<uint8_t> done(n, 0);
  uint32_t remaining = n;
  double return_sum = 0;
  while (remaining > 0) {
    EnvBuffers& b = env.buffers();
    normalization.apply(torch::from_blob(b.observation.data(), {n, observation_size_}), normalized_);
    const torch::Tensor& mean = inference_->run(normalized_);
    torch::from_blob(b.action.data(), {n, RECOIL_ACTION_SIZE}).copy_(mean.clamp(-1.0, 1.0));
    env.step();
    for (const EpisodeSummary& episode : env.ended_episodes())
      if (episode.episode == 0 && !done[episode.env]) {
        done[episode.env] = 1;
        --remaining;
        return_sum += episode.return_sum;
      }
  }
  return return_sum / n;
}

}  // namespace recoil::learning
