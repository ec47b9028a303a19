// The epoch loop, and what ties the trainer's parts together: the rollout
// (rollout_collection.hpp), PPO's update (ppo_update.hpp), distillation
// (distillation.hpp), the evaluations and quality checks with their best
// policies (best_evaluation_policy.hpp, quality_checks.hpp), the checkpoint
// (checkpoint.hpp) and the log (train_log.hpp).
#include "recoil/learning/trainer.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Context.h>
#include <torch/optim/adam.h>
#include <torch/utils.h>

#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/state_snapshot.hpp"
#include "recoil/core/thread_pool.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/best_evaluation_policy.hpp"
#include "recoil/learning/checkpoint.hpp"
#include "recoil/learning/distillation.hpp"
#include "recoil/learning/gae.hpp"
#include "recoil/learning/hover_trim.hpp"
#include "recoil/learning/initial_policy.hpp"
#include "recoil/learning/learning_rate_schedule.hpp"
#include "recoil/learning/networks.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/ppo_update.hpp"
#include "recoil/learning/privileged_facts.hpp"
#include "recoil/learning/quality_checks.hpp"
#include "recoil/learning/rollout_buffer.hpp"
#include "recoil/learning/rollout_collection.hpp"
#include "recoil/learning/running_normalizer.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/learning/train_log.hpp"
#include "recoil/pipeline/policy_world.hpp"
#include "recoil/pipeline/rollout.hpp"

namespace recoil::learning {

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

// Every minibatch allocates and frees ~100 MB of activations and gradients.
// With glibc's defaults the large blocks are mmap'ed and the heap top is
// trimmed, so each step page-faults all of it in again: measured 3x slower
// updates on this machine. Keep freed memory for reuse instead (process-wide;
// the trainer owns the process while it runs).
void keep_freed_memory_for_reuse() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

class Trainer {
 public:
  Trainer(const Scenario& scenario, TrainConfig config, PluginRegistry& registry, const TrainOptions& options)
      : scenario_(scenario),
        registry_(registry),
        options_(options),
        config_(std::move(config)),
        stage_scenarios_(curriculum_scenarios(scenario, config_.curriculum)),
        observation_size_(scenario.observation_size()),
        num_envs_(scenario.num_envs),
        batch_size_(static_cast<int64_t>(config_.horizon_steps) * scenario.num_envs),
        buffer_(config_.horizon_steps, scenario.num_envs, observation_size_, RECOIL_ACTION_SIZE),
        observation_stats_(observation_size_),
        value_stats_(1) {
    keep_freed_memory_for_reuse();
    torch::set_num_threads(static_cast<int>(resolve_thread_count(config_.threads)));
    at::globalContext().setDeterministicAlgorithms(true, /*warn_only=*/false);
    generator_ = at::make_generator<at::CPUGeneratorImpl>(stream_seed(config_.seed, kTorchSeedSlot, 0));

    const int64_t critic_inputs =
        observation_size_ + (config_.privileged_critic ? static_cast<int64_t>(kPrivilegedFactCount) : 0);
    networks_ = ActorCritic(observation_size_, RECOIL_ACTION_SIZE, config_.hidden_sizes, config_.activation,
                            config_.initial_log_std, critic_inputs);
    networks_->initialize(generator_);
    optimizer_ = std::make_unique<torch::optim::Adam>(networks_->parameters(),
                                                      torch::optim::AdamOptions(config_.learning_rate).eps(1e-8));
    progress_.learning_rate = config_.learning_rate;
    rollout_ = std::make_unique<RolloutCollector>(config_, networks_, scenario.airframe, num_envs_, observation_size_);
    refresh_normalization();
    if (!config_.quality_scenario_path.empty())
      quality_ = std::make_unique<QualityChecks>(scenario, config_, registry);
    // Here so that a resume can load it; a new training starts it from its first actor (run()).
    if (config_.quality_actor_average_epochs > 0) averaged_actor_ = copy_of(networks_->actor);
  }

  TrainSummary run() {
    check_output_folder(options_.out_dir);  // a file there: one line, not a filesystem error
    fs::create_directories(options_.out_dir);
    const std::string checkpoint_path = options_.out_dir + "/checkpoint.pt";
    TrainSummary summary;
    if (options_.resume) {
      // Rebuilt first so that the identity (resolved plugin configs included) is known.
      rebuild_environments(0);
      identity_ = training_identity(resolved_document());
      CheckpointState state = checkpoint_state();
      state.identity_defaults = training_identity(default_training_document());
      for (const auto& w : load_checkpoint(checkpoint_path, state))
        std::fprintf(stderr, "recoil train: warning: %s (the run continues, but not bit-identically)\n", w.c_str());
      set_learning_rate(*optimizer_, progress_.learning_rate);
      refresh_normalization();
      restore_environments();
    } else {
      if (fs::exists(checkpoint_path))
        throw TrainError(checkpoint_path + " exists: pass --resume to continue that training, or choose another --out");
      rebuild_environments(0);
      identity_ = training_identity(resolved_document());
      if (!config_.initial_policy_path.empty()) {
        start_from_policy(config_, scenario_.file, policy_description(), networks_, observation_stats_);
        refresh_normalization();
      } else if (config_.normalize_observation) {
        // Start from the statistics of the first observations rather than from N(0, 1).
        observation_stats_.update(env_->buffers().observation.data(), num_envs_);
        refresh_normalization();
      }
      if (averaged_actor_) averaged_actor_ = copy_of(networks_->actor);
    }
    const uint32_t resumed_epoch = options_.resume ? progress_.epoch : 0;
    TrainLog log(options_.out_dir + "/train_log.csv", resumed_epoch);
    if (quality_) quality_->start(options_.out_dir, resumed_epoch);
    if (config_.eval_every > 0) best_evaluation_.emplace(options_.out_dir, resumed_epoch, config_.eval_episodes);
    if (!config_.teacher_policy_path.empty())
      distillation_ = std::make_unique<Distillation>(config_, scenario_.file, policy_description(), batch_size_);
    write_scenario();
    summary.first_epoch = progress_.epoch;
    if (!finished()) {
      // More epochs to go: a policy.pt from an earlier, shorter run is no longer this folder's result.
      std::error_code ec;
      fs::remove(options_.out_dir + "/policy.pt", ec);
    } else {
      if (options_.progress)
        std::fprintf(stderr, "recoil train: %s already holds %u of %u epochs%s; nothing to do\n",
                     checkpoint_path.c_str(), progress_.epoch, config_.epochs,
                     progress_.quality_met_epoch ? " (stopped there: the quality check met train.stop_at_p_x_m)" : "");
      // Stopped earlier past this run's train.epochs: the checkpoint is the result.
      if (!fs::exists(options_.out_dir + "/policy.pt")) write_policy(true);
    }

    const auto run_start = Clock::now();
    while (!finished()) {
      const auto epoch_start = Clock::now();
      EpochReport report = run_epoch();
      const bool last_epoch = progress_.epoch >= config_.epochs;
      if (config_.eval_every > 0 && (progress_.epoch % config_.eval_every == 0 || last_epoch))
        report.eval_return = evaluate_and_keep_best();
      if (quality_ && quality_->due(progress_.epoch, last_epoch)) {
        const QualityScore check =
            quality_->check(progress_.epoch, [this](const std::string& path) { save_actor(path, checked_actor()); });
        report.quality_p_x_m = check.p_x_m;
        report.quality_lost = static_cast<int64_t>(check.lost);
        report.quality_aim_error_deg = check.aim_error_deg;
        report.quality_p_norm_m = check.p_norm_m;
        report.quality_worst_aim_error_deg = check.worst_aim_error_deg;
        report.quality_target_ratio = check.target_ratio;
        if (quality_->meets_stop_target(check)) progress_.quality_met_epoch = progress_.epoch;
        if (options_.progress)
          std::fprintf(stderr, "%s\n", quality_progress_line(check, quality_->best()->epoch).c_str());
      }
      const double epoch_s = seconds_since(epoch_start);
      progress_.wall_s += epoch_s;
      report.wall_s = progress_.wall_s;
      summary.epochs.push_back(report);
      log.append(report);
      if (options_.progress) print_progress(report, epoch_s, seconds_since(run_start), summary.epochs.size());

      // A reseed boundary: rebuild now, before the checkpoint, which then holds the rebuilt environments.
      // So is a curriculum stage's start (its episodes from the next epoch on).
      if (progress_.epoch % config_.reseed_every == 0 || curriculum_starts_after(config_.curriculum, progress_.epoch))
        rebuild_environments(progress_.epoch);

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
    if (quality_ && quality_->best()) summary.shipped_quality_epoch = quality_->best()->epoch;
    return summary;
  }

 private:
  // All epochs done, or stopped early by a quality check that met its target.
  bool finished() const { return progress_.epoch >= config_.epochs || progress_.quality_met_epoch != 0; }

  // Evaluates the mean action (on environments built at the first
  // evaluation) and keeps policy_best.pt when it is the best so far.
  double evaluate_and_keep_best() {
    if (!evaluation_) {
      Scenario fixed = scenario_;
      fixed.num_envs = config_.eval_episodes;
      fixed.seed = stream_seed(config_.seed, kEvaluationSeedSlot, 0);
      evaluation_ = std::make_unique<MeanActionEvaluation>(fixed, registry_, networks_->actor);
    }
    const double eval_return = evaluation_->run(normalization_);
    best_evaluation_->offer({progress_.epoch, eval_return},
                            [this](const std::string& path) { save_actor(path, networks_->actor); });
    return eval_return;
  }

  // ---- environments ----------------------------------------------------

  void rebuild_environments(uint32_t epoch) {
    Scenario seeded = stage_scenarios_[curriculum_stages_at(config_.curriculum, epoch)];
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

  // Builds the environments as they were last rebuilt and puts them in the checkpoint's state.
  void restore_environments() {
    rebuild_environments(progress_.env_seed_epoch);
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
    const RolloutEpisodes episodes =
        rollout_->collect(*env_, buffer_, normalization_, value_scale(), generator_,
                          distillation_ ? distillation_->observations().data() : nullptr, progress_.epoch + 1, sim_s);
    if (episodes.episodes > 0) {
      progress_.mean_return = episodes.return_sum / episodes.episodes;
      progress_.mean_episode_length = episodes.length_sum / episodes.episodes;
    }
    report.episodes = episodes.episodes;
    report.mean_return = progress_.mean_return;
    report.mean_episode_length = progress_.mean_episode_length;
    report.sim_s = sim_s;
    report.inference_s = seconds_since(rollout_start) - sim_s;
    const auto update_start = Clock::now();
    update(report);
    if (averaged_actor_)
      move_average_towards(averaged_actor_, networks_->actor, 1.0 / config_.quality_actor_average_epochs);
    report.update_s = seconds_since(update_start);

    progress_.epoch += 1;
    progress_.samples += static_cast<uint64_t>(batch_size_);
    report.epoch = progress_.epoch;
    report.samples = progress_.samples;
    report.learning_rate = progress_.learning_rate;
    return report;
  }

  // GAE, the value statistics, PPO's update, then the observation statistics.
  void update(EpochReport& report) {
    compute_gae(buffer_.reward, buffer_.value, buffer_.episode_ended, buffer_.last_value, config_.horizon_steps,
                num_envs_, {config_.gamma, config_.gae_lambda}, buffer_.advantage, buffer_.value_target);
    if (config_.normalize_value) value_stats_.update(buffer_.value_target.data(), buffer_.value_target.size());
    const auto [value_mean, value_std] = value_scale();

    const int64_t samples = batch_size_;
    PpoBatch batch;
    batch.observation = rollout_->normalized_observations();
    batch.privileged_facts = rollout_->privileged_facts();
    batch.action = torch::from_blob(buffer_.action.data(), {samples, RECOIL_ACTION_SIZE});
    batch.old_mean = torch::from_blob(buffer_.action_mean.data(), {samples, RECOIL_ACTION_SIZE});
    batch.old_neg_log_prob = torch::from_blob(buffer_.neg_log_prob.data(), {samples});
    batch.advantage = torch::from_blob(buffer_.advantage.data(), {samples});
    batch.old_value = (torch::from_blob(buffer_.value.data(), {samples}) - value_mean) / value_std;
    batch.value_target = (torch::from_blob(buffer_.value_target.data(), {samples}) - value_mean) / value_std;

    const bool warmup = progress_.epoch < config_.critic_warmup_epochs;
    PpoDistillation distillation;
    distillation.weight = warmup ? 0.0 : teacher_weight_now();
    if (distillation.weight > 0) distillation_->targets(distillation.target, distillation.inside);
    const double ceiling = annealed_learning_rates();
    const PpoUpdateLosses losses = ppo_update(config_, networks_, *optimizer_, batch, warmup, distillation, generator_,
                                              progress_.learning_rate, ceiling);
    report.policy_loss = losses.policy_loss;
    report.value_loss = losses.value_loss;
    report.entropy = losses.entropy;
    report.kl = losses.kl;

    // After the update, so the update saw the statistics the rollout used.
    if (config_.normalize_observation && config_.update_observation_statistics) {
      const ObservationNormalization before = normalization_;
      observation_stats_.update(buffer_.observation.data(), buffer_.samples());
      refresh_normalization();
      if (config_.compensate_statistics_updates)
        compensate_first_layers(networks_, observation_size_, before, normalization_);
    }
  }

  // train.learning_rate_anneal_from_epoch: this epoch's ceiling of the
  // adaptive rule, the rate brought under it (the constant schedule's rate
  // scaled) before the update. A pure function of the epoch, so a resumed
  // training anneals as an unbroken one.
  double annealed_learning_rates() {
    const LearningRateAnnealing annealing{config_.learning_rate_anneal_from_epoch, config_.epochs,
                                          config_.learning_rate_anneal_final_scale};
    const double factor = annealing.factor(progress_.epoch + 1);
    if (factor == 1.0) return config_.max_learning_rate;
    const double ceiling = config_.max_learning_rate * factor;
    const double rate = config_.schedule == LearningRateSchedule::constant ? config_.learning_rate * factor
                                                                            : std::min(progress_.learning_rate, ceiling);
    if (rate != progress_.learning_rate) {
      progress_.learning_rate = rate;
      set_learning_rate(*optimizer_, rate);
    }
    return ceiling;
  }

  // The distillation weight of this epoch's update (0 without a teacher).
  double teacher_weight_now() const { return distillation_ ? distillation_->weight(progress_.epoch) : 0.0; }

  ValueScale value_scale() const {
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

  // ---- what the training writes --------------------------------------------

  CheckpointState checkpoint_state() {
    CheckpointState s;
    s.identity = identity_;
    s.networks = networks_;
    s.optimizer = optimizer_.get();
    s.observation_stats = &observation_stats_;
    s.value_stats = &value_stats_;
    s.generator = generator_;
    s.progress = &progress_;
    s.averaged_actor = averaged_actor_;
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

  // What the quality checks fly: the actor's weight average with
  // train.quality_actor_average_epochs, else the actor.
  const Mlp& checked_actor() const { return averaged_actor_ ? averaged_actor_ : networks_->actor; }

  // An actor (the trainer's or its average) as a policy file, trimmed at
  // hover when train.trim_hover is on (hover_trim.hpp). The trainer's own
  // actor stays untrimmed: checkpoints and a resume see the network PPO trained.
  void save_actor(const std::string& path, const Mlp& actor) {
    if (!config_.trim_hover) {
      save_policy_file(path, policy_description(), actor, observation_stats_.mean(), observation_stats_.variance());
      return;
    }
    const PolicyFile trimmed =
        trimmed_at_hover({policy_description(), actor, observation_stats_.mean(), observation_stats_.variance()});
    save_policy_file(path, trimmed.description, trimmed.actor, trimmed.observation_mean, trimmed.observation_variance);
  }

  // Finished with quality checks on: policy.pt is the best check's policy (best_quality_policy.hpp).
  void write_policy(bool finished) {
    const std::string unfinished = options_.out_dir + "/policy_unfinished.pt";
    if (!(finished && quality_ && quality_->ship(options_.out_dir + "/policy.pt")))
      save_actor(finished ? options_.out_dir + "/policy.pt" : unfinished, networks_->actor);
    if (finished) {
      std::error_code ec;
      fs::remove(unfinished, ec);
    }
  }

  void print_progress(const EpochReport& r, double epoch_s, double run_s, size_t run_epochs) const {
    std::fprintf(stderr, "%s\n", progress_line(r, config_.epochs, batch_size_, epoch_s, run_s, run_epochs).c_str());
    if (distillation_ && distillation_->inside_share() >= 0)
      std::fprintf(stderr, "%s\n", teacher_progress_line(distillation_->inside_share(), teacher_weight_now()).c_str());
  }

  const Scenario& scenario_;
  PluginRegistry& registry_;
  TrainOptions options_;
  TrainConfig config_;
  std::vector<Scenario> stage_scenarios_;  // [0] the scenario, [k] with k curriculum stages in force
  uint32_t observation_size_, num_envs_;
  int64_t batch_size_;

  std::unique_ptr<VecEnv> env_;
  RolloutBuffer buffer_;
  RunningNormalizer observation_stats_, value_stats_;
  ObservationNormalization normalization_;
  TrainingProgress progress_;
  std::vector<std::string> identity_;

  at::Generator generator_;
  ActorCritic networks_{nullptr};
  Mlp averaged_actor_{nullptr};  // train.quality_actor_average_epochs > 0: what the checks fly
  std::unique_ptr<torch::optim::Adam> optimizer_;
  std::unique_ptr<RolloutCollector> rollout_;
  std::unique_ptr<Distillation> distillation_;             // train.teacher_policy
  std::unique_ptr<MeanActionEvaluation> evaluation_;       // train.eval_every > 0, from the first evaluation
  std::optional<BestEvaluationPolicy> best_evaluation_;    // train.eval_every > 0
  std::unique_ptr<QualityChecks> quality_;                 // train.quality_scenario, read once
};

}  // namespace

TrainSummary train(const Scenario& scenario, const TrainConfig& config, PluginRegistry& registry,
                   const TrainOptions& options) {
  if (config.population > 1)
    throw TrainError("train.population = " + std::to_string(config.population) +
                     ": a population is trained by `recoil train` (population.hpp), one member at a time here");
  Trainer trainer(scenario, config, registry, options);
  return trainer.run();
}

TrainSummary train(const Scenario& scenario, PluginRegistry& registry, const TrainOptions& options) {
  return train(scenario, read_train_config(scenario), registry, options);
}

}  // namespace recoil::learning
