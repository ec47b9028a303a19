// disturbance "wind" against closed forms: the drag in the body frame, the
// terminal velocity of a falling body, a still body carried off by a steady
// wind, the Ornstein–Uhlenbeck gust's statistics, the mean-wind draws, bad keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "plugin_checks.hpp"
#include "plugin_paths.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::testing::PluginFixture;
using Vec = std::array<double, 3>;

std::string wind_library() { return recoil::test::plugin_library("disturbance", "wind"); }

// State layout: [w_mean_m_s[3], gust_m_s[3]], world frame.
Vec mean_wind(PluginFixture& fx, uint32_t env) { return {fx.state_of(env)[0], fx.state_of(env)[1], fx.state_of(env)[2]}; }
Vec gust(PluginFixture& fx, uint32_t env) { return {fx.state_of(env)[3], fx.state_of(env)[4], fx.state_of(env)[5]}; }

Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// World vector into the body frame of unit quaternion q (body to world):
// rotate by the conjugate, v' = v + 2 s (u x v) + 2 u x (u x v) with (s, u) = (w, -xyz).
// (The plugin uses the rotation matrix; this is the vector form.)
Vec world_to_body(const std::array<double, 4>& q, const Vec& v) {
  const Vec u = {-q[1], -q[2], -q[3]};
  const Vec uv = cross(u, v), uuv = cross(u, uv);
  return {v[0] + 2 * q[0] * uv[0] + 2 * uuv[0], v[1] + 2 * q[0] * uv[1] + 2 * uuv[1],
          v[2] + 2 * q[0] * uv[2] + 2 * uuv[2]};
}

void set_steady_wind(PluginFixture& fx, double speed_m_s, double direction_deg) {
  fx.set("speed_min_m_s", speed_m_s);
  fx.set("speed_max_m_s", speed_m_s);
  fx.set("direction_min_deg", direction_deg);
  fx.set("direction_max_deg", direction_deg);
}

TEST(Wind, DragOnTheAirRelativeVelocityMatchesClosedFormInTheBodyFrame) {
  PluginFixture fx(wind_library(), 3);
  set_steady_wind(fx, 5.0, 30.0);
  fx.set("vertical_m_s", 1.0);
  fx.set("drag_coefficient_n_s2_m2", 0.2);
  fx.create();
  fx.reset_all();
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  for (uint32_t env = 0; env < 3; ++env) {
    const Vec w = mean_wind(fx, env);
    EXPECT_NEAR(w[0], 5.0 * c, 1e-12);
    EXPECT_NEAR(w[1], 5.0 * s, 1e-12);
    EXPECT_EQ(w[2], 1.0);
  }
  // env 0: level, at rest; env 1: yawed +90 deg, moving; env 2: a general attitude.
  const double h = std::sqrt(0.5);
  const std::array<double, 4> yaw90 = {h, 0, 0, h};
  const double n = std::sqrt(0.9 * 0.9 + 0.1 * 0.1 + 0.3 * 0.3 + 0.2 * 0.2);
  const std::array<double, 4> general = {0.9 / n, 0.1 / n, -0.3 / n, 0.2 / n};
  const std::array<double, 4> level = {1, 0, 0, 0};
  const std::array<std::array<double, 4>, 3> attitudes = {level, yaw90, general};
  const std::array<Vec, 3> velocities = {Vec{0, 0, 0}, Vec{1.0, -2.0, 0.5}, Vec{-3.0, 0.7, -1.2}};
  for (uint32_t env = 0; env < 3; ++env) {
    std::copy(attitudes[env].begin(), attitudes[env].end(), fx.attitude_wxyz.begin() + 4 * env);
    std::copy(velocities[env].begin(), velocities[env].end(), fx.velocity_m_s.begin() + 3 * env);
  }
  fx.step(0.01);
  for (uint32_t env = 0; env < 3; ++env) {
    Vec relative;
    for (int k = 0; k < 3; ++k) relative[k] = velocities[env][k] - mean_wind(fx, env)[k];
    const double speed = std::sqrt(relative[0] * relative[0] + relative[1] * relative[1] + relative[2] * relative[2]);
    Vec world;
    for (int k = 0; k < 3; ++k) world[k] = -0.2 * speed * relative[k];
    const Vec body = world_to_body(attitudes[env], world);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(fx.force_body_n[3 * env + k], body[k], 1e-12) << "env " << env << " axis " << k;
      EXPECT_EQ(fx.torque_body_nm[3 * env + k], 0.0);
    }
  }
  // Hand values: at rest in a 5 m/s wind towards 30 deg with 1 m/s up, level:
  // |v_rel| = sqrt(26), F = 0.2 sqrt(26) (5 cos 30, 5 sin 30, 1) N.
  EXPECT_NEAR(fx.force_body_n[0], 0.2 * std::sqrt(26.0) * 5.0 * c, 1e-12);
  EXPECT_NEAR(fx.force_body_n[2], 0.2 * std::sqrt(26.0), 1e-12);
  // Yawed +90 deg: body x is world +y, body y is world -x.
  Vec relative1;
  for (int k = 0; k < 3; ++k) relative1[k] = velocities[1][k] - mean_wind(fx, 1)[k];
  const double speed1 =
      std::sqrt(relative1[0] * relative1[0] + relative1[1] * relative1[1] + relative1[2] * relative1[2]);
  EXPECT_NEAR(fx.force_body_n[3], -0.2 * speed1 * relative1[1], 1e-12);
  EXPECT_NEAR(fx.force_body_n[4], 0.2 * speed1 * relative1[0], 1e-12);
}

TEST(Wind, GustEntersTheAirVelocityAndFactsAreZero) {
  PluginFixture fx(wind_library(), 1);
  set_steady_wind(fx, 3.0, 90.0);
  fx.set("gust_std_m_s", 1.5);
  fx.create();
  fx.shot_impulse_body_n_s = {7, 7, 7};
  fx.shot_duration_s = {7};
  fx.reset_all();
  EXPECT_EQ(fx.shot_impulse_body_n_s, std::vector<double>({0, 0, 0}));
  EXPECT_EQ(fx.shot_duration_s[0], 0.0);
  const Vec w = mean_wind(fx, 0), g = gust(fx, 0);
  EXPECT_NE(g[0], 0.0);
  // A body at rest, level: F = k |w + g| (w + g), with the gust of the step's start.
  const double k = 0.06125;
  const Vec air = {w[0] + g[0], w[1] + g[1], w[2] + g[2]};
  const double speed = std::sqrt(air[0] * air[0] + air[1] * air[1] + air[2] * air[2]);
  fx.step(0.01);
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(fx.force_body_n[axis], k * speed * air[axis], 1e-12);
  EXPECT_NE(gust(fx, 0)[0], g[0]);  // advanced for the next step
}

TEST(Wind, UnpoweredBodyFallsToTerminalVelocitySqrtMgOverK) {
  // m dv/dt = -m g + F_z(v) in still air, level attitude (body z = world z),
  // explicit Euler with 1 ms steps. Closed form: v(t) = -v_t tanh(g t / v_t),
  // v_t = sqrt(m g / k) = 22.28 m/s for the defaults.
  PluginFixture fx(wind_library(), 1);
  fx.create();
  fx.reset_all();
  const double m = 3.1, g = 9.81, k = 0.06125, v_t = std::sqrt(m * g / k);
  const double dt = 1e-3;
  double v = 0.0;
  for (int step = 1; step <= 40000; ++step) {
    fx.velocity_m_s[2] = v;
    fx.step(dt);
    ASSERT_EQ(fx.force_body_n[0], 0.0);
    v += dt * (-g + fx.force_body_n[2] / m);
    if (step == 2000) {  // t = 2 s
      EXPECT_NEAR(v, -v_t * std::tanh(g * 2.0 / v_t), 2e-3 * v_t);
    }
  }
  EXPECT_NEAR(v, -v_t, 1e-3 * v_t);
  EXPECT_NEAR(v_t, 22.28, 0.01);
}

TEST(Wind, StillBodyIsCarriedTowardsTheWindSpeed) {
  // m du/dt = -k u^2 with u = w - v (horizontal, no gravity along x):
  // u(t) = w / (1 + k w t / m), so v(t) = w - u(t) -> w.
  PluginFixture fx(wind_library(), 1);
  set_steady_wind(fx, 5.0, 0.0);
  fx.create();
  fx.reset_all();
  const double m = 3.1, k = 0.06125, w = 5.0, dt = 1e-3;
  double v = 0.0, previous = -1.0;
  for (int step = 1; step <= 200000; ++step) {
    fx.velocity_m_s[0] = v;
    fx.step(dt);
    ASSERT_NEAR(fx.force_body_n[1], 0.0, 1e-12);
    v += dt * fx.force_body_n[0] / m;
    if (step % 20000 == 0) {
      const double t = step * dt;
      const double expected = w - w / (1.0 + k * w * t / m);
      EXPECT_NEAR(v, expected, 1e-3 * w) << "t = " << t;
      EXPECT_GT(v, previous);
      EXPECT_LT(v, w);
      previous = v;
    }
  }
  EXPECT_GT(v, 0.95 * w);  // after 200 s, u = w / 20.8
}

TEST(Wind, GustHasItsStationaryDeviationAndLagOneAutocorrelation) {
  // 10 000 environments, each its own stream, 3 axes: 30 000 samples per statistic.
  constexpr uint32_t kEnvs = 10000;
  const double sigma = 2.0, tau = 0.5, dt = 0.01, rho = std::exp(-dt / tau);
  PluginFixture fx(wind_library(), kEnvs);
  fx.set("gust_std_m_s", sigma);
  fx.set("gust_time_constant_s", tau);
  fx.create();
  fx.reset_all();
  const auto statistics = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      sa += a[i], sb += b[i], saa += a[i] * a[i], sbb += b[i] * b[i], sab += a[i] * b[i];
    }
    const double n = static_cast<double>(a.size());
    const double va = saa / n - (sa / n) * (sa / n), vb = sbb / n - (sb / n) * (sb / n);
    return std::array<double, 3>{std::sqrt(va), std::sqrt(vb), (sab / n - sa / n * sb / n) / std::sqrt(va * vb)};
  };
  const auto gusts = [&] {
    std::vector<double> all;
    for (uint32_t env = 0; env < kEnvs; ++env)
      for (double value : gust(fx, env)) all.push_back(value);
    return all;
  };
  const double n = 3.0 * kEnvs;
  // Standard error of a sample deviation: sigma / sqrt(2 n); of a correlation: (1 - rho^2) / sqrt(n).
  const double std_bound = 4.0 * sigma / std::sqrt(2.0 * n), rho_bound = 4.0 * (1.0 - rho * rho) / std::sqrt(n);
  std::vector<double> before = gusts();
  for (int step = 0; step < 50; ++step) {
    fx.step(dt);
    const std::vector<double> after = gusts();
    if (step == 0 || step == 49) {
      const auto [std_before, std_after, correlation] = statistics(before, after);
      EXPECT_NEAR(std_before, sigma, std_bound) << "step " << step;
      EXPECT_NEAR(std_after, sigma, std_bound) << "step " << step;
      EXPECT_NEAR(correlation, rho, rho_bound) << "step " << step;
    }
    before = after;
  }
  // Over a longer lag, after a larger step: exact transition, any dt.
  const std::vector<double> start = gusts();
  fx.step(0.4);
  const auto [std_start, std_end, correlation] = statistics(start, gusts());
  const double rho_long = std::exp(-0.4 / tau);
  EXPECT_NEAR(std_end, sigma, std_bound);
  EXPECT_NEAR(correlation, rho_long, 4.0 * (1.0 - rho_long * rho_long) / std::sqrt(n));
}

TEST(Wind, MeanWindDrawsStayInRangeAreUniformAndRepeatPerStream) {
  constexpr uint32_t kEnvs = 10000;
  PluginFixture fx(wind_library(), kEnvs);
  fx.set("speed_min_m_s", 2.0);
  fx.set("speed_max_m_s", 8.0);
  fx.set("direction_min_deg", -45.0);
  fx.set("direction_max_deg", 45.0);
  fx.create();
  fx.reset_all();
  double speed_sum = 0, direction_sum = 0;
  int low_half = 0;
  for (uint32_t env = 0; env < kEnvs; ++env) {
    const Vec w = mean_wind(fx, env);
    const double speed = std::hypot(w[0], w[1]);
    const double direction_deg = std::atan2(w[1], w[0]) * 180.0 / std::numbers::pi;
    ASSERT_GE(speed, 2.0 - 1e-12);
    ASSERT_LE(speed, 8.0 + 1e-12);
    ASSERT_GE(direction_deg, -45.0 - 1e-9);
    ASSERT_LE(direction_deg, 45.0 + 1e-9);
    ASSERT_EQ(w[2], 0.0);
    speed_sum += speed;
    direction_sum += direction_deg;
    low_half += speed < 5.0;
  }
  // Uniform: mean 5 m/s (sd of the mean 6/sqrt(12)/100 = 0.017), 0 deg (0.26 deg),
  // half below 5 m/s (binomial sd 50).
  EXPECT_NEAR(speed_sum / kEnvs, 5.0, 4 * 6.0 / std::sqrt(12.0) / 100.0);
  EXPECT_NEAR(direction_sum / kEnvs, 0.0, 4 * 90.0 / std::sqrt(12.0) / 100.0);
  EXPECT_NEAR(low_half, 5000, 4 * 50);
  // The same streams draw the same winds; another seed others; the next episode new ones.
  recoil::test::expect_draws_follow_the_seed(wind_library(), 16, [](PluginFixture& fx) {
    fx.set("speed_max_m_s", 8.0);
    fx.set("gust_std_m_s", 1.0);
  });
}

TEST(Wind, StepsOnDisjointRangesMatchOneStepOverAll) {
  PluginFixture whole(wind_library(), 6), split(wind_library(), 6);
  for (PluginFixture* fx : {&whole, &split}) {
    fx->set("speed_max_m_s", 6.0);
    fx->set("gust_std_m_s", 1.0);
    fx->create();
    fx->reset_all();
    for (uint32_t i = 0; i < 18; ++i) fx->velocity_m_s[i] = 0.1 * i - 0.5;
  }
  for (int step = 0; step < 3; ++step) {
    whole.step(0.01);
    split.step_range(0, 2, 0.01);
    split.step_range(2, 4, 0.01);
    EXPECT_EQ(whole.force_body_n, split.force_body_n);
    EXPECT_EQ(whole.state, split.state);
  }
}

TEST(Wind, ReversedRangesAndOutOfRangeValuesFailCreateNamingTheKey) {
  const auto create_error = [](auto configure) { return recoil::test::create_error(wind_library(), configure); };
  const std::string speed = create_error([](PluginFixture& fx) {
    fx.set("speed_min_m_s", 6.0);
    fx.set("speed_max_m_s", 5.0);
  });
  EXPECT_NE(speed.find("'speed_max_m_s'"), std::string::npos) << speed;
  EXPECT_NE(speed.find("'speed_min_m_s'"), std::string::npos) << speed;
  const std::string direction = create_error([](PluginFixture& fx) {
    fx.set("direction_min_deg", 10.0);
    fx.set("direction_max_deg", -10.0);
  });
  EXPECT_NE(direction.find("'direction_max_deg'"), std::string::npos) << direction;
  for (const char* key : {"gust_std_m_s", "drag_coefficient_n_s2_m2", "speed_min_m_s", "gust_time_constant_s"}) {
    const std::string message = create_error([key](PluginFixture& fx) { fx.set(key, -1.0); });
    EXPECT_NE(message.find(std::string("'") + key + "'"), std::string::npos) << message;
  }
  EXPECT_EQ(create_error([](PluginFixture& fx) { set_steady_wind(fx, 5.0, 30.0); }), "no error");
}

}  // namespace
