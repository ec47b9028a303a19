// The search of `recoil tune` (recoil/core/tuning.hpp): Nelder–Mead on
// functions whose minimum is known, the aim angles by hand, bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "recoil/core/tuning.hpp"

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
  o.objective = "p_y";
  EXPECT_THROW(recoil::check_tune_options(o), std::invalid_argument);
  o.objective = "p_x";
  o.max_evaluations = 2;
  EXPECT_THROW(recoil::check_tune_options(o), std::invalid_argument);
  o.max_evaluations = 3;
  EXPECT_NO_THROW(recoil::check_tune_options(o));
}

}  // namespace
