// The search of `recoil tune` (recoil/pipeline/tuning.hpp): Nelder–Mead on
// functions whose minimum is known, the grid start, the restarts and the
// constraints on functions flown without the simulation, the aim angles by
// hand, bad input, the tuned policy file.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/pipeline/tuning.hpp"

namespace {

TEST(NelderMead, FindsTheMinimumOfAShiftedQuadratic) {
  int calls = 0;
  const auto r = recoil::nelder_mead(
      [&](const std::vector<double>& x) {
        ++calls;
        return (x[0] - 1.5) * (x[0] - 1.5) + 4 * (x[1] + 0.5) * (x[1] + 0.5) + 3.0;
      },
      {0.0, 0.0}, {0.5, 0.5}, 400, 1e-14, 1e-7);
  EXPECT_NEAR(r.x[0], 1.5, 1e-4);
  EXPECT_NEAR(r.x[1], -0.5, 1e-4);
  EXPECT_NEAR(r.value, 3.0, 1e-8);
  EXPECT_EQ(r.evaluations, calls);
  EXPECT_LE(calls, 400);
}

TEST(NelderMead, FindsTheRosenbrockValleyMinimumAndRespectsTheBudget) {
  auto rosenbrock = [](const std::vector<double>& x) {
    return 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]) + (1 - x[0]) * (1 - x[0]);
  };
  const auto r = recoil::nelder_mead(rosenbrock, {-1.2, 1.0}, {0.1, 0.1}, 2000, 1e-16, 1e-9);
  EXPECT_NEAR(r.x[0], 1.0, 1e-3);
  EXPECT_NEAR(r.x[1], 1.0, 2e-3);
  int calls = 0;
  recoil::nelder_mead([&](const std::vector<double>& x) { ++calls; return rosenbrock(x); }, {-1.2, 1.0}, {0.1, 0.1}, 25);
  EXPECT_LE(calls, 25);
}

TEST(AimAngles, BodyXAgainstWorldXByHand) {
  // Level, yaw 0: no error.
  EXPECT_NEAR(recoil::aim_angles({1, 0, 0, 0}).error_deg, 0.0, 1e-12);
  // Pitch 30° nose down (rotation +30° about y): body x = (cos 30°, 0, −sin 30°).
  const double h = 15.0 * M_PI / 180.0;
  const auto down = recoil::aim_angles({std::cos(h), 0, std::sin(h), 0});
  EXPECT_NEAR(down.error_deg, 30.0, 1e-9);
  EXPECT_NEAR(down.elevation_deg, -30.0, 1e-9);
  EXPECT_NEAR(down.azimuth_deg, 0.0, 1e-9);
  // Yaw 10° (about z): body x = (cos 10°, sin 10°, 0).
  const double y = 5.0 * M_PI / 180.0;
  const auto yawed = recoil::aim_angles({std::cos(y), 0, 0, std::sin(y)});
  EXPECT_NEAR(yawed.error_deg, 10.0, 1e-9);
  EXPECT_NEAR(yawed.azimuth_deg, 10.0, 1e-9);
  EXPECT_NEAR(yawed.elevation_deg, 0.0, 1e-9);
  // Roll alone leaves body x where it is.
  const double r = 20.0 * M_PI / 180.0;
  EXPECT_NEAR(recoil::aim_angles({std::cos(r), std::sin(r), 0, 0}).error_deg, 0.0, 1e-9);
}

TEST(TuneParameter, ParsesAndRefusesBadTextNamingIt) {
  const auto p = recoil::parse_tune_parameter("pre_acceleration_m_s2=4,1,0,20");
  EXPECT_EQ(p.key, "pre_acceleration_m_s2");
  EXPECT_EQ(p.initial, 4);
  EXPECT_EQ(p.step, 1);
  EXPECT_EQ(p.min, 0);
  EXPECT_EQ(p.max, 20);
  for (const char* bad : {"k=1,2,3", "k=1,x,0,2", "=1,1,0,2", "k=5,1,0,2", "k=1,0,0,2", "k"}) {
    try {
      recoil::parse_tune_parameter(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(TuneOptions, RefusesAnUnknownObjectiveAndATooSmallBudget) {
  recoil::TuneOptions o;
  o.plugin = "anticipating_hold";
  o.parameters = {recoil::parse_tune_parameter("a=1,1,0,2"), recoil::parse_tune_parameter("b=1,1,0,2")};
  o.objective = "p_w";
  EXPECT_THROW(recoil::check_tune_options(o), std::invalid_argument);
  o.objective = "p_x";
  o.max_evaluations = 2;
  EXPECT_THROW(recoil::check_tune_options(o), std::invalid_argument);
  o.max_evaluations = 3;
  EXPECT_NO_THROW(recoil::check_tune_options(o));
}

// Options over keys a, b in [-10, 10] with steps 1, flown by f (no simulation).
recoil::TuneOptions synthetic_options() {
  recoil::TuneOptions o;
  o.plugin = "synthetic";
  o.parameters = {recoil::parse_tune_parameter("a=-3,0.5,-10,10"), recoil::parse_tune_parameter("b=0,0.5,-10,10")};
  o.max_evaluations = 300;
  return o;
}
recoil::TuneFlight flight(double (*f)(double, double)) {
  return [f](const std::vector<double>& v) {
    recoil::TuneEvaluation e;
    e.objective = f(v[0], v[1]);
    return e;
  };
}
// Two basins in a: a shallow one at a = -3 (value 1) and the deep one at a = 4 (value 0).
double two_basins(double a, double b) { return std::min((a + 3) * (a + 3) + 1, (a - 4) * (a - 4)) + b * b; }

TEST(TuneGrid, FliesEveryCombinationFirstAxisSlowestThenStartsNelderMeadAtTheBest) {
  auto o = synthetic_options();
  o.grid = {recoil::parse_tune_grid_axis("a=-4,0,4"), recoil::parse_tune_grid_axis("b=-1,1")};
  EXPECT_EQ(recoil::tune_grid_size(o), 6u);
  const auto r = recoil::tune(o, flight(two_basins), nullptr);
  ASSERT_GT(r.evaluations.size(), 7u);
  const std::vector<std::vector<double>> expected = {{-4, -1}, {-4, 1}, {0, -1}, {0, 1}, {4, -1}, {4, 1}};
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(r.evaluations[k].values, expected[k]) << k;
    EXPECT_EQ(r.evaluations[k].phase, "grid");
  }
  // (4, -1) is the first of the two best grid points (value 1): Nelder–Mead's first vertex.
  EXPECT_EQ(r.evaluations[6].values, (std::vector<double>{4, -1}));
  EXPECT_EQ(r.evaluations[6].phase, "search");
  // From there it finds the deep basin, which Nelder–Mead from the initial point alone does not.
  EXPECT_NEAR(r.best.values[0], 4.0, 0.05);
  EXPECT_NEAR(r.best.values[1], 0.0, 0.05);
  EXPECT_LT(r.best.objective, 0.01);
  const auto alone = recoil::tune(synthetic_options(), flight(two_basins), nullptr);
  EXPECT_NEAR(alone.best.values[0], -3.0, 0.05);
  EXPECT_GT(alone.best.objective, 0.99);
  EXPECT_LE(static_cast<int>(r.evaluations.size()), o.max_evaluations);
}

TEST(TuneRestarts, RestartFromTheBestWithAFreshSimplexAndStayWithinTheBudget) {
  auto o = synthetic_options();
  o.restarts = 2;
  o.max_evaluations = 250;
  const auto r = recoil::tune(o, flight(two_basins), nullptr);
  EXPECT_LE(static_cast<int>(r.evaluations.size()), o.max_evaluations);
  for (const std::string phase : {"restart 1", "restart 2"}) {
    size_t first = 0;
    while (first < r.evaluations.size() && r.evaluations[first].phase != phase) ++first;
    ASSERT_LT(first, r.evaluations.size()) << phase << " never ran";
    // Its first vertex is the best point of everything before it, its next ones one step (0.5) away.
    double best = 1e300;
    std::vector<double> best_values;
    for (size_t k = 0; k < first; ++k)
      if (r.evaluations[k].objective < best) {
        best = r.evaluations[k].objective;
        best_values = r.evaluations[k].values;
      }
    EXPECT_EQ(r.evaluations[first].values, best_values) << phase;
    EXPECT_NEAR(r.evaluations[first + 1].values[0], best_values[0] + 0.5, 1e-5) << phase;
    EXPECT_NEAR(r.evaluations[first + 1].values[1], best_values[1], 1e-5) << phase;
  }
  // No restart when the budget does not hold another simplex: the same search as without restarts.
  auto tight = synthetic_options();
  tight.max_evaluations = 20;
  tight.restarts = 5;
  const auto t = recoil::tune(tight, flight(two_basins), nullptr);
  for (const auto& e : t.evaluations) EXPECT_EQ(e.phase, "search");
  EXPECT_LE(t.evaluations.size(), 20u);
}

TEST(TuneGrid, RefusesBadAxesNamingThem) {
  for (const char* bad : {"a", "a=", "=1,2", "a=1,x"}) {
    try {
      recoil::parse_tune_grid_axis(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--grid ") + bad), std::string::npos) << e.what();
    }
  }
  auto refused = [](const recoil::TuneOptions& o, const std::string& text) {
    try {
      recoil::check_tune_options(o);
      ADD_FAILURE() << "accepted; expected: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  auto o = synthetic_options();
  o.grid = {recoil::parse_tune_grid_axis("c=1,2")};
  refused(o, "--grid c: not a --param key");
  o.grid = {recoil::parse_tune_grid_axis("a=1,20")};
  refused(o, "--grid a: 20 is outside its --param range [-10, 10]");
  o.grid = {recoil::parse_tune_grid_axis("a=1,2"), recoil::parse_tune_grid_axis("a=3")};
  refused(o, "--grid a given twice");
  o.grid = {recoil::parse_tune_grid_axis("a=1,2,3"), recoil::parse_tune_grid_axis("b=1,2,3")};
  o.max_evaluations = 11;  // 9 + 2 + 1 = 12 needed
  refused(o, "--evaluations 11 must hold the grid's 9 candidates");
  o.max_evaluations = 12;
  EXPECT_NO_THROW(recoil::check_tune_options(o));
  o.restarts = -1;
  refused(o, "--restarts must be >= 0");
}

TEST(TuneLog, EveryRowEndsWithItsPhase) {
  auto o = synthetic_options();
  EXPECT_EQ(recoil::tune_log_header(o).substr(recoil::tune_log_header(o).size() - 15), ",refused,phase\n");
  // The columns added after `lost` leave the earlier ones where they were.
  EXPECT_NE(recoil::tune_log_header(o).find(",lost,p_y_m,p_z_m,violation,refused,phase\n"), std::string::npos);
  recoil::TuneEvaluation e;
  e.values = {1, 2};
  e.phase = "restart 1";
  const std::string row = recoil::tune_log_row(e);
  EXPECT_EQ(row.substr(row.size() - 12), ",,restart 1\n");
}

TEST(TuneConstraint, ParsesMetricAndLimitAndRefusesBadTextNamingIt) {
  const auto c = recoil::parse_tune_constraint(" p_z <= 0.05 ");
  EXPECT_EQ(c.metric, "p_z");
  EXPECT_DOUBLE_EQ(c.max, 0.05);
  EXPECT_EQ(recoil::parse_tune_constraint("aim<=3").metric, "aim");
  EXPECT_DOUBLE_EQ(recoil::parse_tune_constraint("lost<=0").max, 0.0);
  for (const std::string bad : {"p_z<0.05", "p_q<=1", "p_z<=", "p_z<=x", "<=1", "p_z<=1,2"}) {
    try {
      recoil::parse_tune_constraint(bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--constraint " + bad), std::string::npos) << e.what();
    }
  }
  auto o = synthetic_options();
  o.constraints = {recoil::parse_tune_constraint("p_z<=1"), recoil::parse_tune_constraint("p_z<=2")};
  EXPECT_THROW(recoil::check_tune_options(o), std::invalid_argument);
}

TEST(TuneConstraint, ViolationIsTheRelativeExcessSummedAndAbsoluteForALimitOfZero) {
  auto o = synthetic_options();
  o.constraints = {recoil::parse_tune_constraint("p_z<=0.05"), recoil::parse_tune_constraint("aim<=3"),
                   recoil::parse_tune_constraint("lost<=0")};
  recoil::TuneEvaluation e;
  e.p_z = 0.04;
  e.max_aim_error_deg = 3;
  EXPECT_DOUBLE_EQ(recoil::tune_violation(o, e), 0.0);
  e.p_z = 0.075;             // (0.075 − 0.05) / 0.05 = 0.5
  e.max_aim_error_deg = 6;   // (6 − 3) / 3 = 1
  e.lost = 2;                // 2 − 0
  EXPECT_NEAR(recoil::tune_violation(o, e), 3.5, 1e-12);
}

TEST(TuneConstraint, AFeasibleCandidateOutranksEveryInfeasibleOneHoweverGoodItsObjective) {
  recoil::TuneEvaluation feasible, infeasible, refused;
  feasible.objective = 30;  // e.g. every episode lost: 10 m of penalty, and more
  infeasible.objective = 0.001;
  infeasible.violation = 1e-9;
  refused.objective = recoil::kRefusedObjective;
  refused.refused = "no";
  refused.violation = INFINITY;
  EXPECT_LT(recoil::tune_score(feasible), recoil::tune_score(infeasible));
  EXPECT_LT(recoil::tune_score(infeasible), recoil::tune_score(refused));
  infeasible.violation = 1e300;  // still better than a candidate that never flew
  EXPECT_LT(recoil::tune_score(infeasible), recoil::tune_score(refused));
  EXPECT_DOUBLE_EQ(recoil::tune_score(feasible), 30.0);
}

// One key a in [0, 4]: p_x = (a − 3)² + 0.01 is best at a = 3, but p_z = 0.1 a
// there is 0.3; under p_z ≤ 0.1 the optimum is the boundary a = 1 (p_x 4.01).
recoil::TuneOptions trade_options() {
  recoil::TuneOptions o;
  o.plugin = "synthetic";
  o.parameters = {recoil::parse_tune_parameter("a=2,0.5,0,4")};
  o.max_evaluations = 60;
  return o;
}
recoil::TuneEvaluation trade_flight(const std::vector<double>& v) {
  recoil::TuneEvaluation e;
  e.p_x = (v[0] - 3) * (v[0] - 3) + 0.01;
  e.p_z = 0.1 * v[0];
  e.objective = e.p_x;
  return e;
}

TEST(TuneConstraint, PxAloneTradesPzAwayAndTheConstraintHoldsItAtItsBoundary) {
  auto free = recoil::tune(trade_options(), trade_flight, nullptr);
  EXPECT_NEAR(free.best.values[0], 3.0, 0.05);
  EXPECT_GT(free.best.p_z, 0.29);  // the trade: p_x alone lets p_z grow
  EXPECT_TRUE(free.feasible());

  auto o = trade_options();
  o.constraints = {recoil::parse_tune_constraint("p_z<=0.1")};
  const auto bound = recoil::tune(o, trade_flight, nullptr);
  ASSERT_TRUE(bound.feasible());
  EXPECT_LE(bound.best.p_z, 0.1);
  EXPECT_EQ(bound.best.violation, 0.0);
  EXPECT_NEAR(bound.best.values[0], 1.0, 0.05);
  EXPECT_NEAR(bound.best.p_x, 4.01, 0.2);
  // Flown again, the winner keeps the constraint (the search kept what it flew).
  EXPECT_LE(trade_flight(bound.best.values).p_z, 0.1);
  for (const auto& e : bound.evaluations)
    if (e.violation == 0) {
      EXPECT_GE(e.p_x, bound.best.p_x);  // the best feasible one
    }
  const auto report = recoil::tune_constraint_report(o, bound.best);
  ASSERT_EQ(report.size(), 1u);
  EXPECT_NE(report[0].find("p_z ≤ 0.1: "), std::string::npos) << report[0];
  EXPECT_NE(report[0].find("(kept)"), std::string::npos) << report[0];
}

TEST(TuneConstraint, WithNoFeasibleCandidateTheLeastInfeasibleIsBestAndSaidSo) {
  auto o = trade_options();
  o.constraints = {recoil::parse_tune_constraint("p_z<=-1")};  // p_z ≥ 0 everywhere
  const auto r = recoil::tune(o, trade_flight, nullptr);
  EXPECT_FALSE(r.feasible());
  EXPECT_NEAR(r.best.values[0], 0.0, 0.05);  // p_z smallest at a = 0
  EXPECT_NE(recoil::tune_constraint_report(o, r.best)[0].find("(broken)"), std::string::npos);
}

TEST(TuneValues, AWholeValueFliesAsATomlIntegerAnyOtherAsAFloat) {
  EXPECT_TRUE(std::holds_alternative<int64_t>(recoil::tune_value(-1.0)));
  EXPECT_EQ(std::get<int64_t>(recoil::tune_value(6.0)), 6);
  EXPECT_TRUE(std::holds_alternative<double>(recoil::tune_value(6.70874)));
  EXPECT_EQ(recoil::tune_number_text(6.708741234), "6.70874");
  const auto fixed = recoil::parse_tune_fixed("level_until_after_shot_s=-1");
  EXPECT_EQ(fixed.key, "policy.config.level_until_after_shot_s");
  EXPECT_EQ(std::get<int64_t>(fixed.value), -1);
  EXPECT_EQ(fixed.origin, "recoil tune --fix level_until_after_shot_s=-1");
}

TEST(TunedPolicyFile, HoldsThePluginTheFixedKeysAndTheValuesAsFlown) {
  auto o = synthetic_options();
  o.plugin = "anticipating_hold";
  o.fixed = {recoil::parse_tune_fixed("level_until_after_shot_s=-1"), recoil::parse_tune_fixed("mode=fast")};
  o.constraints = {recoil::parse_tune_constraint("p_z<=0.05")};
  recoil::TuneEvaluation best;
  best.values = {6.70874, 2};
  best.p_z = 0.031;
  const std::string text = recoil::tuned_policy_toml(o, best, "runs/tune/log.csv");
  const toml::table file = toml::parse(text);
  EXPECT_EQ(file["policy"]["plugin"].value_or(std::string()), "anticipating_hold");
  const toml::table& config = *file["policy"]["config"].as_table();
  EXPECT_EQ(config.size(), 4u);
  EXPECT_EQ(config["level_until_after_shot_s"].value_or<int64_t>(0), -1);
  EXPECT_EQ(config["mode"].value_or(std::string()), "fast");
  EXPECT_TRUE(config["a"].is_floating_point());
  EXPECT_EQ(config["a"].value_or(0.0), 6.70874);
  EXPECT_TRUE(config["b"].is_integer());
  EXPECT_NE(text.find("# constraint p_z <= 0.05: 0.031\n"), std::string::npos) << text;
  // Only [policy]: what `recoil eval --policy NAME=FILE.toml` accepts.
  EXPECT_EQ(file.size(), 1u);
}

}  // namespace
