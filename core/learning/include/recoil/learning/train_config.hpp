// The [train] section of a scenario: every PPO hyper-parameter, typed, with
// the defaults of docs/model.md §4 (Aerial Gym's rl_games file for position control).
// Read with the same checks as the other sections: unknown keys, wrong types
// and out-of-range values are errors with file:line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/scenario.hpp"
#include "recoil/learning/activation.hpp"
#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/curriculum.hpp"

namespace recoil::learning {

enum class LearningRateSchedule { adaptive, constant };

struct TrainConfig {
  // Sizes. The environment count is [scenario] envs (training scenarios set 1024).
  uint32_t num_envs = 1024;
  uint32_t epochs = 1000;
  uint32_t horizon_steps = 32;     // policy steps per environment per epoch
  uint32_t minibatch_size = 8192;  // must divide num_envs * horizon_steps
  uint32_t mini_epochs = 4;

  // Returns and advantages.
  double gamma = 0.99;
  double gae_lambda = 0.95;
  bool normalize_advantage = true;  // per batch: (A - mean) / (std + 1e-8)

  // PPO objective. loss = policy + 0.5 critic_coefficient value - entropy_coefficient entropy
  //                       + bounds_loss_coefficient bounds   (the rl_games weighting)
  double clip_ratio = 0.2;
  bool clip_value_loss = true;
  double entropy_coefficient = 1e-4;
  double critic_coefficient = 2.0;
  double bounds_loss_coefficient = 1e-4;
  double action_soft_bound = 1.1;  // the bounds loss penalises |mean| beyond this
  double max_grad_norm = 1.0;

  // Adam and the rl_games "adaptive" rule, applied after each mini-epoch on its mean KL.
  double learning_rate = 1e-4;
  LearningRateSchedule schedule = LearningRateSchedule::adaptive;
  double kl_threshold = 0.016;
  double min_learning_rate = 1e-6;
  double max_learning_rate = 1e-2;
  // Annealing (learning_rate_schedule.hpp's LearningRateAnnealing): > 0, after
  // this epoch the adaptive rule's ceiling (the constant schedule's rate)
  // falls linearly to learning_rate_anneal_final_scale times its value at
  // the last epoch. 0: no annealing.
  uint32_t learning_rate_anneal_from_epoch = 0;
  double learning_rate_anneal_final_scale = 0.1;

  // Normalisation (running statistics, saved with the policy).
  bool normalize_observation = true;
  bool normalize_value = true;
  double observation_clip = 5.0;  // normalised observations are clamped to ±this

  // Networks: actor and critic are separate MLPs of the same shape.
  std::vector<int64_t> hidden_sizes = {256, 256, 256};
  Activation activation = Activation::elu;
  double initial_log_std = 0.0;  // state-independent, learned

  // Bookkeeping.
  uint32_t checkpoint_every = 50;  // epochs; also at the end and on SIGINT/SIGTERM
  // The environments are rebuilt from a seed derived from (seed, epoch) every
  // this many epochs. A rebuild restarts every episode at once, a jolt to the
  // data distribution (measured: it tipped a 3 × 256 run into a collapse at
  // lr 1e-2), so keep rebuilds rare; set it >= epochs for none. (Checkpoints
  // store the environments' state snapshot, whatever this is.)
  uint32_t reseed_every = 250;
  // After each rebuild, start every environment at a random point of its
  // episode so that episodes (and shots) do not all happen in lock-step.
  bool stagger_episode_starts = true;
  uint32_t threads = 0;  // libtorch threads; default [scenario] threads, 0 = all cores
  // Every this many epochs (and after the last), fly the mean action on
  // eval_episodes fixed episodes and keep the best policy as policy_best.pt; 0: never.
  uint32_t eval_every = 0;
  uint32_t eval_episodes = 16;

  // Quality checks, an evaluation-based stop. Every quality_every epochs
  // (and after the last) the mean action flies quality_episodes episodes of
  // quality_scenario (a scenario file relative to this one, typically the
  // paper's protocol; "" = no checks), one per environment as `recoil eval`
  // flies them, with that file's seed or quality_seed (> 0) in its place;
  // train_log.csv gets the mean p_x (m) and the lost episodes. With
  // stop_at_p_x_m > 0, the first check with p_x <= stop_at_p_x_m and no
  // lost episode ends the training there and ships that policy as policy.pt.
  std::string quality_scenario;       // as written in the file
  std::string quality_scenario_path;  // resolved against the scenario's folder
  uint32_t quality_every = 10;
  uint32_t quality_episodes = 32;
  uint64_t quality_seed = 0;
  // Validation conditions beside the protocol ("disturbance.0.config.shots=3",
  // "action.latency_steps=[2, 2]"): each check also flies each one on the same
  // episodes, and its lost episodes count with the protocol's (p_x stays the
  // protocol's). So the best check keeps the airframe where the protocol alone
  // would not have shown it.
  std::vector<std::string> quality_conditions;
  // > 0: a check whose mean aim error at the shot (the protocol's episodes)
  // is above this many degrees is off aim, and ranks after every check on
  // aim with as few lost episodes (best_quality_policy.hpp). 0: aim does not
  // rank checks. Needs aim.direction in the quality protocol to mean anything.
  double quality_max_aim_error_deg = 0;
  // > 0: the same for the worst of the protocol's episodes: a check with one
  // episode above this many degrees is off aim. 0: no such limit.
  double quality_max_worst_aim_error_deg = 0;
  // What ranks checks with as few lost and the same aim: "p_x" (the default),
  // "p_norm" (mean ‖p‖, which a policy cannot lower by trading height) or
  // "target_ratio" (the largest measured / target over quality_targets).
  QualityMetric quality_metric = QualityMetric::p_x;
  // [train.quality_targets]: the acceptance bar "target_ratio" ranks on
  // (best_quality_policy.hpp); each check's ratio is logged whenever one is set.
  QualityTargets quality_targets;
  // > 0: the checks fly, and so policy.pt is, not the actor of that epoch but
  // an exponential moving average of its weights over about this many epochs
  // (w̄ ← w̄ + (w − w̄) / N after every epoch's update, from the first actor):
  // one epoch's weights carry its minibatches' noise, and checks ten epochs
  // apart differ by 20-40 % in their error. PPO trains the actor itself
  // either way, so the training is the same. 0: the checks fly the actor.
  double quality_actor_average_epochs = 0;
  double stop_at_p_x_m = 0;
  // A population (population.hpp): this many members of the training, each
  // from random weights with its own seed (member 1: the command's seed),
  // run as child trainings, population_parallel at a time (0: one per core,
  // the cores divided by scenario.threads); policy.pt is the member whose
  // best check ranks first. 1: one training, no population. Needs the
  // quality checks (train.quality_scenario), which rank the members.
  uint32_t population = 1;
  uint32_t population_parallel = 0;
  // > 0 (with population > 1): once every member is done, each member's
  // policy.pt (its best check's policy) flies again, as a check flies, on
  // this many episodes of the quality scenario and of each quality
  // condition, with population_selection_seed in quality_seed's place, and
  // the members rank on those flights in the checks' order. A member's best
  // check is the best of a couple of hundred checks on the same 32 episodes,
  // so it flatters the member, and two members close on it are often in the
  // other order on other episodes. 0: the members rank on their best checks.
  uint32_t population_selection_episodes = 0;
  uint64_t population_selection_seed = 0;  // > 0 and not quality_seed, when the above is

  // Fine-tuning. initial_policy: an mlp policy file (relative to the scenario
  // file; "" = none) whose actor weights and observation statistics the
  // training starts from, instead of from random weights; its network must be
  // this [train]'s (hidden_sizes, activation) and its observation this
  // scenario's. The critic starts fresh, so critic_warmup_epochs first train
  // the critic alone (the actor, its log std and the learning rate stay
  // put): advantages from an untrained critic would otherwise push a good
  // actor around with noise. Set initial_log_std near the policy's final one
  // (train_log.csv: entropy = 3 (log_std + 1.419)) to keep its exploration.
  std::string initial_policy;       // as written in the file
  std::string initial_policy_path;  // resolved against the scenario's folder
  uint32_t critic_warmup_epochs = 0;
  // true: an initial policy with another action scaling than this
  // scenario's [action] (max_collective_thrust_n, max_body_rate_rad_s) is
  // accepted, its actor's output layer scaled by old / new per action, so it
  // commands the same thrust and body rates as before wherever its actions
  // stayed inside the old ±1; beyond, the wider range is now reachable. A
  // fine-tuning can so widen the rates a policy may command
  // (docs/results/robustness.md). The policy rate must still match.
  bool rescale_initial_policy_actions = false;
  // true: every policy file the training writes (policy.pt, policy_best.pt,
  // the quality check's) is trimmed at hover: the actor's output bias is
  // shifted so its mean action at the exact hover state is the hover action
  // (hover_trim.hpp). Checkpoints keep the untrimmed actor.
  bool trim_hover = false;
  // false: the observation statistics stay as they start (the initial
  // policy's, or the first observations'). A fine-tuned actor then keeps
  // reading its inputs on the scale it learned them, while a new scenario's
  // observations (wind, noise) would otherwise shift that scale under it.
  bool update_observation_statistics = true;
  // true: after every update of the observation statistics, the first layer
  // of the actor and of the critic is rescaled (W' = W diag(s / s'),
  // b' = b + W diag(s) (μ' − μ), s = 1/σ) so that both compute exactly what
  // they computed before for every observation inside the old clip range.
  // A fine-tuning from a policy trained on narrower episodes then keeps its
  // behaviour while the statistics widen, instead of seeing its inputs
  // rescaled under it (docs/results/robustness.md).
  bool compensate_statistics_updates = false;
  // true: the critic also reads privileged facts of each episode the actor
  // never observes (privileged_facts.hpp: the true time to the shot, whether
  // one comes, its impulse, the real airframe, the latency, the disturbance
  // force). An asymmetric actor-critic: the advantages lose the variance of
  // the false alarm / shot draw. The actor and the policy file do not change.
  bool privileged_critic = false;

  // A teacher (distillation alongside PPO). teacher_policy: an mlp policy
  // file (relative to the scenario file; "" = none) with this scenario's
  // observation, trigger and action scaling, and no history. The teacher
  // reads each sample's true state (the observation without sensor noise:
  // privileged, as in teacher-student training); on every sample where its
  // normalised inputs all lie inside its clip range (the states it was
  // trained on), the actor's loss gains
  //   teacher_weight · ‖μ(o) − clamp(μ_teacher(o), ±1)‖²,
  // averaged over the minibatch (samples outside that range add 0). The
  // weight falls linearly from teacher_weight at the first actor update to
  // 0 at train.epochs when teacher_fade is true, so PPO has the last word.
  // Use: a policy that is good near hover but blind beyond its statistics
  // teaches a policy that also survives large excursions.
  // teacher_range "teacher_during_warning" narrows that to the samples whose
  // trigger reads non-zero (o_t ≠ 0: the warning window of a pulse trigger),
  // leaving the rest of the episode to PPO alone.
  // teacher_range "outside_initial_policy" applies the teacher instead on
  // the samples where the initial policy's inputs leave its clip range:
  // there a policy trained on narrow episodes is blind, and the teacher
  // shows it what to do (needs initial_policy).
  std::string teacher_policy;       // as written in the file
  std::string teacher_policy_path;  // resolved against the scenario's folder
  double teacher_weight = 1.0;
  bool teacher_fade = false;
  enum class TeacherRange { teacher, teacher_during_warning, outside_initial_policy };
  TeacherRange teacher_range = TeacherRange::teacher;

  // fallback_teacher_policy: a second teacher (same requirements) for every
  // sample teacher_range leaves out; with it the term covers every sample.
  std::string fallback_teacher_policy;       // as written in the file ("" = none)
  std::string fallback_teacher_policy_path;  // resolved against the scenario's folder

  // initial_observation_statistics: a policy file whose observation
  // statistics replace the initial policy's at the start, with the actor's
  // first layer compensated (as compensate_statistics_updates does), so the
  // actor acts as before inside the initial policy's clip range and reads
  // the wider range unclipped (needs initial_policy; "" = none).
  std::string initial_observation_statistics;       // as written in the file
  std::string initial_observation_statistics_path;  // resolved against the scenario's folder

  // A curriculum inside the run: [[train.curriculum]] stages (from_epoch,
  // set = scenario overrides), cumulative, each rebuilding the environments
  // after its epoch (curriculum.hpp). None by default.
  std::vector<CurriculumStage> curriculum;

  uint64_t seed = 1;       // [scenario] seed (recoil train --seed overrides it)
  toml::table resolved;    // every [train] value, defaults included
};

// Reads scenario.document["train"]; throws ScenarioError listing every problem.
TrainConfig read_train_config(const Scenario& scenario);

// Every scenario and [train] key at its default (the resolved document of a
// scenario that sets nothing), for the checkpoint's identity check: a key
// added since a checkpoint was written is no difference at its default.
toml::table default_training_document();

}  // namespace recoil::learning
