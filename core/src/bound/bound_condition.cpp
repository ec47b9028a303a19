// One scenario's bound: the controllers flown, the starts optimised episode by
// episode, the chosen actions flown again in a fresh simulator and checked
// against every controller.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "episode_problem.hpp"
#include "recoil/bound/bound.hpp"
#include "warned_problem.hpp"
#include "recoil/core/number_text.hpp"

namespace recoil::bound {

namespace {

double objective_of(const EpisodeMetrics& m, bool p_x) { return p_x ? m.p_x : m.p_norm; }

// With an aim limit, whether a flight's aim error at the shot is beyond it
// (by more than 0.01°: the bound meets its penalty to about that).
bool misses_aim(const EpisodeMetrics& m, double limit_deg) {
  return limit_deg >= 0 && !std::isnan(m.aim_error_deg) && m.aim_error_deg > limit_deg + 0.01;
}

size_t aim_misses(const PolicyEvaluation& flights, double limit_deg) {
  size_t count = 0;
  for (const auto& m : flights.episodes) count += misses_aim(m, limit_deg) ? 1 : 0;
  return count;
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

// The hover start: `flight`'s actions before the window's first step, zero
// actions (hover thrust, no rates) from there to the episode's end.
std::vector<Action> hover_from(std::vector<Action> flight, uint32_t first_step, uint32_t steps) {
  flight.resize(steps, Action{0, 0, 0});
  std::fill(flight.begin() + first_step, flight.end(), Action{0, 0, 0});
  return flight;
}

// The warned bound's landings: the shot `offset` s after the expected shot,
// the middles of `count` equal parts of the jitter's ±jitter_s.
std::vector<double> landing_offsets(double jitter_s, uint32_t count) {
  if (jitter_s <= 0) return {0.0};
  std::vector<double> out;
  for (uint32_t k = 0; k < count; ++k) out.push_back(-jitter_s + (k + 0.5) * 2 * jitter_s / count);
  return out;
}

// The scenario with every shot landing `offset_s` after its expected time:
// no jitter, the lead error fixed at the offset. The draws are the same in
// number, so every other draw of every episode stays as it was.
pipeline::ScenarioSource landing_source(const pipeline::ScenarioSource& source, double offset_s) {
  std::vector<ScenarioPatch> patches = source.given_patches();
  patches.push_back(scenario_patch("shot.jitter_s", toml::value<double>(0.0), "recoil bound --warned"));
  patches.push_back(scenario_patch("shot.lead_error_s", toml::array{offset_s, offset_s}, "recoil bound --warned"));
  return source.with_patches(source.overrides(), std::move(patches));
}

// The step in which a shot at `shot_time_s` lands (+inf: none).
double landing_step(double shot_time_s, double dt_s) {
  return std::isfinite(shot_time_s) ? std::floor(shot_time_s / dt_s + 1e-9) : INFINITY;
}

// Guesses that agree up to each landing's step. At every step the landings
// not yet landed fly the same action: that of one of them, in its own
// flight, at `share` of the way from the earliest (0) to the latest (1) of
// them by landing time; a landed one flies its own flight. A controller that
// reads only the warning flies the same in every landing until the shot
// lands anyway; the rule makes any start (lq_oracle's, told the shot) one
// that a warned controller could fly, its moves timed for the earliest, the
// middle or the latest of the landings still to come.
std::vector<std::vector<Action>> non_anticipative(const std::vector<std::vector<Action>>& flights,
                                                  const std::vector<double>& landing_steps, double share) {
  std::vector<size_t> order(flights.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return landing_steps[a] < landing_steps[b]; });
  std::vector<std::vector<Action>> out = flights;
  size_t length = 0;
  for (const auto& f : flights) length = std::max(length, f.size());
  for (size_t i = 0; i < length; ++i) {
    std::vector<size_t> waiting;  // landing at or after step i, earliest first
    for (size_t k : order)
      if (double(i) <= landing_steps[k]) waiting.push_back(k);
    if (waiting.empty()) continue;
    const auto chosen = static_cast<size_t>(std::lround(share * double(waiting.size() - 1)));
    const std::vector<Action>& leader = flights[waiting[chosen]];
    for (size_t k : waiting)
      if (i < out[k].size()) out[k][i] = i < leader.size() ? leader[i] : Action{0, 0, 0};
  }
  return out;
}

// The episode's best controller but `excluded`: kept airframes first, then
// the aim limit, then the objective.
const PolicyEvaluation* best_controller(const std::vector<PolicyEvaluation>& runs, const PolicyEvaluation* excluded,
                                        uint32_t e, const BoundOptions& options) {
  const PolicyEvaluation* best = nullptr;
  auto better = [&](const PolicyEvaluation& a, const PolicyEvaluation& b) {
    const EpisodeMetrics &ma = a.episodes[e], &mb = b.episodes[e];
    if (ma.crashed != mb.crashed) return !ma.crashed;
    const bool aim_a = misses_aim(ma, options.aim_limit_deg), aim_b = misses_aim(mb, options.aim_limit_deg);
    if (aim_a != aim_b) return !aim_a;
    return objective_of(ma, options.p_x) < objective_of(mb, options.p_x);
  };
  for (const auto& run : runs)
    if (&run != excluded && (!best || better(run, *best))) best = &run;
  return best;
}

// The warned bound (BoundOptions::landings): per episode one problem over
// the landings the warning's jitter allows (WarnedEpisodeProblem), its
// window from the warning on; the starts as the bound's, each flown in every
// landing and made non-anticipative; the chosen actions flown again, landing
// by landing, in fresh simulators. out.bound holds every landing's flights,
// landing by landing (episodes × landings).
void warned_episodes(const pipeline::ScenarioSource& source, const std::vector<pipeline::PolicyChoice>& policies,
                     const pipeline::PolicyChoice& bound_choice, const PolicyEvaluation* oracle, uint32_t episodes,
                     const BoundOptions& options, const EpisodeProblemSetup& setup, const LmOptions& lm,
                     PluginRegistry& registry, const std::function<void(const std::string&)>& say, ConditionBound& out) {
  const Scenario& shared = source.shared();
  check_warned_scenario(shared, out.condition.empty() ? "the scenario" : "condition '" + out.condition + "'");
  // The aim penalty ten times the bound's (10 m per degree): its starts are
  // far from any flight on aim (each waiting landing flies another's
  // actions), and at 1 m per degree 35 of the hexacopter's 80 landings ended
  // beyond the 3° limit, at up to 6.5°, traded for position (at 10: 9, at up to 4.1°).
  EpisodeProblemSetup landing_setup = setup;
  landing_setup.aim_weight_m_per_deg = 10.0 * setup.aim_weight_m_per_deg;
  const std::vector<double> offsets = landing_offsets(shared.shot.jitter_s, options.landings);
  const size_t K = offsets.size();
  std::vector<Scenario> scenarios;                             // the bound's scenario per landing
  std::vector<std::vector<uint8_t>> snapshots;                 // its episodes' starts
  std::vector<std::vector<PolicyEvaluation>> flights(K);       // every controller in every landing
  std::vector<std::vector<double>> fire_s(K), shot_s(K);      // [landing][episode]
  for (size_t k = 0; k < K; ++k) {
    const pipeline::ScenarioSource landing = landing_source(source, offsets[k]);
    for (const auto& policy : policies)
      flights[k].push_back(evaluate_policy(landing.for_policy(policy, episodes), policy.name, {}, &registry));
    scenarios.push_back(landing.for_policy(bound_choice, episodes));
    VecEnv env(scenarios.back(), registry, false);
    env.reset_all();
    snapshots.push_back(env.snapshot());
    fire_s[k] = env.buffers().fire_time_s;
    shot_s[k] = env.buffers().shot_time_s;
  }
  say("flew " + std::to_string(policies.size()) + " controllers in " + std::to_string(K) +
      " landings across the warning's jitter");
  const uint32_t steps = scenarios.front().timing.episode_steps;
  const double dt = scenarios.front().timing.policy_dt_s;
  std::vector<std::vector<std::vector<Action>>> chosen(K, std::vector<std::vector<Action>>(episodes));
  for (uint32_t e = 0; e < episodes; ++e) {
    std::vector<double> shot_steps;
    double latest_shot = -INFINITY, fire = INFINITY;
    for (size_t k = 0; k < K; ++k) {
      const double shot = shot_s[k][e];
      fire = std::min(fire, std::min(fire_s[k][e], shot));  // the warning, or the earliest shot if earlier
      shot_steps.push_back(landing_step(shot, dt));
      if (std::isfinite(shot)) latest_shot = std::max(latest_shot, shot);
    }
    // From the warning on (a controller cannot act on it before), dense past
    // the latest landing, with knots at each landing's step and the next: the
    // landed flights part there.
    ActionWindow window = episode_window(fire, std::isfinite(latest_shot) ? latest_shot : INFINITY,
                                         scenarios.front().shot.lead_time_s, dt, steps, 0.0);
    for (double step : shot_steps)
      for (double knot : {step, step + 1})
        if (std::isfinite(knot) && knot >= window.first_step && knot < steps - 1)
          window.knots.push_back(static_cast<uint32_t>(knot));
    std::sort(window.knots.begin(), window.knots.end());
    window.knots.erase(std::unique(window.knots.begin(), window.knots.end()), window.knots.end());

    std::vector<std::pair<std::string, std::vector<std::vector<Action>>>> starts;
    auto flown_by = [&](const std::string& name, double share) {
      std::vector<std::vector<Action>> guesses;
      for (size_t k = 0; k < K; ++k)
        for (const auto& run : flights[k])
          if (run.name == name) guesses.push_back(guess_from(run.traces[e], scenarios[k]));
      return non_anticipative(guesses, shot_steps, share);
    };
    const PolicyEvaluation* best = best_controller(out.controllers, oracle, e, options);
    // The oracle's flight timed for the earliest, the middle and the latest
    // landing still to come: which is best differs from drone to drone.
    if (oracle && K > 1)
      for (const auto& [timing, share] : {std::pair{"earliest", 0.0}, {"middle", 0.5}, {"latest", 1.0}})
        starts.push_back({oracle->name + " (" + timing + ")", flown_by(oracle->name, share)});
    else if (oracle)
      starts.push_back({oracle->name, flown_by(oracle->name, 0.5)});
    if (best && options.starts >= 2) starts.push_back({"best: " + best->name, flown_by(best->name, 0.5)});
    if (options.starts >= 3 && !starts.empty()) {
      std::vector<std::vector<Action>> hover;
      for (const auto& flight : starts.front().second) hover.push_back(hover_from(flight, window.first_step, steps));
      starts.push_back({"hover", hover});
    }
    if (starts.empty()) throw std::invalid_argument("recoil bound: no controller to start from");
    EpisodeBound result;
    double best_cost = INFINITY;
    for (auto& [name, guesses] : starts) {
      std::vector<std::unique_ptr<EpisodeProblem>> landings;
      for (size_t k = 0; k < K; ++k)
        landings.push_back(std::make_unique<EpisodeProblem>(scenarios[k], registry, snapshots[k], episodes, e,
                                                            guesses[k], window, landing_setup));
      WarnedEpisodeProblem problem(std::move(landings));
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(problem.parameter_count()));
      const LmResult r = levenberg_marquardt(problem, zero, problem.signed_steps(options.step), lm);
      const auto residuals = problem.evaluate({zero, r.parameters});
      const double rmse0 = problem.objective_m(residuals[0]);
      const double rmse = problem.objective_m(residuals[1]);
      result.starts.push_back({name, rmse0, rmse, r.iterations});
      // Chosen on the whole cost the optimiser lowers, the aim penalty and
      // the lost landings in it: from a start that loses landings, eight
      // iterations can end with a low p_x and some landings far off aim.
      const double cost = residuals[1].squaredNorm();
      if (cost < best_cost) {
        best_cost = cost;
        result.chosen = result.starts.size() - 1;
        const auto actions = problem.actions(r.parameters);
        for (size_t k = 0; k < K; ++k) chosen[k][e] = actions[k];
      }
      say("episode " + std::to_string(e + 1) + "/" + std::to_string(episodes) + ", start " + name + " in " +
          std::to_string(K) + " landings: " + number(rmse0) + " -> " + number(rmse) + " m (" +
          std::to_string(r.iterations) + " iterations)");
    }
    out.episodes.push_back(result);
  }
  out.bound = PolicyEvaluation{};
  std::vector<double> validated(episodes, 0.0);
  for (size_t k = 0; k < K; ++k) {
    PolicyEvaluation landing = fly_actions(scenarios[k], chosen[k], registry, "bound");
    for (uint32_t e = 0; e < episodes; ++e) validated[e] += objective_of(landing.episodes[e], options.p_x) / double(K);
    if (k == 0) {
      out.bound = std::move(landing);
      continue;
    }
    out.bound.traces.insert(out.bound.traces.end(), landing.traces.begin(), landing.traces.end());
    out.bound.episodes.insert(out.bound.episodes.end(), landing.episodes.begin(), landing.episodes.end());
  }
  for (uint32_t e = 0; e < episodes; ++e) out.episodes[e].validated_m = validated[e];
  out.landings = offsets;
}

}  // namespace

void check_warned_scenario(const Scenario& scenario, const std::string& what) {
  const ShotParams& shot = scenario.shot;
  if (shot.lead_error_s.min != 0 || shot.lead_error_s.max != 0)
    throw std::invalid_argument("recoil bound --warned: " + what + " has a shot.lead_error_s, which moves the shot "
                                "beyond the warning's jitter; the warned bound covers the jitter alone");
  if (shot.shots_max > 1)
    throw std::invalid_argument("recoil bound --warned: " + what + " is a mission of several shots (shot.shots_max " +
                                std::to_string(shot.shots_max) + "); the warned bound covers one warned shot");
  if (shot.unannounced_probability > 0)
    throw std::invalid_argument("recoil bound --warned: " + what + " has unannounced shots "
                                "(shot.unannounced_probability); nothing warns of them, so only the perfect-knowledge "
                                "bound applies");
}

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
  const std::string oracle_name = options.aim_limit_deg >= 0 ? "lq_oracle_aim" : "lq_oracle";
  const PolicyEvaluation* oracle = nullptr;
  for (const auto& run : out.controllers)
    if (run.name == oracle_name) oracle = &run;
  EpisodeProblemSetup setup;
  setup.objective = options.p_x ? Objective::p_x : Objective::p_norm;
  setup.aim_limit_deg = options.aim_limit_deg;
  LmOptions lm;
  lm.max_iterations = options.max_iterations;
  if (options.landings > 0) {
    warned_episodes(source, policies, unused, oracle, episodes, options, setup, lm, registry, say, out);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    out.aim_misses = aim_misses(out.bound, options.aim_limit_deg);
    return out;
  }
  Scenario scenario = source.for_policy(unused, episodes);
  VecEnv start_env(scenario, registry, false);
  start_env.reset_all();
  const std::vector<uint8_t> start_snapshot = start_env.snapshot();
  const uint32_t steps = scenario.timing.episode_steps;
  std::vector<std::vector<Action>> chosen(episodes);
  for (uint32_t e = 0; e < episodes; ++e) {
    const PolicyEvaluation* best = best_controller(out.controllers, oracle, e, options);
    std::vector<std::pair<std::string, std::vector<Action>>> starts;
    if (oracle) starts.push_back({oracle->name, guess_from(oracle->traces[e], scenario)});
    if (best && options.starts >= 2) starts.push_back({"best: " + best->name, guess_from(best->traces[e], scenario)});
    const ActionWindow window = episode_window(start_env.buffers().fire_time_s[e], start_env.buffers().shot_time_s[e],
                                               scenario.shot.lead_time_s, scenario.timing.policy_dt_s, steps);
    if (options.starts >= 3 && !starts.empty()) {
      starts.push_back({"hover", hover_from(starts.front().second, window.first_step, steps)});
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
  out.aim_misses = aim_misses(out.bound, options.aim_limit_deg);
  return out;
}

}  // namespace recoil::bound
