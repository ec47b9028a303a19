// One scenario's bound: the controllers flown, the starts optimised episode by
// episode, the chosen actions flown again in a fresh simulator and checked
// against every controller.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "episode_problem.hpp"
#include "recoil/bound/bound.hpp"
#include "recoil/core/number_text.hpp"

namespace recoil::bound {

namespace {

double objective_of(const EpisodeMetrics& m, bool p_x) { return p_x ? m.p_x : m.p_norm; }

// With an aim limit, whether a flight's aim error at the shot is beyond it
// (by more than 0.01°: the bound meets its penalty to about that).
bool misses_aim(const EpisodeMetrics& m, double limit_deg) {
  return limit_deg >= 0 && !std::isnan(m.aim_error_deg) && m.aim_error_deg > limit_deg + 0.01;
}

// The controller's actions rescaled to the bound's action scaling: the same commands.
std::vector<Action> guess_from(const EpisodeTrace& trace, const Scenario& bound) {
  const double thrust = trace.max_collective_thrust_n / bound.action.max_collective_thrust_n;
  const double rate = trace.max_body_rate_rad_s / bound.action.max_body_rate_rad_s;
  std::vector<Action> out;
  out.reserve(trace.action.size());
  for (const auto& a : trace.action)
    out.push_back({static_cast<float>(std::clamp(a[0] * thrust, -1.0, 1.0)),
                   static_cast<float>(std::clamp(a[1] * rate, -1.0, 1.0)),
                   static_cast<float>(std::clamp(a[2] * rate, -1.0, 1.0))});
  return out;
}

std::string number(double v) { return number_text(v, NumberFormat::fixed(4)); }

}  // namespace

PolicyEvaluation fly_actions(const Scenario& scenario, const std::vector<std::vector<Action>>& actions,
                             PluginRegistry& registry, const std::string& name) {
  const uint32_t episodes = scenario.num_envs;
  if (actions.size() != episodes) throw std::invalid_argument("fly_actions: one action sequence per environment");
  VecEnv env(scenario, registry, false);
  PolicyEvaluation result;
  result.name = name;
  result.traces.resize(episodes);
  env.reset_all();
  const EnvBuffers& b = env.buffers();
  start_episode_traces(scenario, b, result.traces);
  std::vector<uint8_t> done(episodes, 0);
  uint32_t remaining = episodes;
  for (uint32_t k = 0; remaining > 0; ++k) {  // as evaluate_policy records a policy's flight
    for (uint32_t e = 0; e < episodes; ++e) {
      const Action a = k < actions[e].size() ? actions[e][k] : Action{0, 0, 0};
      std::copy(a.begin(), a.end(), env.buffers().action.begin() + 3 * e);
      if (done[e]) continue;
      EpisodeTrace& t = result.traces[e];
      record_trace_state(b, e, t);
      t.action.push_back({a[0] * 1.0, a[1] * 1.0, a[2] * 1.0});
    }
    env.step();
    record_trace_step_end(env, scenario.timing.policy_dt_s, done, remaining, result.traces);
  }
  for (const EpisodeTrace& t : result.traces) result.episodes.push_back(episode_metrics(t));
  result.rotor_count = env.rotor_count();
  result.airframe = scenario.airframe;
  return result;
}

ConditionBound bound_condition(const pipeline::ScenarioSource& source, const std::vector<pipeline::PolicyChoice>& policies,
                               uint32_t episodes, const BoundOptions& options, PluginRegistry& registry,
                               const std::string& condition) {
  const auto began = std::chrono::steady_clock::now();
  const std::string label = condition.empty() ? std::string("protocol") : condition;
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(label + ": " + line);
  };
  ConditionBound out;
  out.condition = condition;
  double max_rate = 0, max_thrust = 0;
  for (const auto& policy : policies) {
    const Scenario flown = source.for_policy(policy, episodes);
    max_rate = std::max(max_rate, flown.action.max_body_rate_rad_s);
    max_thrust = std::max(max_thrust, flown.action.max_collective_thrust_n);
    out.controllers.push_back(evaluate_policy(flown, policy.name, {}, &registry));
  }
  say("flew " + std::to_string(policies.size()) + " controllers on " + std::to_string(episodes) + " episodes");
  // The bound may command whatever any controller may: the widest action scaling among them.
  pipeline::PolicyChoice unused;
  unused.name = "bound";
  unused.source = pipeline::PolicySource::plugin;
  unused.path = "position_hold";
  unused.given = "plugin:position_hold";
  unused.settings.push_back(pipeline::parse_setting("action.max_body_rate_rad_s=" + std::to_string(max_rate), "bound"));
  unused.settings.push_back(pipeline::parse_setting("action.max_collective_thrust_n=" + std::to_string(max_thrust), "bound"));
  Scenario scenario = source.for_policy(unused, episodes);
  VecEnv start_env(scenario, registry, false);
  start_env.reset_all();
  const std::vector<uint8_t> start_snapshot = start_env.snapshot();

  const std::string oracle_name = options.aim_limit_deg >= 0 ? "lq_oracle_aim" : "lq_oracle";
  const PolicyEvaluation* oracle = nullptr;
  for (const auto& run : out.controllers)
    if (run.name == oracle_name) oracle = &run;
  EpisodeProblemSetup setup;
  setup.objective = options.p_x ? Objective::p_x : Objective::p_norm;
  setup.aim_limit_deg = options.aim_limit_deg;
  LmOptions lm;
  lm.max_iterations = options.max_iterations;
  const uint32_t steps = scenario.timing.episode_steps;
  std::vector<std::vector<Action>> chosen(episodes);
  for (uint32_t e = 0; e < episodes; ++e) {
    // The episode's best controller: kept airframes first, then the objective.
    const PolicyEvaluation* best = nullptr;
    auto better = [&](const PolicyEvaluation& a, const PolicyEvaluation& b) {
      const EpisodeMetrics &ma = a.episodes[e], &mb = b.episodes[e];
      if (ma.crashed != mb.crashed) return !ma.crashed;
      const bool aim_a = misses_aim(ma, options.aim_limit_deg), aim_b = misses_aim(mb, options.aim_limit_deg);
      if (aim_a != aim_b) return !aim_a;
      return objective_of(ma, options.p_x) < objective_of(mb, options.p_x);
    };
    for (const auto& run : out.controllers)
      if (&run != oracle && (!best || better(run, *best))) best = &run;
    std::vector<std::pair<std::string, std::vector<Action>>> starts;
    if (oracle) starts.push_back({oracle->name, guess_from(oracle->traces[e], scenario)});
    if (best && options.starts >= 2) starts.push_back({"best: " + best->name, guess_from(best->traces[e], scenario)});
    const ActionWindow window = episode_window(start_env.buffers().fire_time_s[e], start_env.buffers().shot_time_s[e],
                                               scenario.shot.lead_time_s, scenario.timing.policy_dt_s, steps);
    if (options.starts >= 3 && !starts.empty()) {
      std::vector<Action> hover = starts.front().second;
      hover.resize(steps, Action{0, 0, 0});
      std::fill(hover.begin() + window.first_step, hover.end(), Action{0, 0, 0});
      starts.push_back({"hover", hover});
    }
    if (starts.empty()) throw std::invalid_argument("recoil bound: no controller to start from");
    EpisodeBound result;
    double best_cost = INFINITY;
    for (auto& [name, guess] : starts) {
      EpisodeProblem problem(scenario, registry, start_snapshot, episodes, e, guess, window, setup);
      const LmResult r = levenberg_marquardt(problem, Eigen::VectorXd::Zero(problem.parameter_count()),
                                             problem.signed_steps(options.step), lm);
      const auto flights = problem.evaluate({Eigen::VectorXd::Zero(problem.parameter_count()), r.parameters});
      const double rmse0 = problem.objective_m(flights[0]);
      double rmse = problem.objective_m(flights[1]);
      // For p_x the cost also weighs y and z: a result worse on p_x alone than its start is not taken.
      Eigen::VectorXd parameters = r.parameters;
      if (rmse > rmse0) rmse = rmse0, parameters.setZero();
      result.starts.push_back({name, rmse0, rmse, r.iterations});
      if (rmse < best_cost) {
        best_cost = rmse;
        result.chosen = result.starts.size() - 1;
        chosen[e] = problem.actions(parameters);
      }
      say("episode " + std::to_string(e + 1) + "/" + std::to_string(episodes) + ", start " + name + ": " +
          number(rmse0) + " -> " + number(rmse) + " m (" + std::to_string(r.iterations) + " iterations)");
    }
    out.episodes.push_back(result);
  }
  out.bound = fly_actions(scenario, chosen, registry, "bound");
  for (uint32_t e = 0; e < episodes; ++e) {
    const EpisodeMetrics& b = out.bound.episodes[e];
    out.episodes[e].validated_m = objective_of(b, options.p_x);
    for (const auto& run : out.controllers) {
      const EpisodeMetrics& c = run.episodes[e];
      const std::string where = label + ", episode " + std::to_string(e) + ": " + run.name;
      if (b.crashed && !c.crashed) out.beaten.push_back(where + " keeps the airframe the bound loses");
      else if (misses_aim(c, options.aim_limit_deg)) continue;  // not held to the same limit
      else if (!c.crashed && objective_of(c, options.p_x) < objective_of(b, options.p_x) - 1e-9)
        out.beaten.push_back(where + "'s " + (options.p_x ? "p_x " : "|p| ") + number(objective_of(c, options.p_x)) +
                             " m is below the bound's " + number(objective_of(b, options.p_x)) + " m");
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return out;
}

}  // namespace recoil::bound
