// position_hold + rate_pid (+ recoil_impulse) closed around the reference
// quadrotor model, in the host's call order: policy, then per physics step
// disturbance, controller, physics.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <vector>

#include "plugin_paths.hpp"
#include "quadrotor_model.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::test::RigidBodyState;
using recoil::testing::PluginFixture;

struct FlightSummary {
  double max_distance_m = 0.0;
  double max_tilt_rad = 0.0;
  double final_distance_m = 0.0;
  double final_speed_m_s = 0.0;
  std::vector<recoil::test::Vec3> position_m;  // after each step
};

double norm(const recoil::test::Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

class ClosedLoop {
 public:
  ClosedLoop()
      : policy_(recoil::test::plugin_library("policy", "position_hold"), 1),
        controller_(recoil::test::plugin_library("controller", "rate_pid"), 1),
        disturbance_(recoil::test::plugin_library("disturbance", "recoil_impulse"), 1),
        model_(controller_.setup()) {
    for (PluginFixture* fx : {&policy_, &controller_, &disturbance_}) {
      fx->create();
      fx->reset_all();
    }
  }

  void schedule_shot(double shot_time_s) { disturbance_.shot_time_s[0] = shot_time_s; }

  FlightSummary fly(RigidBodyState& body, double duration_s) {
    const recoil_setup& s = controller_.setup();
    const double dt_s = s.policy_dt_s;  // one physics step per policy step (default)
    FlightSummary summary;
    const int steps = static_cast<int>(std::lround(duration_s / dt_s));
    for (int k = 0; k < steps; ++k) {
      const double time_s = k * dt_s;
      write_observation(body);
      policy_.step(dt_s);
      controller_.command = {policy_.action[0] * s.max_collective_thrust_n, policy_.action[1] * s.max_body_rate_rad_s,
                             policy_.action[2] * s.max_body_rate_rad_s, 0.0};

      disturbance_.time_s[0] = time_s;
      disturbance_.step(dt_s);
      std::copy(body.body_rate_rad_s.begin(), body.body_rate_rad_s.end(), controller_.body_rate_rad_s.begin());
      std::copy(body.attitude_wxyz.begin(), body.attitude_wxyz.end(), controller_.attitude_wxyz.begin());
      controller_.time_s[0] = time_s;
      controller_.step(dt_s);
      const std::array<double, 4> rotor_speed = {
          controller_.rotor_speed_cmd_rad_s[0], controller_.rotor_speed_cmd_rad_s[1],
          controller_.rotor_speed_cmd_rad_s[2], controller_.rotor_speed_cmd_rad_s[3]};
      model_.step(body, rotor_speed,
                  {disturbance_.force_body_n[0], disturbance_.force_body_n[1], disturbance_.force_body_n[2]}, dt_s);

      const std::array<double, 9> r = recoil::test::rotation_matrix(body.attitude_wxyz);
      summary.position_m.push_back(body.position_m);
      summary.max_distance_m = std::max(summary.max_distance_m, norm(body.position_m));
      summary.max_tilt_rad = std::max(summary.max_tilt_rad, std::acos(std::clamp(r[8], -1.0, 1.0)));
    }
    summary.final_distance_m = norm(body.position_m);
    summary.final_speed_m_s = norm(body.velocity_m_s);
    return summary;
  }

 private:
  void write_observation(const RigidBodyState& body) {
    float* o = policy_.observation_of(0);
    const std::array<double, 9> r = recoil::test::rotation_matrix(body.attitude_wxyz);
    for (int k = 0; k < 3; ++k) {
      o[k] = static_cast<float>(body.position_m[k]);
      o[3 + k] = static_cast<float>(body.velocity_m_s[k]);
      o[15 + k] = static_cast<float>(body.body_rate_rad_s[k]);
    }
    for (int i = 0; i < 9; ++i) o[6 + i] = static_cast<float>(r[i]);
    o[18] = 0.0f;
  }

  PluginFixture policy_;
  PluginFixture controller_;
  PluginFixture disturbance_;
  recoil::test::QuadrotorModel model_;
};

void print(const char* what, const FlightSummary& s) {
  std::cout << what << ": max distance " << s.max_distance_m << " m, max tilt " << s.max_tilt_rad
            << " rad, after the run " << s.final_distance_m << " m, " << s.final_speed_m_s << " m/s\n";
}

TEST(ClosedLoop, PositionHoldRecoversFromALateralKickOfThreeMetresPerSecond) {
  for (int axis = 0; axis < 2; ++axis) {
    ClosedLoop loop;
    RigidBodyState body;
    body.velocity_m_s[axis] = 3.0;
    const FlightSummary summary = loop.fly(body, 8.0);
    print(axis == 0 ? "3 m/s kick along x" : "3 m/s kick along y", summary);
    // Well damped: it comes back without swinging far past the set point.
    double overshoot_m = 0.0;
    for (const recoil::test::Vec3& p : summary.position_m) overshoot_m = std::max(overshoot_m, -p[axis]);
    size_t last_outside = 0;
    for (size_t k = 0; k < summary.position_m.size(); ++k)
      if (norm(summary.position_m[k]) > 0.05) last_outside = k + 1;
    std::cout << "  return overshoot " << overshoot_m << " m, within 5 cm after " << (last_outside + 1) * 0.01
              << " s\n";
    EXPECT_LT(overshoot_m, 0.1 * summary.max_distance_m);
    EXPECT_LT(summary.max_distance_m, 1.5);
    EXPECT_LT(summary.max_tilt_rad, 0.75);
    EXPECT_LT(summary.final_distance_m, 0.02);
    EXPECT_LT(summary.final_speed_m_s, 0.02);
  }
}

TEST(ClosedLoop, PositionHoldRecoversFromTheRecoilShot) {
  ClosedLoop loop;
  loop.schedule_shot(1.0);
  RigidBodyState body;
  const FlightSummary summary = loop.fly(body, 9.0);
  print("recoil shot at 1 s", summary);
  EXPECT_GT(summary.max_distance_m, 0.3);  // the shot did kick
  EXPECT_LT(summary.max_distance_m, 1.5);
  EXPECT_LT(summary.final_distance_m, 0.02);
  EXPECT_LT(summary.final_speed_m_s, 0.02);
}

TEST(ClosedLoop, PositionHoldLevelsOutFromATiltedStartWithAnOffset) {
  ClosedLoop loop;
  RigidBodyState body;
  body.position_m = {0.5, -0.5, 0.3};
  const double half_angle_rad = 0.2;  // 0.4 rad about an axis in the x-y plane
  body.attitude_wxyz = {std::cos(half_angle_rad), std::sin(half_angle_rad) * std::sqrt(0.5),
                        std::sin(half_angle_rad) * std::sqrt(0.5), 0.0};
  body.body_rate_rad_s = {0.5, -0.5, 0.0};
  const FlightSummary summary = loop.fly(body, 8.0);
  print("tilted start with offset", summary);
  EXPECT_LT(summary.final_distance_m, 0.02);
  EXPECT_LT(summary.final_speed_m_s, 0.02);
}

}  // namespace
