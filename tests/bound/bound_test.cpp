// recoil bound: the optimiser on a free body under one impulse (closed form),
// its Jacobians against analytic and central differences, and the bound never
// worse than the controllers it starts from on a small suite.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "episode_problem.hpp"  // core/src/bound: the problem behind the bound
#include "recoil/bound/bound.hpp"
#include "recoil/bound/levenberg_marquardt.hpp"
#include "recoil/core/state_snapshot.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "test_support.hpp"
#include "warned_problem.hpp"  // core/src/bound: the warned bound's problem

namespace {

using namespace recoil::bound;

// A free body on one axis, no gravity, unbounded force: the parameters are the
// acceleration u_k over each step k, the residuals the positions at the start
// of steps 1 … N. One impulse Δv lands a fraction f into step s.
class FreeBody : public BatchResiduals {
 public:
  static constexpr int kSteps = 40, kShotStep = 10;
  static constexpr double kDt = 0.01, kDv = 3.2, kFraction = 0.4;
  size_t parameter_count() const override { return kSteps; }
  std::vector<Eigen::VectorXd> evaluate(const std::vector<Eigen::VectorXd>& parameters) override {
    std::vector<Eigen::VectorXd> out;
    for (const auto& u : parameters) {
      Eigen::VectorXd r(kSteps);
      double p = 0, v = 0;
      for (int k = 0; k < kSteps; ++k) {
        p += v * kDt + 0.5 * u[k] * kDt * kDt;
        v += u[k] * kDt;
        if (k == kShotStep) p += kDv * (1 - kFraction) * kDt, v += kDv;
        r[k] = p;
      }
      out.push_back(r);
    }
    return out;
  }
};

TEST(BoundOptimiser, FindsTheClosedFormMinimumOfAFreeBodyUnderOneImpulse) {
  // With unbounded force every position after the shot can be held at 0: u_k
  // sets p_{k+1} alone (coefficient dt²/2), so the minimum RMSE is 0, reached
  // only by u_k = 0 before the shot, u_s = −2 Δv (1 − f) / dt in the shot's
  // step, then u_{s+1} = −2 v_{s+1} / dt with v_{s+1} = Δv (2 f − 1).
  FreeBody body;
  LmOptions options;
  options.max_iterations = 30;
  options.relative_tolerance = 0;
  const LmResult r =
      levenberg_marquardt(body, Eigen::VectorXd::Zero(FreeBody::kSteps), Eigen::VectorXd::Constant(FreeBody::kSteps, 1e-3), options);
  EXPECT_GT(r.initial_cost, 1.0);
  EXPECT_LT(r.cost, 1e-12 * r.initial_cost);
  const double u_s = -2 * FreeBody::kDv * (1 - FreeBody::kFraction) / FreeBody::kDt;
  const double u_next = -2 * FreeBody::kDv * (2 * FreeBody::kFraction - 1) / FreeBody::kDt;
  EXPECT_NEAR(r.parameters[FreeBody::kShotStep], u_s, 1e-4 * std::abs(u_s));
  EXPECT_NEAR(r.parameters[FreeBody::kShotStep + 1], u_next, 1e-4 * std::abs(u_s));
  for (int k = 0; k < FreeBody::kShotStep; ++k) EXPECT_NEAR(r.parameters[k], 0.0, 1e-4 * std::abs(u_s)) << k;
}

// r_i = sin(θ_i θ_{i+1}) + θ_i², its Jacobian by hand.
class Smooth : public BatchResiduals {
 public:
  size_t parameter_count() const override { return 4; }
  std::vector<Eigen::VectorXd> evaluate(const std::vector<Eigen::VectorXd>& parameters) override {
    std::vector<Eigen::VectorXd> out;
    for (const auto& t : parameters) {
      Eigen::VectorXd r(3);
      for (int i = 0; i < 3; ++i) r[i] = std::sin(t[i] * t[i + 1]) + t[i] * t[i];
      out.push_back(r);
    }
    return out;
  }
};

TEST(BoundOptimiser, ForwardDifferenceJacobianMatchesTheAnalyticOne) {
  Smooth f;
  const Eigen::Vector4d t(0.3, -0.7, 1.1, 0.5);
  Eigen::VectorXd r;
  const Eigen::MatrixXd j = forward_difference_jacobian(f, t, Eigen::Vector4d(1e-7, -1e-7, 1e-7, -1e-7), r);
  Eigen::MatrixXd exact = Eigen::MatrixXd::Zero(3, 4);
  for (int i = 0; i < 3; ++i) {
    const double c = std::cos(t[i] * t[i + 1]);
    exact(i, i) = c * t[i + 1] + 2 * t[i];
    exact(i, i + 1) = c * t[i];
  }
  EXPECT_LT((j - exact).norm(), 1e-5 * exact.norm());
}

recoil::pipeline::ScenarioSource short_paper(std::vector<std::string> more = {}) {
  std::vector<std::string> o = {"timing.episode_steps=300", "shot.fire_time_min_s=1.0", "shot.fire_time_max_s=1.3"};
  o.insert(o.end(), more.begin(), more.end());
  return recoil::pipeline::ScenarioSource(recoil::test::source_path("scenarios/paper.toml"), o);
}

TEST(BoundEpisodeProblem, ReplaysTheControllersFlightAndItsJacobianAgreesWithCentralDifferences) {
  auto registry = recoil::test::registry();
  const auto source = short_paper();
  const auto oracle =
      recoil::pipeline::parse_policy_choice("lq_oracle=" + recoil::test::source_path("scenarios/policies/lq_oracle.toml"));
  const recoil::Scenario scenario = source.for_policy(oracle, 2);
  const recoil::PolicyEvaluation flown = recoil::evaluate_policy(scenario, "lq_oracle", {}, &registry);
  recoil::VecEnv start(scenario, registry, false);
  start.reset_all();
  const auto snapshot = start.snapshot();
  std::vector<Action> guess;
  for (const auto& a : flown.traces[1].action) guess.push_back({float(a[0]), float(a[1]), float(a[2])});
  const ActionWindow window = episode_window(start.buffers().fire_time_s[1], start.buffers().shot_time_s[1],
                                             scenario.shot.lead_time_s, 0.01, 300);
  EpisodeProblem problem(scenario, registry, snapshot, 2, 1, guess, window, {});
  // The start replayed in copies of the episode is the controller's own flight.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(problem.parameter_count());
  const Eigen::VectorXd r0 = problem.evaluate({zero})[0];
  EXPECT_NEAR(std::sqrt((problem.fixed_cost() + r0.squaredNorm()) / 300), flown.episodes[1].p_norm, 1e-12);
  Eigen::VectorXd r;
  const Eigen::MatrixXd j = forward_difference_jacobian(problem, zero, problem.signed_steps(1e-4), r);
  EXPECT_EQ((r - r0).norm(), 0.0);  // one environment alone or among a batch: the same flight
  const Eigen::VectorXd gradient = j.transpose() * r;
  // Central differences of the cost, a parameter at a time, in separate flights.
  const double h = 1e-4;
  int checked = 0;
  for (Eigen::Index p = 0; p < gradient.size(); p += 17) {
    Eigen::VectorXd plus = zero, minus = zero;
    plus[p] += h;
    minus[p] -= h;
    const auto rr = problem.evaluate({plus, minus});
    const double central = (rr[0].squaredNorm() - rr[1].squaredNorm()) / (2 * h) / 2;  // of ½ Σ r², as Jᵀr
    // 5 % of the component, or 0.1 % of the largest: a parameter the cost is
    // symmetric in (a roll rate, with nothing off the x–z plane) has a
    // central difference of 0 and a forward one of order h.
    EXPECT_NEAR(gradient[p], central, 0.05 * std::abs(central) + 1e-3 * gradient.cwiseAbs().maxCoeff())
        << "parameter " << p;
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

// With a draining tank the replay must drain it as the flight did: each
// copy's disturbance states its shot (shot_impulse_body_n_s), which a fresh
// environment has only from its own reset, not from the snapshot.
TEST(BoundEpisodeProblem, ReplaysTheControllersFlightWithADrainingTank) {
  auto registry = recoil::test::registry();
  const auto source = short_paper({"payload.water_mass_kg=0.0909"});  // one 10 N s shot's water at 110 m/s
  const auto oracle =
      recoil::pipeline::parse_policy_choice("lq_oracle=" + recoil::test::source_path("scenarios/policies/lq_oracle.toml"));
  const recoil::Scenario scenario = source.for_policy(oracle, 3);
  const recoil::PolicyEvaluation flown = recoil::evaluate_policy(scenario, "lq_oracle", {}, &registry);
  recoil::VecEnv start(scenario, registry, false);
  start.reset_all();
  const auto snapshot = start.snapshot();
  for (uint32_t episode = 0; episode < 3; ++episode) {
    std::vector<Action> guess;
    for (const auto& a : flown.traces[episode].action) guess.push_back({float(a[0]), float(a[1]), float(a[2])});
    const ActionWindow window = episode_window(start.buffers().fire_time_s[episode], start.buffers().shot_time_s[episode],
                                               scenario.shot.lead_time_s, 0.01, 300);
    EpisodeProblem problem(scenario, registry, snapshot, 3, episode, guess, window, {});
    const Eigen::VectorXd r0 = problem.evaluate({Eigen::VectorXd::Zero(problem.parameter_count())})[0];
    EXPECT_NEAR(std::sqrt((problem.fixed_cost() + r0.squaredNorm()) / 300), flown.episodes[episode].p_norm, 1e-12)
        << "episode " << episode;
  }
}

TEST(Bound, NeverWorseThanTheControllersOnASmallSuite) {
  auto registry = recoil::test::registry();
  std::vector<recoil::pipeline::PolicyChoice> policies;
  for (const std::string& spec : std::vector<std::string>{"position_hold=plugin:position_hold",
                                 "anticipating_hold=" + recoil::test::source_path("scenarios/policies/anticipating_hold.toml"),
                                 "lq_oracle=" + recoil::test::source_path("scenarios/policies/lq_oracle.toml")})
    policies.push_back(recoil::pipeline::parse_policy_choice(spec));
  BoundOptions options;
  options.max_iterations = 4;
  for (const auto& condition : std::vector<std::vector<std::string>>{
           {}, {"disturbance.config.duration_s=0.02"}, {"variation.mass_scale=[0.85, 0.85]"}}) {
    const ConditionBound c = bound_condition(short_paper(condition), policies, 2, options, registry);
    EXPECT_TRUE(c.beaten.empty()) << c.beaten.front();
    for (size_t e = 0; e < c.episodes.size(); ++e) {
      const auto& chosen = c.episodes[e].starts[c.episodes[e].chosen];
      EXPECT_NEAR(chosen.optimised_m, c.episodes[e].validated_m, 1e-9) << "the optimiser's flight is the simulator's";
      for (const auto& run : c.controllers) {
        EXPECT_LE(c.bound.episodes[e].p_norm, run.episodes[e].p_norm + 1e-12) << run.name << ", episode " << e;
        if (!run.episodes[e].crashed) {
          EXPECT_FALSE(c.bound.episodes[e].crashed) << run.name << ", episode " << e;
        }
      }
    }
  }
  // p_x, where the y and z errors are weighed in too: p_x alone is still never worse.
  options.p_x = true;
  const ConditionBound c = bound_condition(short_paper(), policies, 2, options, registry);
  EXPECT_TRUE(c.beaten.empty()) << c.beaten.front();
  for (size_t e = 0; e < c.episodes.size(); ++e)
    for (const auto& run : c.controllers) EXPECT_LE(c.bound.episodes[e].p_x, run.episodes[e].p_x + 1e-12) << run.name;
}

// The warned bound: every landing flies the same actions until its shot
// lands (a warned controller cannot tell the landings apart before), each
// lands where the jitter's middles put it, and the optimiser's value is the
// simulator's.
TEST(BoundWarned, EveryLandingFliesTheSameActionsUntilItsShotLands) {
  auto registry = recoil::test::registry();
  std::vector<recoil::pipeline::PolicyChoice> policies;
  for (const std::string& spec : std::vector<std::string>{
           "anticipating_hold=" + recoil::test::source_path("scenarios/policies/anticipating_hold.toml"),
           "lq_oracle=" + recoil::test::source_path("scenarios/policies/lq_oracle.toml")})
    policies.push_back(recoil::pipeline::parse_policy_choice(spec));
  BoundOptions options;
  options.max_iterations = 3;
  options.landings = 4;
  const auto source = short_paper();
  const ConditionBound c = bound_condition(source, policies, 2, options, registry);
  const std::vector<double> expected_offsets = {-0.0375, -0.0125, 0.0125, 0.0375};  // the middles of four parts of ±0.05 s
  ASSERT_EQ(c.landings.size(), 4u);
  for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(c.landings[k], expected_offsets[k], 1e-12);
  ASSERT_EQ(c.bound.traces.size(), 8u);  // landing after landing, two episodes each
  const recoil::Scenario scenario = source.shared();
  for (size_t e = 0; e < 2; ++e) {
    for (size_t k = 0; k < 4; ++k) {
      const auto& t = c.bound.traces[2 * k + e];
      EXPECT_NEAR(t.shot_time_s, t.fire_time_s + scenario.shot.lead_time_s + expected_offsets[k], 1e-9);
    }
    for (size_t k = 0; k + 1 < 4; ++k) {
      const auto &early = c.bound.traces[2 * k + e], &late = c.bound.traces[2 * (k + 1) + e];
      const size_t landing_step = static_cast<size_t>(std::floor(early.shot_time_s / 0.01 + 1e-9));
      bool apart_after = false;
      for (size_t i = 0; i < early.action.size(); ++i) {
        if (i <= landing_step) {
          EXPECT_EQ(early.action[i], late.action[i]) << "episode " << e << ", landings " << k << " and " << k + 1
                                                      << ", step " << i << " (the earlier lands in step " << landing_step
                                                      << ")";
        } else {
          apart_after = apart_after || early.action[i] != late.action[i];
        }
      }
      EXPECT_TRUE(apart_after) << "after the earlier shot lands, its landing has actions of its own";
    }
    const auto& chosen = c.episodes[e].starts[c.episodes[e].chosen];
    EXPECT_NEAR(chosen.optimised_m, c.episodes[e].validated_m, 1e-9) << "the optimiser's flights are the simulator's";
    EXPECT_LT(chosen.optimised_m, chosen.initial_m);
  }
  EXPECT_TRUE(c.beaten.empty());
}

// The warned problem forms its Jacobian landing by landing: the same numbers
// as forward differences flying every landing for every parameter.
TEST(BoundWarned, JacobianByLandingsEqualsTheFullForwardDifferences) {
  auto registry = recoil::test::registry();
  const auto source = short_paper();
  const auto oracle =
      recoil::pipeline::parse_policy_choice("lq_oracle=" + recoil::test::source_path("scenarios/policies/lq_oracle.toml"));
  std::vector<std::unique_ptr<EpisodeProblem>> landings;
  std::vector<double> landing_steps;
  ActionWindow window;
  std::vector<recoil::Scenario> scenarios;
  std::vector<std::vector<uint8_t>> snapshots;
  for (double offset : {-0.03, 0.03}) {
    const auto landing = short_paper({"shot.jitter_s=0", "shot.lead_error_s=[" + std::to_string(offset) + ", " +
                                      std::to_string(offset) + "]"});
    scenarios.push_back(landing.for_policy(oracle, 1));
    recoil::VecEnv start(scenarios.back(), registry, false);
    start.reset_all();
    snapshots.push_back(start.snapshot());
    landing_steps.push_back(std::floor(start.buffers().shot_time_s[0] / 0.01 + 1e-9));
    if (window.knots.empty())
      window = episode_window(start.buffers().fire_time_s[0], start.buffers().shot_time_s[0] + 0.06,
                              scenarios.back().shot.lead_time_s, 0.01, 300, 0.0);
  }
  for (double step : landing_steps) window.knots.push_back(static_cast<uint32_t>(step)), window.knots.push_back(static_cast<uint32_t>(step) + 1);
  std::sort(window.knots.begin(), window.knots.end());
  window.knots.erase(std::unique(window.knots.begin(), window.knots.end()), window.knots.end());
  for (size_t k = 0; k < 2; ++k)  // both start from hover: the same actions until either shot lands
    landings.push_back(std::make_unique<EpisodeProblem>(scenarios[k], registry, snapshots[k], 1, 0, std::vector<Action>{},
                                                        window, EpisodeProblemSetup{}));
  WarnedEpisodeProblem problem(std::move(landings));
  const size_t knots = window.knots.size();
  EXPECT_EQ(problem.parameter_count(), 3 * (problem.shared_knots(1) + (knots - problem.shared_knots(0)) +
                                            (knots - problem.shared_knots(1))));
  EXPECT_LT(problem.shared_knots(0), problem.shared_knots(1));
  Eigen::VectorXd parameters = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(problem.parameter_count()), 0.01);
  const Eigen::VectorXd steps = problem.signed_steps(1e-3);
  Eigen::VectorXd by_landing_residual, full_residual;
  const Eigen::MatrixXd by_landing = problem.jacobian(parameters, steps, by_landing_residual);
  const Eigen::MatrixXd full = forward_difference_jacobian(problem, parameters, steps, full_residual);
  EXPECT_EQ((by_landing_residual - full_residual).norm(), 0.0);
  EXPECT_LE((by_landing - full).cwiseAbs().maxCoeff(), 1e-9 * (1 + full.cwiseAbs().maxCoeff()));
  EXPECT_GT(full.cwiseAbs().maxCoeff(), 0.0);
}

TEST(BoundWarned, RefusesALeadErrorBeyondTheJitterAMissionOfShotsAndAnUnannouncedShot) {
  auto registry = recoil::test::registry();
  const std::vector<recoil::pipeline::PolicyChoice> policies = {
      recoil::pipeline::parse_policy_choice("lq_oracle=" + recoil::test::source_path("scenarios/policies/lq_oracle.toml"))};
  BoundOptions options;
  options.landings = 3;
  try {
    bound_condition(short_paper({"shot.lead_error_s=[-0.1, 0.1]"}), policies, 1, options, registry);
    ADD_FAILURE() << "a lead error was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shot.lead_error_s"), std::string::npos) << e.what();
  }
  try {
    bound_condition(short_paper({"shot.shots_max=2"}), policies, 1, options, registry);
    ADD_FAILURE() << "a mission was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shots_max"), std::string::npos) << e.what();
  }
  try {
    bound_condition(short_paper({"shot.unannounced_probability=1.0"}), policies, 1, options, registry);
    ADD_FAILURE() << "an unannounced shot was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unannounced"), std::string::npos) << e.what();
  }
}

// Held on aim, the warned bound's flights stay within the limit at every
// landing, to the few hundredths of a degree a penalty allows: it is ten
// times the bound's (at 1 m per degree these landings end up to 0.09°
// beyond, and the hexacopter's up to 3.5°), and bound.md counts the rest.
TEST(BoundWarned, HeldOnAimEveryLandingMeetsTheShotWithinTheLimit) {
  auto registry = recoil::test::registry();
  const std::vector<recoil::pipeline::PolicyChoice> policies = {recoil::pipeline::parse_policy_choice(
      "lq_oracle_aim=" + recoil::test::source_path("scenarios/policies/lq_oracle_aim.toml"))};
  BoundOptions options;
  options.aim_limit_deg = 3;
  options.p_x = true;
  options.starts = 1;
  options.landings = 3;
  const ConditionBound c = bound_condition(short_paper(), policies, 2, options, registry);
  ASSERT_EQ(c.bound.episodes.size(), 6u);
  for (const auto& m : c.bound.episodes) {
    EXPECT_FALSE(m.crashed);
    EXPECT_LE(m.aim_error_deg, 3.05);  // a penalty, met to a few hundredths of a degree
  }
  EXPECT_EQ(c.aim_misses, static_cast<size_t>(std::count_if(c.bound.episodes.begin(), c.bound.episodes.end(), [](const auto& m) {
              return m.aim_error_deg > 3.01;
            })));
}

}  // namespace
