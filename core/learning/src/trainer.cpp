#include "recoil/learning/trainer.hpp"

#include <malloc.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include <ATen/ATen.h>
#include <ATen/CPUGeneratorImpl.h>
#include <torch/types.h>
#include <torch/nn/utils/clip_grad.h>
#include <torch/optim/adam.h>
#include <torch/utils.h>

#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/evaluation.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/rollout.hpp"
#include "recoil/core/state_snapshot.hpp"
#include "recoil/core/thread_pool.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/pipeline/policy_world.hpp"
#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/checkpoint.hpp"
#include "recoil/learning/gae.hpp"
#include "recoil/learning/learning_rate_schedule.hpp"
#include "recoil/learning/networks.hpp"
#include "recoil/learning/hover_trim.hpp"
#include "recoil/learning/privileged_facts.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/ppo_loss.hpp"
#include "recoil/learning/rollout_buffer.hpp"
#include "recoil/learning/running_normalizer.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::learning {

const char* const kTrainLogColumns =
    "epoch,samples,wall_s,mean_return,mean_episode_length,episodes,policy_loss,value_loss,entropy,kl,learning_rate,"
    "sim_s,inference_s,update_s,eval_return,quality_p_x_m,quality_lost";

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Slots of the trainer's own random streams (recoil::stream_seed), apart from
// the ones VecEnv uses for its environments.
constexpr uint32_t kEnvironmentSeedSlot = 0x7e50;
constexpr uint32_t kStaggerSlot = 0x7e51;
constexpr uint32_t kTorchSeedSlot = 0x7e52;
constexpr uint32_t kEvaluationSeedSlot = 0x7e53;

const double kHalfLogTwoPi = 0.5 * std::log(2.0 * M_PI);

// Every minibatch allocates and frees ~100 MB of activations and gradients.
// With glibc's defaults the large blocks are mmap'ed and the heap top is
// trimmed, so each step page-faults all of it in again: measured 3x slower
// updates on this machine. Keep freed memory for reuse instead (process-wide;
// the trainer owns the process while it runs).
void keep_freed_memory_for_reuse() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return text;
}

std::string csv_number(double value) {
  if (!std::isfinite(value)) return "nan";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

// A policy whose mean action the actor is pulled toward (train.teacher_policy).
struct Teacher {
  Mlp actor{nullptr};
  ObservationNormalization normalization;  // its own statistics and clip
  // Its clamped mean action for raw observations [rows, observation_size].
  torch::Tensor act(const torch::Tensor& raw) {
    torch::Tensor z = (raw - normalization.mean) * normalization.inv_std;
    if (std::isfinite(normalization.clip)) z.clamp_(-normalization.clip, normalization.clip);
    return actor->forward(z).clamp(-1.0, 1.0);
  }
};

class Trainer {
 public:
  Trainer(const Scenario& scenario, PluginRegistry& registry, const TrainOptions& options)
      : scenario_(scenario),
        registry_(registry),
        options_(options),
        config_(read_train_config(scenario)),
        observation_size_(scenario.observation_size()),
        num_envs_(scenario.num_envs),
        batch_size_(static_cast<int64_t>(config_.horizon_steps) * scenario.num_envs),
        buffer_(config_.horizon_steps, scenario.num_envs, observation_size_, RECOIL_ACTION_SIZE),
        observation_stats_(observation_size_),
        value_stats_(1),
        schedule_{config_.kl_threshold, config_.min_learning_rate, config_.max_learning_rate} {
    keep_freed_memory_for_reuse();
    torch::set_num_threads(static_cast<int>(resolve_thread_count(config_.threads)));
    at::globalContext().setDeterministicAlgorithms(true, /*warn_only=*/false);
    generator_ = at::make_generator<at::CPUGeneratorImpl>(stream_seed(config_.seed, kTorchSeedSlot, 0));

    networks_ = ActorCritic(observation_size_, RECOIL_ACTION_SIZE, config_.hidden_sizes, config_.activation,
                            config_.initial_log_std, critic_input_size());
    networks_->initialize(generator_);
    optimizer_ = std::make_unique<torch::optim::Adam>(networks_->parameters(),
                                                      torch::optim::AdamOptions(config_.learning_rate).eps(1e-8));
    progress_.learning_rate = config_.learning_rate;

    actor_inference_ = std::make_unique<MlpInference>(networks_->actor, num_envs_);
    critic_inference_ = std::make_unique<MlpInference>(networks_->critic, num_envs_);
    normalized_observations_ = torch::empty({batch_size_, observation_size_});
    last_normalized_ = torch::empty({num_envs_, observation_size_});
    if (config_.privileged_critic) {
      privileged_facts_ = torch::zeros({batch_size_, static_cast<int64_t>(kPrivilegedFactCount)});
      last_privileged_facts_ = torch::zeros({num_envs_, static_cast<int64_t>(kPrivilegedFactCount)});
      critic_rollout_input_ = torch::empty({num_envs_, critic_input_size()});
    }
    noise_ = torch::empty({num_envs_, RECOIL_ACTION_SIZE});
    noise_squared_ = torch::empty({num_envs_, RECOIL_ACTION_SIZE});
    refresh_normalization();
    if (!config_.quality_scenario_path.empty()) {
      // On the training's threads (a sweep job's share of the cores), not the file's.
      std::vector<std::string> overrides = {"scenario.threads=" + std::to_string(scenario.threads)};
      if (config_.quality_seed > 0) overrides.push_back("scenario.seed=" + std::to_string(config_.quality_seed));
      quality_source_ = std::make_unique<pipeline::ScenarioSource>(config_.quality_scenario_path, overrides);
      // What the policy cannot be flown with at all, said before the first epoch.
      const double check_dt_s = quality_source_->shared().timing.policy_dt_s;
      if (check_dt_s != scenario_.timing.policy_dt_s)
        throw TrainError(config_.quality_scenario_path + ": train.quality_scenario flies the policy every " +
                         std::to_string(check_dt_s) + " s (timing.policy_dt_s), this training every " +
                         std::to_string(scenario_.timing.policy_dt_s) + " s");
    }
  }

  TrainSummary run() {
    check_output_folder(options_.out_dir);  // a file there: one line, not a filesystem error
    fs::create_directories(options_.out_dir);
    const std::string checkpoint_path = options_.out_dir + "/checkpoint.pt";
    TrainSummary summary;
    std::vector<std::string> warnings;
    if (options_.resume) {
      // Rebuilt first so that the identity (resolved plugin configs included) is known.
      rebuild_environments(0);
      identity_ = training_identity(resolved_document());
      CheckpointState state = checkpoint_state();
      warnings = load_checkpoint(checkpoint_path, state);
      for (const auto& w : warnings)
        std::fprintf(stderr, "recoil train: warning: %s (the run continues, but not bit-identically)\n", w.c_str());
      optimizer_lr(progress_.learning_rate);
      refresh_normalization();
      restore_environments();
      trim_log(progress_.epoch);
    } else {
      if (fs::exists(checkpoint_path))
        throw TrainError(checkpoint_path + " exists: pass --resume to continue that training, or choose another --out");
      rebuild_environments(0);
      identity_ = training_identity(resolved_document());
      if (!config_.initial_policy_path.empty()) {
        start_from_policy(config_.initial_policy_path);
      } else if (config_.normalize_observation) {
        // Start from the statistics of the first observations rather than from N(0, 1).
        observation_stats_.update(env_->buffers().observation.data(), num_envs_);
        refresh_normalization();
      }
      trim_log(0);
    }
    if (quality_source_) best_quality_.emplace(options_.out_dir, options_.resume ? progress_.epoch : 0);
    if (!config_.teacher_policy_path.empty()) load_teachers();
    write_scenario();
    summary.first_epoch = progress_.epoch;
    if (!finished()) {
      // More epochs to go: a policy.pt from an earlier, shorter run is no longer this folder's result.
      std::error_code ec;
      fs::remove(options_.out_dir + "/policy.pt", ec);
    }

    if (finished()) {
      if (options_.progress)
        std::fprintf(stderr, "recoil train: %s already holds %u of %u epochs%s; nothing to do\n",
                     checkpoint_path.c_str(), progress_.epoch, config_.epochs,
                     progress_.quality_met_epoch ? " (stopped there: the quality check met train.stop_at_p_x_m)" : "");
      // Stopped earlier past this run's train.epochs: the checkpoint is the result.
      if (!fs::exists(options_.out_dir + "/policy.pt")) write_policy(true);
      summary.epochs_completed = progress_.epoch;
      summary.quality_met_epoch = progress_.quality_met_epoch;
      if (best_quality_ && best_quality_->best()) summary.shipped_quality_epoch = best_quality_->best()->epoch;
      return summary;
    }

    std::ofstream log(options_.out_dir + "/train_log.csv", std::ios::app);
    if (!log) throw TrainError(options_.out_dir + "/train_log.csv: cannot write");
    const auto run_start = Clock::now();
    while (!finished()) {
      const auto epoch_start = Clock::now();
      EpochReport report = run_epoch();
      const bool last_epoch = progress_.epoch >= config_.epochs;
      if (config_.eval_every > 0 && (progress_.epoch % config_.eval_every == 0 || last_epoch))
        report.eval_return = evaluate_and_keep_best();
      if (quality_source_ && (progress_.epoch % config_.quality_every == 0 || last_epoch)) {
        const QualityCheck check = check_quality();
        report.quality_p_x_m = check.p_x_m;
        report.quality_lost = static_cast<int64_t>(check.lost);
        if (config_.stop_at_p_x_m > 0 && check.lost == 0 && check.p_x_m <= config_.stop_at_p_x_m)
          progress_.quality_met_epoch = progress_.epoch;
        if (options_.progress)
          std::fprintf(stderr, "recoil train:   quality check: p_x %.4f m, %u lost; the best so far: epoch %u\n",
                       check.p_x_m, check.lost, best_quality_->best()->epoch);
      }
      const double epoch_s = seconds_since(epoch_start);
      progress_.wall_s += epoch_s;
      report.wall_s = progress_.wall_s;
      summary.epochs.push_back(report);
      write_log_row(log, report);
      if (options_.progress) print_progress(report, epoch_s, seconds_since(run_start), summary.epochs.size());

      // A reseed boundary: rebuild now, before the checkpoint, which then holds the rebuilt environments.
      if (progress_.epoch % config_.reseed_every == 0) rebuild_environments(progress_.epoch);

      const bool stop = (options_.stop_requested && options_.stop_requested->load()) ||
                        (options_.stop_after_epoch != 0 && progress_.epoch >= options_.stop_after_epoch);
      const bool last = finished();
      if (stop || last || progress_.epoch % config_.checkpoint_every == 0) write_checkpoint(last);
      if (stop && !last) {
        summary.stopped = true;
        break;
      }
    }
    summary.epochs_completed = progress_.epoch;
    summary.quality_met_epoch = progress_.quality_met_epoch;
    if (best_quality_ && best_quality_->best()) summary.shipped_quality_epoch = best_quality_->best()->epoch;
    return summary;
  }

 private:
  // All epochs done, or stopped early by a quality check that met its target.
  bool finished() const { return progress_.epoch >= config_.epochs || progress_.quality_met_epoch != 0; }

  // ---- quality checks (train.quality_scenario) --------------------------

  struct QualityCheck {
    double p_x_m = std::numeric_limits<double>::quiet_NaN();  // mean over the episodes
    uint32_t lost = 0;                                         // episodes that left the error bound
  };

  // The quality scenario's episodes, flown as this training's policy needs
  // them: its history, trigger and action scaling (what `recoil eval` would
  // take as the policy's own settings), not the file's.
  Scenario quality_scenario(const pipeline::PolicyChoice& choice) const {
    Scenario s = quality_source_->for_policy(choice, config_.quality_episodes);
    s.observation.history_steps = scenario_.observation.history_steps;
    s.trigger = scenario_.trigger;
    s.action.max_collective_thrust_n = scenario_.action.max_collective_thrust_n;
    s.action.max_body_rate_rad_s = scenario_.action.max_body_rate_rad_s;
    return s;
  }

  // Flies this epoch's policy, as policy.pt would hold it, through the mlp
  // plugin on the quality scenario: the numbers `recoil eval` gives for it
  // there. Touches neither the training environments nor the torch
  // generator (the mean action needs no noise), so checks change no training.
  QualityCheck check_quality() {
    const std::string file = fs::absolute(options_.out_dir + "/quality_check.pt").lexically_normal().string();
    save_actor(file);
    pipeline::PolicyChoice choice;
    choice.name = "quality check";
    choice.source = pipeline::PolicySource::policy_file;
    choice.path = file;
    const PolicyEvaluation run = evaluate_policy(quality_scenario(choice), choice.name, {}, &registry_);
    QualityCheck check;
    double sum = 0;
    for (const EpisodeMetrics& episode : run.episodes) {
      sum += episode.p_x;
      check.lost += episode.crashed ? 1u : 0u;
    }
    check.p_x_m = sum / static_cast<double>(run.episodes.size());
    // Kept when it is the best check so far (policy.pt at the end), else removed.
    best_quality_->offer({progress_.epoch, check.p_x_m, check.lost}, file);
    return check;
  }

  // ---- deterministic evaluation and the best policy ---------------------

  // The mean action on train.eval_episodes fixed episodes (their own
  // environments and seed, the same at every evaluation); returns their mean
  // return. Touches neither the training environments nor the torch
  // generator, so a run with evaluations trains exactly as one without.
  double evaluate_mean_action() {
    torch::NoGradGuard no_grad;
    const uint32_t n = config_.eval_episodes;
    if (!eval_env_) {
      Scenario fixed = scenario_;
      fixed.num_envs = n;
      fixed.seed = stream_seed(config_.seed, kEvaluationSeedSlot, 0);
      eval_env_ = std::make_unique<VecEnv>(fixed, registry_, /*load_policy=*/false);
      eval_inference_ = std::make_unique<MlpInference>(networks_->actor, n);
      eval_normalized_ = torch::empty({n, observation_size_});
    }
    VecEnv& env = *eval_env_;
    env.reset_all();
    std::vector<uint8_t> done(n, 0);
    uint32_t remaining = n;
    double return_sum = 0;
    while (remaining > 0) {
      EnvBuffers& b = env.buffers();
      normalization_.apply(torch::from_blob(b.observation.data(), {n, observation_size_}), eval_normalized_);
      const torch::Tensor& mean = eval_inference_->run(eval_normalized_);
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

  // Evaluates, and writes policy_best.pt (with policy_best.toml: its epoch
  // and return) when this is the best evaluation of the training so far.
  double evaluate_and_keep_best() {
    const double eval_return = evaluate_mean_action();
    const std::string best_record = options_.out_dir + "/policy_best.toml";
    double best = -std::numeric_limits<double>::infinity();
    if (fs::exists(best_record)) {  // from before a --resume
      try {
        best = toml::parse(read_input_file(best_record, "best-policy record", kMaxScenarioFileBytes), best_record)["eval_return"]
                   .value_or(best);
      } catch (const toml::parse_error&) {
      }
    }
    if (eval_return > best) {
      save_actor(options_.out_dir + "/policy_best.pt");
      OutputFile record(best_record);
      record.stream() << "# The best deterministic evaluation so far: policy_best.pt is this epoch's policy.\n"
                      << "epoch = " << progress_.epoch << "\neval_return = " << csv_number(eval_return)
                      << "\neval_episodes = " << config_.eval_episodes << "\n";
      record.commit();
    }
    return eval_return;
  }

  // ---- environments ----------------------------------------------------

  void rebuild_environments(uint32_t epoch) {
    Scenario seeded = scenario_;
    seeded.seed = stream_seed(config_.seed, kEnvironmentSeedSlot, epoch);
    env_.reset();
    env_ = std::make_unique<VecEnv>(seeded, registry_, /*load_policy=*/false);
    env_->reset_all();
    if (config_.stagger_episode_starts) {
      // Each environment starts somewhere inside its first episode, so that
      // episodes, shots and time limits are spread over the epochs instead of
      // happening to all environments at once. (Episodes that restart
      // together after early crashes fall into step again.)
      uint64_t rng = stream_seed(config_.seed, kStaggerSlot, epoch);
      const uint32_t episode_steps = scenario_.timing.episode_steps;
      std::vector<uint32_t> start_step(num_envs_);
      for (uint32_t& start : start_step) {
        const auto offset = static_cast<uint32_t>(recoil_rng_uniform(&rng) * episode_steps);
        start = std::min(offset, episode_steps - 1);
      }
      env_->stagger_episode_clocks(start_step);
    }
    progress_.env_seed_epoch = epoch;
  }

  // Builds the environments as they were last rebuilt and puts them in the
  // checkpoint's state.
  void restore_environments() {
    const uint32_t seed_epoch = progress_.env_seed_epoch;
    rebuild_environments(seed_epoch);
    try {
      env_->restore(progress_.environment_snapshot);
    } catch (const SnapshotError& e) {
      throw CheckpointError(options_.out_dir + "/checkpoint.pt: the environments' state: " + e.what());
    }
    progress_.environment_snapshot.clear();
  }

  // ---- one epoch ---------------------------------------------------------

  EpochReport run_epoch() {
    EpochReport report;
    const auto rollout_start = Clock::now();
    double sim_s = 0;
    collect_rollout(report, sim_s);
    report.sim_s = sim_s;
    report.inference_s = seconds_since(rollout_start) - sim_s;
    const auto update_start = Clock::now();
    update(report);
    report.update_s = seconds_since(update_start);

    progress_.epoch += 1;
    progress_.samples += static_cast<uint64_t>(batch_size_);
    report.epoch = progress_.epoch;
    report.samples = progress_.samples;
    report.learning_rate = progress_.learning_rate;
    return report;
  }

  void collect_rollout(EpochReport& report, double& sim_s) {
    torch::NoGradGuard no_grad;
    const uint32_t n = num_envs_;
    const uint32_t obs = observation_size_;
    const torch::Tensor log_std = networks_->log_std.detach();
    const torch::Tensor std_dev = log_std.exp();
    const float neg_log_prob_offset =
        static_cast<float>(log_std.sum().item<double>() + RECOIL_ACTION_SIZE * kHalfLogTwoPi);
    const auto [value_mean, value_std] = value_scale();

    double return_sum = 0, length_sum = 0;
    uint32_t episodes = 0;
    uint32_t diverged = 0, ended_episodes = 0;
    EpisodeSummary first_diverged{};
    std::vector<int64_t> time_limited;
    time_limited.reserve(n);

    for (uint32_t t = 0; t < config_.horizon_steps; ++t) {
      EnvBuffers& b = env_->buffers();
      float* observation = buffer_.observation_at(t);
      std::memcpy(observation, b.observation.data(), sizeof(float) * n * obs);
      if (teacher_.actor) {
        float* clean = teacher_observation_.data() + static_cast<size_t>(t) * n * obs;
        for (uint32_t e = 0; e < n; ++e) env_->noise_free_frame(e, clean + static_cast<size_t>(e) * obs);
      }
      torch::Tensor normalized = normalized_observations_.narrow(0, static_cast<int64_t>(t) * n, n);
      normalization_.apply(torch::from_blob(observation, {n, obs}), normalized);

      const torch::Tensor& mean = actor_inference_->run(normalized);
      torch::Tensor facts;
      if (config_.privileged_critic) {
        facts = privileged_facts_.narrow(0, static_cast<int64_t>(t) * n, n);
        write_facts(facts);
      }
      const torch::Tensor& value = critic_inference_->run(critic_rollout_input(normalized, facts));

      // a = μ + σ ε; −log π(a) = ½ Σ ε² + Σ log σ + k ½ log 2π, of the unclipped a.
      noise_.normal_(0.0, 1.0, generator_);
      float* action = buffer_.action_at(t);
      torch::Tensor action_out = torch::from_blob(action, {n, RECOIL_ACTION_SIZE});
      at::addcmul_out(action_out, mean, noise_, std_dev);
      torch::from_blob(buffer_.action_mean.data() + static_cast<size_t>(t) * n * RECOIL_ACTION_SIZE,
                       {n, RECOIL_ACTION_SIZE})
          .copy_(mean);
      at::mul_out(noise_squared_, noise_, noise_);
      torch::Tensor neg_log_prob = torch::from_blob(buffer_.neg_log_prob.data() + static_cast<size_t>(t) * n, {n});
      at::sum_out(neg_log_prob, noise_squared_, {1});
      neg_log_prob.mul_(0.5f).add_(neg_log_prob_offset);
      torch::Tensor value_out = torch::from_blob(buffer_.value.data() + static_cast<size_t>(t) * n, {n});
      value_out.copy_(value.select(1, 0)).mul_(value_std).add_(value_mean);

      // The environment clamps to [−1, 1] in place; the buffer keeps the sample.
      std::memcpy(b.action.data(), action, sizeof(float) * n * RECOIL_ACTION_SIZE);
      const auto step_start = Clock::now();
      env_->step();
      sim_s += seconds_since(step_start);

      float* reward = buffer_.reward.data() + static_cast<size_t>(t) * n;
      uint8_t* ended = buffer_.episode_ended.data() + static_cast<size_t>(t) * n;
      std::memcpy(reward, b.reward.data(), sizeof(float) * n);
      time_limited.clear();
      for (uint32_t e = 0; e < n; ++e) {
        ended[e] = b.ended[e] != EpisodeEnd::running;
        if (b.ended[e] == EpisodeEnd::time_limit) time_limited.push_back(e);
      }
      if (!time_limited.empty()) bootstrap_truncated(time_limited, reward, value_mean, value_std, facts);
      for (const EpisodeSummary& episode : env_->ended_episodes()) {
        if (episode.end == EpisodeEnd::diverged && diverged++ == 0) first_diverged = episode;
        // After a rebuild with staggered starts the first episode is partial: not counted.
        ++ended_episodes;
        if (config_.stagger_episode_starts && episode.episode == 0) continue;
        return_sum += episode.return_sum;
        length_sum += episode.steps;
        ++episodes;
      }
    }

    if (diverged > 0) {
      // A run-away state is no experience to learn from: stop before the update.
      std::ostringstream m;
      m << "the simulation diverged in " << diverged << " of the " << ended_episodes << " episodes that ended in epoch "
        << progress_.epoch + 1 << " (the first: env " << first_diverged.env << " at t = " << first_diverged.time_s
        << " s, " << first_diverged.detail << "); no policy.pt written";
      throw TrainDiverged(m.str());
    }
    normalization_.apply(torch::from_blob(env_->buffers().observation.data(), {n, obs}), last_normalized_);
    if (config_.privileged_critic) write_facts(last_privileged_facts_);
    const torch::Tensor& last_value = critic_inference_->run(critic_rollout_input(last_normalized_, last_privileged_facts_));
    torch::from_blob(buffer_.last_value.data(), {n}).copy_(last_value.select(1, 0)).mul_(value_std).add_(value_mean);

    if (episodes > 0) {
      progress_.mean_return = return_sum / episodes;
      progress_.mean_episode_length = length_sum / episodes;
    }
    report.episodes = episodes;
    report.mean_return = progress_.mean_return;
    report.mean_episode_length = progress_.mean_episode_length;
  }

  // A time limit truncates the episode: the reward gains γ V(final observation)
  // (see gae.hpp). Rare (about one environment per step), so allocating is fine.
  // A privileged critic reads the facts of the step before (`facts`, the
  // environments have restarted since): one policy step early, at the end
  // of an episode whose shot is long past.
  void bootstrap_truncated(const std::vector<int64_t>& envs, float* reward, float value_mean, float value_std,
                           const torch::Tensor& facts) {
    const torch::Tensor index = torch::tensor(envs, torch::kLong);
    const torch::Tensor final_observation =
        torch::from_blob(env_->buffers().final_observation.data(), {num_envs_, observation_size_}).index_select(0, index);
    torch::Tensor normalized = torch::empty_like(final_observation);
    normalization_.apply(final_observation, normalized);
    if (config_.privileged_critic) normalized = torch::cat({normalized, facts.index_select(0, index)}, 1);
    const torch::Tensor value = networks_->critic->forward(normalized).select(1, 0).contiguous();
    const float* v = value.data_ptr<float>();
    for (size_t i = 0; i < envs.size(); ++i)
      reward[envs[i]] += static_cast<float>(config_.gamma) * (v[i] * value_std + value_mean);
  }

  void update(EpochReport& report) {
    compute_gae(buffer_.reward, buffer_.value, buffer_.episode_ended, buffer_.last_value, config_.horizon_steps,
                num_envs_, {config_.gamma, config_.gae_lambda}, buffer_.advantage, buffer_.value_target);
    if (config_.normalize_value) value_stats_.update(buffer_.value_target.data(), buffer_.value_target.size());
    const auto [value_mean, value_std] = value_scale();

    const int64_t samples = batch_size_;
    const torch::Tensor value_target =
        (torch::from_blob(buffer_.value_target.data(), {samples}) - value_mean) / value_std;
    const torch::Tensor old_value = (torch::from_blob(buffer_.value.data(), {samples}) - value_mean) / value_std;
    torch::Tensor advantage = torch::from_blob(buffer_.advantage.data(), {samples});
    if (config_.normalize_advantage) advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8);
    const torch::Tensor action = torch::from_blob(buffer_.action.data(), {samples, RECOIL_ACTION_SIZE});
    const torch::Tensor old_mean = torch::from_blob(buffer_.action_mean.data(), {samples, RECOIL_ACTION_SIZE});
    const torch::Tensor old_neg_log_prob = torch::from_blob(buffer_.neg_log_prob.data(), {samples});
    const torch::Tensor old_log_std = networks_->log_std.detach().clone();

    const PpoCoefficients coefficients{config_.clip_ratio,         config_.clip_value_loss,
                                       config_.critic_coefficient, config_.entropy_coefficient,
                                       config_.bounds_loss_coefficient, config_.action_soft_bound};
    const std::vector<torch::Tensor> parameters = networks_->parameters();
    const int64_t minibatch = config_.minibatch_size;
    const int64_t minibatches = samples / minibatch;
    const bool warmup = critic_warming_up();
    const double teacher_weight = warmup ? 0.0 : teacher_weight_now();
    torch::Tensor teacher_target, teacher_inside;
    if (teacher_weight > 0) teacher_targets(teacher_target, teacher_inside);
    double policy_sum = 0, value_sum = 0, entropy_sum = 0, kl_sum = 0;
    for (uint32_t mini_epoch = 0; mini_epoch < config_.mini_epochs; ++mini_epoch) {
      const torch::Tensor order = torch::randperm(samples, generator_, torch::kLong);
      double epoch_kl = 0;
      for (int64_t m = 0; m < minibatches; ++m) {
        const torch::Tensor index = order.narrow(0, m * minibatch, minibatch);
        PpoSamples s;
        s.action = action.index_select(0, index);
        s.old_neg_log_prob = old_neg_log_prob.index_select(0, index);
        s.advantage = advantage.index_select(0, index);
        s.old_value = old_value.index_select(0, index);
        s.value_target = value_target.index_select(0, index);
        s.old_mean = old_mean.index_select(0, index);
        s.old_log_std = old_log_std;
        const torch::Tensor observation = normalized_observations_.index_select(0, index);

        const torch::Tensor mean = networks_->actor->forward(observation);
        const torch::Tensor critic_input =
            config_.privileged_critic ? torch::cat({observation, privileged_facts_.index_select(0, index)}, 1) : observation;
        const torch::Tensor value = networks_->critic->forward(critic_input).select(1, 0);
        const PpoLoss loss = ppo_loss(mean, networks_->log_std, value, s, coefficients);
        optimizer_->zero_grad();
        if (warmup) {
          loss.critic_total.backward();
        } else if (teacher_weight > 0) {
          const torch::Tensor distance = (mean - teacher_target.index_select(0, index)).square().sum(1);
          const torch::Tensor distillation = (distance * teacher_inside.index_select(0, index)).mean();
          (loss.total + teacher_weight * distillation).backward();
        } else {
          loss.total.backward();
        }
        torch::nn::utils::clip_grad_norm_(parameters, config_.max_grad_norm);
        optimizer_->step();

        policy_sum += loss.policy.item<double>();
        value_sum += loss.value.item<double>();
        entropy_sum += loss.entropy.item<double>();
        epoch_kl += loss.kl.item<double>();
      }
      epoch_kl /= static_cast<double>(minibatches);
      kl_sum += epoch_kl;
      if (config_.schedule == LearningRateSchedule::adaptive && !warmup) {
        progress_.learning_rate = schedule_.next(progress_.learning_rate, epoch_kl);
        optimizer_lr(progress_.learning_rate);
      }
    }
    const double updates = static_cast<double>(minibatches) * config_.mini_epochs;
    report.policy_loss = policy_sum / updates;
    report.value_loss = value_sum / updates;
    report.entropy = entropy_sum / updates;
    report.kl = kl_sum / config_.mini_epochs;

    // After the update, so the update saw the statistics the rollout used.
    if (config_.normalize_observation && config_.update_observation_statistics) {
      const ObservationNormalization before = normalization_;
      observation_stats_.update(buffer_.observation.data(), buffer_.samples());
      refresh_normalization();
      if (config_.compensate_statistics_updates) compensate_first_layers(before, normalization_);
    }
  }

  // train.compensate_statistics_updates: with z = (x − μ) s the normalised
  // input and y = W z + b the first layer, W' = W diag(s / s') and
  // b' = b + W diag(s) (μ' − μ) give W' z' + b' = W z + b for every x.
  // Inputs the old statistics clipped now reach the networks unclipped,
  // which is the point: a policy trained on narrow episodes sees them.
  void compensate_first_layers(const ObservationNormalization& before, const ObservationNormalization& after) {
    torch::NoGradGuard no_grad;
    const torch::Tensor shift = (after.mean - before.mean) * before.inv_std;  // [inputs]
    const torch::Tensor ratio = torch::where(after.inv_std > 0, before.inv_std / after.inv_std, torch::zeros_like(after.inv_std));
    for (Mlp* net : {&networks_->actor, &networks_->critic}) {
      // [outputs, inputs]; a privileged critic's facts come after the observation, unscaled.
      const torch::Tensor weight = (*net)->weight(0).narrow(1, 0, observation_size_);
      const torch::Tensor& bias = (*net)->bias(0);
      bias.add_(torch::mv(weight, shift));  // with the old W
      weight.mul_(ratio.unsqueeze(0));
    }
  }

  // ---- helpers -------------------------------------------------------------

  // What keeps a policy file's actor from reading this scenario's
  // observations and commanding its actions (the network may differ).
  std::vector<std::string> incompatibilities(const PolicyDescription& d, bool rescaled_actions = false) {
    const PolicyDescription here = policy_description();
    std::vector<std::string> problems;
    if (d.observation_size != here.observation_size || d.history_steps != here.history_steps)
      problems.push_back("observation size " + std::to_string(d.observation_size) + " (history " +
                         std::to_string(d.history_steps) + "), this scenario's is " +
                         std::to_string(here.observation_size) + " (history " + std::to_string(here.history_steps) + ")");
    if (d.normalize_observation != here.normalize_observation)
      problems.push_back("normalize_observation differs from train.normalize_observation");
    if (d.observes_trigger != here.observes_trigger)
      problems.push_back(std::string(d.observes_trigger ? "observes" : "never observed") +
                         " a trigger, this scenario " + (here.observes_trigger ? "has one" : "has none"));
    if (d.policy_dt_s != here.policy_dt_s)
      problems.push_back("another policy rate than this scenario's [timing]");
    if (!rescaled_actions &&
        (d.max_collective_thrust_n != here.max_collective_thrust_n || d.max_body_rate_rad_s != here.max_body_rate_rad_s))
      problems.push_back("another action scaling than this scenario's [action] (for an initial policy: "
                         "train.rescale_initial_policy_actions = true scales its actor to it)");
    return problems;
  }

  // train.teacher_policy (or fallback_teacher_policy, named by `key`): its
  // actor and its own normalisation, read once.
  Teacher load_teacher(const std::string& path, const std::string& key) {
    PolicyFile policy = load_policy_file(path);
    const std::vector<std::string> problems = incompatibilities(policy.description);
    if (!problems.empty()) {
      std::string message = scenario_.file + ": train." + key + ": " + path + " cannot teach this training:";
      for (const auto& p : problems) message += "\n  " + p;
      throw TrainError(message);
    }
    if (policy.description.history_steps != 0)
      throw TrainError(scenario_.file + ": train." + key + ": " + path +
                       ": a teacher reads the true state of the present step, so it must have no history "
                       "(observation.history_steps = 0)");
    return {policy.actor, normalization_of(policy, observation_size_)};
  }

  void load_teachers() {
    teacher_ = load_teacher(config_.teacher_policy_path, "teacher_policy");
    if (!config_.fallback_teacher_policy_path.empty())
      fallback_teacher_ = load_teacher(config_.fallback_teacher_policy_path, "fallback_teacher_policy");
    if (config_.teacher_range == TrainConfig::TeacherRange::outside_initial_policy)
      initial_normalization_ = normalization_of(load_policy_file(config_.initial_policy_path), observation_size_);
    teacher_observation_.assign(static_cast<size_t>(batch_size_) * observation_size_, 0.0f);
  }

  // The teacher's clamped mean action on every sample of the rollout, and
  // 1 where train.teacher_range selects the sample, else 0. With a fallback
  // teacher, the fallback's action on the samples the range leaves out, and
  // 1 on every sample.
  void teacher_targets(torch::Tensor& target, torch::Tensor& inside) {
    torch::NoGradGuard no_grad;
    const torch::Tensor raw = torch::from_blob(teacher_observation_.data(), {batch_size_, observation_size_});
    if (config_.teacher_range == TrainConfig::TeacherRange::outside_initial_policy) {
      inside = 1.0f - inside_clip_range(raw, initial_normalization_);
    } else {
      inside = inside_clip_range(raw, teacher_.normalization);
    }
    if (config_.teacher_range == TrainConfig::TeacherRange::teacher_during_warning)  // o_t, the frame's last entry
      inside.mul_((raw.select(1, RECOIL_OBS_FRAME_SIZE - 1) != 0).to(torch::kFloat));
    target = teacher_.act(raw);
    if (fallback_teacher_.actor) {
      target = torch::where(inside.unsqueeze(1) > 0, target, fallback_teacher_.act(raw));
      teacher_inside_share_ = inside.mean().item<double>();
      inside = torch::ones_like(inside);
    } else {
      teacher_inside_share_ = inside.mean().item<double>();
    }
  }

  static ObservationNormalization normalization_of(const PolicyFile& policy, int64_t observation_size) {
    return policy.description.normalize_observation
               ? ObservationNormalization::from_statistics(policy.observation_mean, policy.observation_variance,
                                                           policy.description.observation_clip)
               : ObservationNormalization::identity(observation_size);
  }

  // 1 for each row of raw whose every normalised entry lies inside the clip range, else 0.
  static torch::Tensor inside_clip_range(const torch::Tensor& raw, const ObservationNormalization& n) {
    if (!std::isfinite(n.clip)) return torch::ones({raw.size(0)});
    return (((raw - n.mean) * n.inv_std).abs() <= n.clip).all(1).to(torch::kFloat);
  }

  // The distillation weight of this epoch's update (0 without a teacher).
  double teacher_weight_now() const {
    if (!teacher_.actor) return 0.0;
    if (!config_.teacher_fade) return config_.teacher_weight;
    const double first = config_.critic_warmup_epochs, last = config_.epochs;
    return config_.teacher_weight * std::max(0.0, (last - progress_.epoch) / std::max(1.0, last - first));
  }

  // train.initial_policy: the actor's weights and the observation statistics
  // from a policy file. The statistics count as kInitialPolicyObservationRows
  // rows, so the new scenario's observations move them over tens of epochs
  // rather than at once (the actor reads them through the normaliser).
  void start_from_policy(const std::string& path) {
    constexpr double kInitialPolicyObservationRows = 1e6;
    const PolicyFile policy = load_policy_file(path);
    const PolicyDescription& d = policy.description;
    const PolicyDescription here = policy_description();
    std::vector<std::string> problems = incompatibilities(d, config_.rescale_initial_policy_actions);
    if (d.hidden_sizes != here.hidden_sizes || d.activation != here.activation)
      problems.push_back("another network than train.hidden_sizes / train.activation");
    if (!problems.empty()) {
      std::string message = scenario_.file + ": train.initial_policy: " + path + " cannot start this training:";
      for (const auto& p : problems) message += "\n  " + p;
      throw TrainError(message);
    }
    {
      torch::NoGradGuard no_grad;
      const std::vector<torch::Tensor> from = policy.actor->parameters(), to = networks_->actor->parameters();
      for (size_t i = 0; i < to.size(); ++i) to[i].copy_(from[i]);
      if (config_.rescale_initial_policy_actions) {
        // The mean action is the output layer's y = W h + b: row k scaled by
        // old / new commands the same physical value under the new scaling.
        const double ratios[RECOIL_ACTION_SIZE] = {d.max_collective_thrust_n / here.max_collective_thrust_n,
                                                   d.max_body_rate_rad_s / here.max_body_rate_rad_s,
                                                   d.max_body_rate_rad_s / here.max_body_rate_rad_s};
        const size_t out = networks_->actor->layers() - 1;
        for (int64_t k = 0; k < RECOIL_ACTION_SIZE; ++k) {
          networks_->actor->weight(out)[k].mul_(ratios[k]);
          networks_->actor->bias(out)[k].mul_(ratios[k]);
        }
      }
    }
    if (config_.normalize_observation) {
      auto restore = [&](const std::vector<double>& mean, const std::vector<double>& variance) {
        std::vector<double> squared_deviations(variance);
        for (double& v : squared_deviations) v *= kInitialPolicyObservationRows;
        observation_stats_.restore(kInitialPolicyObservationRows, mean, std::move(squared_deviations));
        refresh_normalization();
      };
      restore(policy.observation_mean, policy.observation_variance);
      const ObservationNormalization initial = normalization_;
      if (!config_.initial_observation_statistics_path.empty()) {
        const PolicyFile wider = load_policy_file(config_.initial_observation_statistics_path);
        if (wider.observation_mean.size() != policy.observation_mean.size())
          throw TrainError(scenario_.file + ": train.initial_observation_statistics: " +
                           config_.initial_observation_statistics_path + ": observation size " +
                           std::to_string(wider.observation_mean.size()) + ", the initial policy's is " +
                           std::to_string(policy.observation_mean.size()));
        restore(wider.observation_mean, wider.observation_variance);
        compensate_first_layers(initial, normalization_);
      }
    }
  }

  bool critic_warming_up() const { return progress_.epoch < config_.critic_warmup_epochs; }

  int64_t critic_input_size() const {
    return observation_size_ + (config_.privileged_critic ? static_cast<int64_t>(kPrivilegedFactCount) : 0);
  }

  // train.privileged_critic: every environment's facts as they stand, into out [num_envs, facts].
  void write_facts(torch::Tensor& out) {
    float* row = out.data_ptr<float>();
    for (uint32_t e = 0; e < num_envs_; ++e, row += kPrivilegedFactCount)
      write_privileged_facts(env_->buffers(), scenario_.airframe, e, row);
  }

  // The critic's input in the rollout: the normalised observation, then the facts (if privileged).
  const torch::Tensor& critic_rollout_input(const torch::Tensor& normalized, const torch::Tensor& facts) {
    if (!config_.privileged_critic) return normalized;
    critic_rollout_input_.narrow(1, 0, observation_size_).copy_(normalized);
    critic_rollout_input_.narrow(1, observation_size_, kPrivilegedFactCount).copy_(facts);
    return critic_rollout_input_;
  }

  std::pair<float, float> value_scale() const {
    if (!config_.normalize_value) return {0.0f, 1.0f};
    return {static_cast<float>(value_stats_.mean()[0]),
            static_cast<float>(std::sqrt(value_stats_.variance()[0] + kNormalizationEpsilon))};
  }

  void refresh_normalization() {
    normalization_ = config_.normalize_observation
                         ? ObservationNormalization::from_statistics(observation_stats_.mean(),
                                                                     observation_stats_.variance(),
                                                                     config_.observation_clip)
                         : ObservationNormalization::identity(observation_size_);
  }

  void optimizer_lr(double learning_rate) {
    for (auto& group : optimizer_->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
  }

  CheckpointState checkpoint_state() {
    CheckpointState s;
    s.identity = identity_;
    s.networks = networks_;
    s.optimizer = optimizer_.get();
    s.observation_stats = &observation_stats_;
    s.value_stats = &value_stats_;
    s.generator = generator_;
    s.progress = &progress_;
    return s;
  }

  toml::table resolved_document() {
    toml::table resolved = resolved_scenario(*env_);
    resolved.insert_or_assign("train", config_.resolved);
    return resolved;
  }

  void write_scenario() {
    OutputFile file(options_.out_dir + "/scenario.toml");
    file.stream() << "# Resolved by `recoil train`: every value, defaults included.\n"
                  << toml::toml_formatter(resolved_document(), toml::toml_formatter::default_flags |
                                                                    toml::format_flags::relaxed_float_precision)
                  << "\n";
    file.commit();
    write_provenance(options_.out_dir, {{"", plugins_in_use(*env_)}});
    write_data_dictionary(options_.out_dir, {"train_log.csv"});
  }

  // `finished`: train.epochs are done, the policy goes to policy.pt.
  void write_checkpoint(bool finished) {
    progress_.environment_snapshot = env_->snapshot();
    save_checkpoint(options_.out_dir + "/checkpoint.pt", checkpoint_state());
    progress_.environment_snapshot.clear();
    write_policy(finished);
  }

  PolicyDescription policy_description() {
    PolicyDescription d;
    d.observation_size = observation_size_;
    d.history_steps = scenario_.observation.history_steps;
    d.action_size = RECOIL_ACTION_SIZE;
    d.hidden_sizes = config_.hidden_sizes;
    d.activation = config_.activation;
    d.observes_trigger = scenario_.trigger.name_or_path != "none";
    d.max_collective_thrust_n = scenario_.action.max_collective_thrust_n;
    d.max_body_rate_rad_s = scenario_.action.max_body_rate_rad_s;
    d.policy_dt_s = scenario_.timing.policy_dt_s;
    d.normalize_observation = config_.normalize_observation;
    d.observation_clip = config_.observation_clip;
    // The scenario's file name only: a shipped policy must not carry where it was trained.
    d.trained_on = "scenario '" + scenario_.name + "' (" + fs::path(scenario_.file).filename().string() + "), disturbance '" +
                   scenario_.disturbance_names() + "', trigger '" + scenario_.trigger.name_or_path + "', seed " +
                   std::to_string(config_.seed) + ", epoch " + std::to_string(progress_.epoch);
    d.trigger_plugin = scenario_.trigger.name_or_path;
    d.disturbance_plugin = scenario_.disturbance_names();
    if (PluginInstance* trigger = env_->plugin(RECOIL_KIND_TRIGGER)) {
      std::ostringstream config;
      config << toml::toml_formatter(trigger->config().resolved);
      d.trigger_config_toml = config.str();
    }
    d.world_toml = pipeline::world_toml(pipeline::world_of(*env_));  // the world it is trained in
    return d;
  }

  // The actor as a policy file, trimmed at hover when train.trim_hover is on
  // (hover_trim.hpp). The trainer's own actor stays untrimmed: checkpoints
  // and a resume see the network PPO trained.
  void save_actor(const std::string& path) {
    if (!config_.trim_hover) {
      save_policy_file(path, policy_description(), networks_->actor, observation_stats_.mean(),
                       observation_stats_.variance());
      return;
    }
    const PolicyFile trimmed = trimmed_at_hover(
        {policy_description(), networks_->actor, observation_stats_.mean(), observation_stats_.variance()});
    save_policy_file(path, trimmed.description, trimmed.actor, trimmed.observation_mean, trimmed.observation_variance);
  }

  // Finished with quality checks on: policy.pt is the best check's policy (best_quality_policy.hpp).
  void write_policy(bool finished) {
    const std::string unfinished = options_.out_dir + "/policy_unfinished.pt";
    if (!(finished && best_quality_ && best_quality_->ship(options_.out_dir + "/policy.pt")))
      save_actor(finished ? options_.out_dir + "/policy.pt" : unfinished);
    if (finished) {
      std::error_code ec;
      fs::remove(unfinished, ec);
    }
  }

  // Keeps the header and the rows of epochs <= `epoch` (rows past the
  // checkpoint were written by a run that did not reach its next checkpoint).
  void trim_log(uint32_t epoch) {
    const std::string path = options_.out_dir + "/train_log.csv";
    std::string kept = std::string(kTrainLogColumns) + "\n";
    if (epoch > 0 && fs::exists(path)) {
      std::ifstream in = open_input_file(path, "training log", kMaxRunTableBytes);
      std::string line;
      bool header = true;
      while (std::getline(in, line)) {
        if (header) {
          header = false;
          continue;
        }
        if (!line.empty() && std::stoul(line.substr(0, line.find(','))) <= epoch) kept += line + "\n";
      }
    }
    OutputFile file(path);
    file.stream() << kept;
    file.commit();
  }

  void write_log_row(std::ofstream& log, const EpochReport& r) {
    log << r.epoch << ',' << r.samples << ',' << csv_number(r.wall_s) << ',' << csv_number(r.mean_return) << ','
        << csv_number(r.mean_episode_length) << ',' << r.episodes << ',' << csv_number(r.policy_loss) << ','
        << csv_number(r.value_loss) << ',' << csv_number(r.entropy) << ',' << csv_number(r.kl) << ','
        << csv_number(r.learning_rate) << ',' << csv_number(r.sim_s) << ',' << csv_number(r.inference_s) << ','
        << csv_number(r.update_s) << ',' << csv_number(r.eval_return) << ',' << csv_number(r.quality_p_x_m) << ','
        << (r.quality_lost < 0 ? std::string("nan") : std::to_string(r.quality_lost)) << '\n';
    log.flush();
    if (!log) throw TrainError(options_.out_dir + "/train_log.csv: write failed (is the disk full?)");
  }

  void print_progress(const EpochReport& r, double epoch_s, double run_s, size_t run_epochs) const {
    const double remaining = (config_.epochs - r.epoch) * run_s / static_cast<double>(run_epochs);
    const double total = r.sim_s + r.inference_s + r.update_s;
    // No episode counted yet (staggered first episodes are partial): "-".
    char episode_text[64] = "return        -  length      -";
    if (std::isfinite(r.mean_return))
      std::snprintf(episode_text, sizeof episode_text, "return %8.2f  length %6.1f", r.mean_return,
                    r.mean_episode_length);
    std::fprintf(stderr,
                 "recoil train: epoch %u/%u  %s  %7.0f samples/s "
                 "(sim %2.0f%%, inference %2.0f%%, update %2.0f%%)  lr %.2e  kl %.4f  ETA %s\n",
                 r.epoch, config_.epochs, episode_text, batch_size_ / epoch_s, 100 * r.sim_s / total,
                 100 * r.inference_s / total, 100 * r.update_s / total, r.learning_rate, r.kl,
                 format_duration(remaining).c_str());
    if (teacher_inside_share_ >= 0)
      std::fprintf(stderr, "recoil train:   teacher: %.0f%% of the samples inside its range, weight %.3g\n",
                   100 * teacher_inside_share_, teacher_weight_now());
  }

  const Scenario& scenario_;
  PluginRegistry& registry_;
  TrainOptions options_;
  TrainConfig config_;
  uint32_t observation_size_, num_envs_;
  int64_t batch_size_;

  std::unique_ptr<VecEnv> env_;
  RolloutBuffer buffer_;
  RunningNormalizer observation_stats_, value_stats_;
  ObservationNormalization normalization_;
  AdaptiveLearningRate schedule_;
  TrainingProgress progress_;
  std::vector<std::string> identity_;

  at::Generator generator_;
  ActorCritic networks_{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer_;
  std::unique_ptr<MlpInference> actor_inference_, critic_inference_;
  // train.privileged_critic: the facts of every sample of the rollout [batch, facts], of the
  // state after it [envs, facts], and the critic's rollout input [envs, observation + facts].
  torch::Tensor privileged_facts_, last_privileged_facts_, critic_rollout_input_;
  Teacher teacher_, fallback_teacher_;              // train.teacher_policy, fallback_teacher_policy (null actor: none)
  double teacher_inside_share_ = -1;               // of the last update's samples in the teacher's range; < 0: none yet
  ObservationNormalization initial_normalization_;  // the initial policy's own (train.initial_policy)
  std::vector<float> teacher_observation_;          // [T·N, obs] the rollout's observations without sensor noise
  std::unique_ptr<VecEnv> eval_env_;               // train.eval_every > 0: the fixed evaluation episodes
  std::unique_ptr<pipeline::ScenarioSource> quality_source_;  // train.quality_scenario, read once
  std::optional<BestQualityPolicy> best_quality_;             // with quality_source_: the best check's policy
  std::unique_ptr<MlpInference> eval_inference_;
  torch::Tensor eval_normalized_;
  torch::Tensor normalized_observations_;  // [T·N, obs] as the rollout normalised them
  torch::Tensor last_normalized_;          // [N, obs]
  torch::Tensor noise_, noise_squared_;    // [N, A]
};

}  // namespace

TrainSummary train(const Scenario& scenario, PluginRegistry& registry, const TrainOptions& options) {
  Trainer trainer(scenario, registry, options);
  return trainer.run();
}

}  // namespace recoil::learning
