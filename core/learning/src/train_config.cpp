#include "recoil/learning/train_config.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/table_reader.hpp"
#include "recoil/learning/curriculum.hpp"

namespace recoil::learning {

namespace {

// hidden_sizes = [256, 256, 256]: TableReader has no integer-list reader, so
// the key is taken whole and checked here with the same message style.
std::vector<int64_t> read_hidden_sizes(TableReader& reader, const toml::table* train, std::vector<int64_t> fallback,
                                       Diagnostics& diagnostics) {
  const toml::node* node = train ? train->get("hidden_sizes") : nullptr;
  reader.accept("hidden_sizes");
  if (!node) return fallback;
  const toml::array* array = node->as_array();
  bool ok = array && !array->empty() && array->size() <= 16;
  std::vector<int64_t> sizes;
  for (size_t i = 0; ok && i < array->size(); ++i) {
    const auto* item = (*array)[i].as_integer();
    ok = item && item->get() >= 1 && item->get() <= 65536;
    if (ok) sizes.push_back(item->get());
  }
  if (!ok) {
    diagnostics.error(reader.location("hidden_sizes") +
                      ": expected an array of 1 to 16 layer widths, integers in [1, 65536]");
    return fallback;
  }
  return sizes;
}

// train.quality_targets.condition_p_norm_m = [0.6, 0.4, 0.1]: numbers ≥ 0, one
// per train.quality_conditions (TableReader has no number-list reader).
std::vector<double> read_condition_targets(TableReader& reader, Diagnostics& diagnostics) {
  const toml::node* node = reader.take("condition_p_norm_m");
  if (!node) return {};
  reader.accept("condition_p_norm_m");
  const toml::array* array = node->as_array();
  bool ok = array != nullptr;
  std::vector<double> targets;
  for (size_t i = 0; ok && i < array->size(); ++i) {
    const std::optional<double> value = (*array)[i].value<double>();
    ok = value && std::isfinite(*value) && *value >= 0;
    if (ok) targets.push_back(*value);
  }
  if (!ok) {
    diagnostics.error(reader.location("condition_p_norm_m") + ": expected an array of metres, numbers >= 0");
    return {};
  }
  return targets;
}

}  // namespace

TrainConfig read_train_config(const Scenario& scenario) {
  Diagnostics diagnostics;
  TrainConfig c;
  c.num_envs = scenario.num_envs;
  c.seed = scenario.seed;
  c.threads = scenario.threads;

  const toml::node* train_node = scenario.document.get("train");
  const toml::table* train = train_node ? train_node->as_table() : nullptr;
  if (train_node && !train) diagnostics.error(scenario.file + ": train: expected a table");
  TableReader r(train, "train", scenario.file, diagnostics, c.resolved);

  c.epochs = static_cast<uint32_t>(r.integer("epochs", c.epochs, Range::between(1, 1e7)));
  c.horizon_steps = static_cast<uint32_t>(r.integer("horizon_steps", c.horizon_steps, Range::between(1, 1e5)));
  c.minibatch_size = static_cast<uint32_t>(r.integer("minibatch_size", c.minibatch_size, Range::between(1, 1e8)));
  c.mini_epochs = static_cast<uint32_t>(r.integer("mini_epochs", c.mini_epochs, Range::between(1, 1000)));

  c.gamma = r.number("gamma", c.gamma, Range::between(0, 1));
  c.gae_lambda = r.number("gae_lambda", c.gae_lambda, Range::between(0, 1));
  c.normalize_advantage = r.boolean("normalize_advantage", c.normalize_advantage);

  c.clip_ratio = r.number("clip_ratio", c.clip_ratio, {0.0, 10.0, true});
  c.clip_value_loss = r.boolean("clip_value_loss", c.clip_value_loss);
  c.entropy_coefficient = r.number("entropy_coefficient", c.entropy_coefficient, Range::non_negative());
  c.critic_coefficient = r.number("critic_coefficient", c.critic_coefficient, Range::non_negative());
  c.bounds_loss_coefficient = r.number("bounds_loss_coefficient", c.bounds_loss_coefficient, Range::non_negative());
  c.action_soft_bound = r.number("action_soft_bound", c.action_soft_bound, Range::positive());
  c.max_grad_norm = r.number("max_grad_norm", c.max_grad_norm, Range::positive());

  c.learning_rate = r.number("learning_rate", c.learning_rate, {0.0, 1.0, true});
  const std::string schedule = r.text("learning_rate_schedule", "adaptive", {"adaptive", "constant"});
  c.schedule = schedule == "constant" ? LearningRateSchedule::constant : LearningRateSchedule::adaptive;
  c.kl_threshold = r.number("kl_threshold", c.kl_threshold, Range::positive());
  c.min_learning_rate = r.number("min_learning_rate", c.min_learning_rate, {0.0, 1.0, true});
  c.max_learning_rate = r.number("max_learning_rate", c.max_learning_rate, {0.0, 1.0, true});
  if (c.min_learning_rate > c.max_learning_rate)
    diagnostics.error(r.location("max_learning_rate") + ": must be >= min_learning_rate");
  c.learning_rate_anneal_from_epoch = static_cast<uint32_t>(
      r.integer("learning_rate_anneal_from_epoch", c.learning_rate_anneal_from_epoch, Range::between(0, 1e7)));
  if (c.learning_rate_anneal_from_epoch >= c.epochs && c.learning_rate_anneal_from_epoch > 0)
    diagnostics.error(r.location("learning_rate_anneal_from_epoch") + ": must be below train.epochs (" +
                      std::to_string(c.epochs) + "), or 0 for no annealing");
  c.learning_rate_anneal_final_scale =
      r.number("learning_rate_anneal_final_scale", c.learning_rate_anneal_final_scale, {0.0, 1.0, false});
  if (c.schedule == LearningRateSchedule::adaptive &&
      (c.learning_rate < c.min_learning_rate || c.learning_rate > c.max_learning_rate))
    diagnostics.error(r.location("learning_rate") + ": must lie in [min_learning_rate, max_learning_rate]");

  c.normalize_observation = r.boolean("normalize_observation", c.normalize_observation);
  c.normalize_value = r.boolean("normalize_value", c.normalize_value);
  c.observation_clip = r.number("observation_clip", c.observation_clip, Range::positive());

  c.hidden_sizes = read_hidden_sizes(r, train, c.hidden_sizes, diagnostics);
  {
    toml::array sizes;
    for (int64_t width : c.hidden_sizes) sizes.push_back(width);
    c.resolved.insert_or_assign("hidden_sizes", std::move(sizes));
  }
  {
    const std::string activation = r.text("activation", "elu", {"elu", "relu", "tanh"});
    try {
      c.activation = parse_activation(activation);
    } catch (const std::invalid_argument&) {
      // already reported by the allowed-values check
    }
  }
  c.initial_log_std = r.number("initial_log_std", c.initial_log_std, Range::between(-5, 2));

  c.checkpoint_every = static_cast<uint32_t>(r.integer("checkpoint_every", c.checkpoint_every, Range::between(1, 1e7)));
  c.reseed_every = static_cast<uint32_t>(r.integer("reseed_every", c.reseed_every, Range::between(1, 1e7)));
  c.stagger_episode_starts = r.boolean("stagger_episode_starts", c.stagger_episode_starts);
  c.threads = static_cast<uint32_t>(r.integer("threads", c.threads, Range::between(0, 256)));
  c.eval_every = static_cast<uint32_t>(r.integer("eval_every", c.eval_every, Range::between(0, 1e7)));
  c.eval_episodes = static_cast<uint32_t>(r.integer("eval_episodes", c.eval_episodes, Range::between(1, 4096)));
  c.quality_scenario = r.text("quality_scenario", "");
  if (!c.quality_scenario.empty()) {
    c.quality_scenario_path = resolve_near(scenario.base_dir, c.quality_scenario);
    if (!std::filesystem::is_regular_file(c.quality_scenario_path))
      diagnostics.error(r.location("quality_scenario") + ": no such file: " + c.quality_scenario_path);
  }
  c.quality_every = static_cast<uint32_t>(r.integer("quality_every", c.quality_every, Range::between(1, 1e7)));
  c.quality_episodes =
      static_cast<uint32_t>(r.integer("quality_episodes", c.quality_episodes, Range::between(1, 4096)));
  c.quality_seed = static_cast<uint64_t>(r.integer("quality_seed", 0, Range::between(0, 9.0e15)));
  c.quality_conditions = r.text_list("quality_conditions");
  if (!c.quality_conditions.empty() && c.quality_scenario.empty())
    diagnostics.error(r.location("quality_conditions") + ": needs train.quality_scenario, the protocol they vary");
  c.quality_max_aim_error_deg =
      r.number("quality_max_aim_error_deg", c.quality_max_aim_error_deg, Range::between(0, 180));
  if (c.quality_max_aim_error_deg > 0 && c.quality_scenario.empty())
    diagnostics.error(r.location("quality_max_aim_error_deg") + ": needs train.quality_scenario, the protocol it checks");
  c.quality_max_worst_aim_error_deg =
      r.number("quality_max_worst_aim_error_deg", c.quality_max_worst_aim_error_deg, Range::between(0, 180));
  if (c.quality_max_worst_aim_error_deg > 0 && c.quality_scenario.empty())
    diagnostics.error(r.location("quality_max_worst_aim_error_deg") +
                      ": needs train.quality_scenario, the protocol it checks");
  c.quality_actor_average_epochs =
      r.number("quality_actor_average_epochs", c.quality_actor_average_epochs, Range::between(0, 10000));
  if (c.quality_actor_average_epochs > 0 && c.quality_actor_average_epochs < 1)
    diagnostics.error(r.location("quality_actor_average_epochs") +
                      ": 0 (off) or at least 1 epoch (1: the average is the actor itself)");
  if (c.quality_actor_average_epochs > 0 && c.quality_scenario.empty())
    diagnostics.error(r.location("quality_actor_average_epochs") +
                      ": needs train.quality_scenario, whose checks fly the average");
  const std::string metric = r.text("quality_metric", "p_x", {"p_x", "p_norm", "target_ratio"});
  c.quality_metric = metric == "p_norm"         ? QualityMetric::p_norm
                     : metric == "target_ratio" ? QualityMetric::target_ratio
                                                : QualityMetric::p_x;
  {
    TableReader t = r.child("quality_targets");
    QualityTargets& q = c.quality_targets;
    q.p_x_m = t.number("p_x_m", q.p_x_m, Range::between(0, 100));
    q.p_norm_m = t.number("p_norm_m", q.p_norm_m, Range::between(0, 100));
    q.aim_error_deg = t.number("aim_error_deg", q.aim_error_deg, Range::between(0, 180));
    q.worst_aim_error_deg = t.number("worst_aim_error_deg", q.worst_aim_error_deg, Range::between(0, 180));
    q.condition_p_norm_m = read_condition_targets(t, diagnostics);
    if (!q.condition_p_norm_m.empty() && q.condition_p_norm_m.size() != c.quality_conditions.size())
      diagnostics.error(t.location("condition_p_norm_m") + ": " + std::to_string(q.condition_p_norm_m.size()) +
                        " targets for " + std::to_string(c.quality_conditions.size()) +
                        " train.quality_conditions: one each, in their order (0: none)");
    t.finish();
    if (q.any() && c.quality_scenario.empty())
      diagnostics.error(r.location("quality_targets") + ": needs train.quality_scenario, the protocol it checks");
    if (c.quality_metric == QualityMetric::target_ratio && !q.any())
      diagnostics.error(r.location("quality_metric") +
                        ": \"target_ratio\" needs at least one target in [train.quality_targets]");
  }
  c.stop_at_p_x_m = r.number("stop_at_p_x_m", c.stop_at_p_x_m, Range::between(0, 100));
  c.population = static_cast<uint32_t>(r.integer("population", c.population, Range::between(1, 1000)));
  c.population_parallel =
      static_cast<uint32_t>(r.integer("population_parallel", c.population_parallel, Range::between(0, 256)));
  if (c.population > 1 && c.quality_scenario.empty())
    diagnostics.error(r.location("population") + ": needs train.quality_scenario, whose checks rank the members");
  c.population_selection_episodes = static_cast<uint32_t>(
      r.integer("population_selection_episodes", c.population_selection_episodes, Range::between(0, 100000)));
  c.population_selection_seed = static_cast<uint64_t>(
      r.integer("population_selection_seed", 0, Range::between(0, 9.0e15)));
  if (c.population_selection_episodes > 0 && c.quality_scenario.empty())
    diagnostics.error(r.location("population_selection_episodes") +
                      ": needs train.quality_scenario, the protocol the members fly again");
  if (c.population_selection_episodes > 0 && c.population_selection_seed == 0)
    diagnostics.error(r.location("population_selection_episodes") +
                      ": needs train.population_selection_seed (> 0), a seed no check and no evaluation uses");
  if (c.population_selection_episodes > 0 && c.population_selection_seed != 0 &&
      c.population_selection_seed == c.quality_seed)
    diagnostics.error(r.location("population_selection_seed") +
                      ": is train.quality_seed: the members would fly again the episodes their checks were chosen on");
  c.initial_policy = r.text("initial_policy", "");
  if (!c.initial_policy.empty()) {
    c.initial_policy_path = resolve_near(scenario.base_dir, c.initial_policy);
    if (!std::filesystem::is_regular_file(c.initial_policy_path))
      diagnostics.error(r.location("initial_policy") + ": no such file: " + c.initial_policy_path);
  }
  c.teacher_policy = r.text("teacher_policy", "");
  if (!c.teacher_policy.empty()) {
    c.teacher_policy_path = resolve_near(scenario.base_dir, c.teacher_policy);
    if (!std::filesystem::is_regular_file(c.teacher_policy_path))
      diagnostics.error(r.location("teacher_policy") + ": no such file: " + c.teacher_policy_path);
  }
  c.fallback_teacher_policy = r.text("fallback_teacher_policy", "");
  if (!c.fallback_teacher_policy.empty()) {
    c.fallback_teacher_policy_path = resolve_near(scenario.base_dir, c.fallback_teacher_policy);
    if (!std::filesystem::is_regular_file(c.fallback_teacher_policy_path))
      diagnostics.error(r.location("fallback_teacher_policy") + ": no such file: " + c.fallback_teacher_policy_path);
    else if (c.teacher_policy.empty())
      diagnostics.error(r.location("fallback_teacher_policy") + ": needs train.teacher_policy");
  }
  c.teacher_weight = r.number("teacher_weight", c.teacher_weight, Range::between(0, 1e6));
  c.teacher_fade = r.boolean("teacher_fade", c.teacher_fade);
  {
    const std::string range = r.text("teacher_range", "teacher");
    if (range == "teacher")
      c.teacher_range = TrainConfig::TeacherRange::teacher;
    else if (range == "teacher_during_warning")
      c.teacher_range = TrainConfig::TeacherRange::teacher_during_warning;
    else if (range == "outside_initial_policy")
      c.teacher_range = TrainConfig::TeacherRange::outside_initial_policy;
    else
      diagnostics.error(r.location("teacher_range") + ": \"" + range +
                        "\" is not a teacher range: \"teacher\", \"teacher_during_warning\" or \"outside_initial_policy\"");
    if (c.teacher_range == TrainConfig::TeacherRange::outside_initial_policy && c.initial_policy.empty())
      diagnostics.error(r.location("teacher_range") + ": \"outside_initial_policy\" needs train.initial_policy");
  }
  c.initial_observation_statistics = r.text("initial_observation_statistics", "");
  if (!c.initial_observation_statistics.empty()) {
    c.initial_observation_statistics_path = resolve_near(scenario.base_dir, c.initial_observation_statistics);
    if (!std::filesystem::is_regular_file(c.initial_observation_statistics_path))
      diagnostics.error(r.location("initial_observation_statistics") + ": no such file: " +
                        c.initial_observation_statistics_path);
    else if (c.initial_policy.empty())
      diagnostics.error(r.location("initial_observation_statistics") + ": needs train.initial_policy");
  }
  c.update_observation_statistics = r.boolean("update_observation_statistics", c.update_observation_statistics);
  c.compensate_statistics_updates = r.boolean("compensate_statistics_updates", c.compensate_statistics_updates);
  c.privileged_critic = r.boolean("privileged_critic", c.privileged_critic);
  c.rescale_initial_policy_actions = r.boolean("rescale_initial_policy_actions", c.rescale_initial_policy_actions);
  c.trim_hover = r.boolean("trim_hover", c.trim_hover);
  if (c.rescale_initial_policy_actions && c.initial_policy.empty())
    diagnostics.error(r.location("rescale_initial_policy_actions") + ": needs train.initial_policy");
  c.critic_warmup_epochs =
      static_cast<uint32_t>(r.integer("critic_warmup_epochs", c.critic_warmup_epochs, Range::between(0, 1e7)));
  c.curriculum = read_curriculum(r, c.epochs, diagnostics);
  r.finish();

  if (diagnostics.empty() && c.critic_warmup_epochs >= c.epochs)
    diagnostics.error(r.location("critic_warmup_epochs") + ": must be below train.epochs = " + std::to_string(c.epochs) +
                      ", else the actor never trains");

  if (diagnostics.empty() && c.stop_at_p_x_m > 0 && c.quality_scenario.empty())
    diagnostics.error(r.location("stop_at_p_x_m") +
                      ": needs train.quality_scenario, the episodes the stop is judged on");

  const uint64_t batch = static_cast<uint64_t>(c.num_envs) * c.horizon_steps;
  if (diagnostics.empty() && (c.minibatch_size > batch || batch % c.minibatch_size != 0))
    diagnostics.error(r.location("minibatch_size") + ": must divide the batch scenario.envs * train.horizon_steps = " +
                      std::to_string(batch) + ", got " + std::to_string(c.minibatch_size));
  diagnostics.throw_if_any();
  return c;
}

toml::table default_training_document() {
  const Scenario defaults = parse_scenario("[scenario]\nenvs = 1024\n", "defaults.toml");
  toml::table table = defaults.resolved;
  table.insert_or_assign("train", read_train_config(defaults).resolved);
  return table;
}

}  // namespace recoil::learning
