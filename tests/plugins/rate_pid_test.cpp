// controller "rate_pid": hover, step response against the rigid-body rotation
// J ω̇ = τ − ω × Jω simulated here, saturation priorities and anti-windup.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "plugin_paths.hpp"
#include "quadrotor_model.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::testing::PluginFixture;

std::string rate_pid_library() { return recoil::test::plugin_library("controller", "rate_pid"); }

std::array<double, 4> rotor_speeds(const PluginFixture& fx, uint32_t env = 0) {
  const double* speed = fx.rotor_speed_cmd_rad_s.data() + 4 * env;
  return {speed[0], speed[1], speed[2], speed[3]};
}

void set_command(PluginFixture& fx, double thrust_n, double rate_x, double rate_y, double rate_z, uint32_t env = 0) {
  double* command = fx.command.data() + 4 * env;
  command[0] = thrust_n;
  command[1] = rate_x;
  command[2] = rate_y;
  command[3] = rate_z;
}

TEST(RatePid, CommandZeroAtRestHoversOnFourEqualRotors) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.create();
  fx.reset_all();
  const recoil_setup& s = fx.setup();
  const double hover_rad_s = std::sqrt(s.mass_kg * s.gravity_m_s2 / (4.0 * s.thrust_coefficient));
  for (int step = 0; step < 3; ++step) {
    fx.step(0.01);
    for (double speed : rotor_speeds(fx)) EXPECT_NEAR(speed, hover_rad_s, 1e-9);
  }
}

struct StepResponse {
  double rise_time_s;      // 10 % to 90 %
  double settling_time_s;  // last time outside ±5 %
  double overshoot;        // peak above the target, relative
};

// Closes the loop on the rotation alone: controller at dt_s, rotors ideal,
// J ω̇ = τ − ω × Jω integrated over each step with the rotor speeds held.
StepResponse roll_rate_step_response(double target_rad_s, double dt_s, double duration_s) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.setup().physics_dt_s = dt_s;
  fx.create();
  fx.reset_all();
  const recoil::test::QuadrotorModel model(fx.setup());
  recoil::test::RigidBodyState body;
  set_command(fx, 0.0, target_rad_s, 0.0, 0.0);
  std::vector<double> rate_rad_s;
  const int steps = static_cast<int>(std::lround(duration_s / dt_s));
  for (int k = 0; k < steps; ++k) {
    std::copy(body.body_rate_rad_s.begin(), body.body_rate_rad_s.end(), fx.body_rate_rad_s.begin());
    fx.step(dt_s);
    model.step(body, rotor_speeds(fx), {0, 0, 0}, dt_s);
    rate_rad_s.push_back(body.body_rate_rad_s[0]);  // at time (k + 1) dt
  }
  StepResponse response{};
  const auto first_reaching = [&](double fraction) {
    for (size_t k = 0; k < rate_rad_s.size(); ++k)
      if (rate_rad_s[k] >= fraction * target_rad_s) return (k + 1) * dt_s;
    return std::numeric_limits<double>::infinity();
  };
  response.rise_time_s = first_reaching(0.9) - first_reaching(0.1);
  response.settling_time_s = 0.0;
  for (size_t k = 0; k < rate_rad_s.size(); ++k)
    if (std::abs(rate_rad_s[k] - target_rad_s) > 0.05 * target_rad_s) response.settling_time_s = (k + 2) * dt_s;
  response.overshoot = *std::max_element(rate_rad_s.begin(), rate_rad_s.end()) / target_rad_s - 1.0;
  return response;
}

TEST(RatePid, OneRadPerSecondRollRateStepSettlesFastWithLittleOvershoot) {
  const StepResponse response = roll_rate_step_response(1.0, 0.01, 1.0);
  std::cout << "rate_pid 1 rad/s roll step at dt = 10 ms: rise (10-90 %) " << response.rise_time_s
            << " s, settling (5 %) " << response.settling_time_s << " s, overshoot " << 100.0 * response.overshoot
            << " %\n";
  ::testing::Test::RecordProperty("rise_time_s", std::to_string(response.rise_time_s));
  ::testing::Test::RecordProperty("settling_time_s", std::to_string(response.settling_time_s));
  ::testing::Test::RecordProperty("overshoot", std::to_string(response.overshoot));
  EXPECT_LT(response.settling_time_s, 0.15);
  EXPECT_LT(response.overshoot, 0.10);
  EXPECT_LT(response.rise_time_s, 0.1);
}

TEST(RatePid, StepResponseStaysWellBehavedAtFinerPhysicsSteps) {
  for (double dt_s : {0.005, 0.002, 0.001}) {
    const StepResponse response = roll_rate_step_response(1.0, dt_s, 1.0);
    EXPECT_LT(response.settling_time_s, 0.2) << dt_s;
    EXPECT_LT(response.overshoot, 0.10) << dt_s;
  }
}

TEST(RatePid, RotorsStayInRangeAndKeepTheRollTorqueSignUnderSaturation) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.create();
  const recoil::test::QuadrotorModel model(fx.setup());
  const double max_rotor_speed_rad_s = fx.setup().max_rotor_speed_rad_s;
  for (double thrust_n : {-60.0, -20.0, 0.0, 20.0, 60.0, 200.0}) {
    for (double roll_rate_rad_s : {-100.0, -10.0, 10.0, 100.0}) {
      for (double pitch_rate_rad_s : {-30.0, 0.0, 30.0}) {
        fx.reset_all();
        set_command(fx, thrust_n, roll_rate_rad_s, pitch_rate_rad_s, 5.0);
        fx.step(0.01);
        const std::array<double, 4> speed = rotor_speeds(fx);
        for (double s : speed) {
          EXPECT_GE(s, 0.0);
          EXPECT_LE(s, max_rotor_speed_rad_s);
        }
        const recoil::Wrench delivered = model.wrench(speed);
        EXPECT_GT(delivered.torque_nm[0] * roll_rate_rad_s, 0.0)
            << "thrust " << thrust_n << " roll " << roll_rate_rad_s << " pitch " << pitch_rate_rad_s;
        if (pitch_rate_rad_s != 0.0) {
          EXPECT_GT(delivered.torque_nm[1] * pitch_rate_rad_s, 0.0);
        }
        // Saturation shrinks the roll/pitch torque but keeps its direction
        // (asked: J Kp ω_ref, the same J about x and y).
        EXPECT_NEAR(delivered.torque_nm[0] * pitch_rate_rad_s, delivered.torque_nm[1] * roll_rate_rad_s, 1e-9);
        EXPECT_GE(delivered.torque_nm[2], -1e-12);  // yaw may drop, never reverse
      }
    }
  }
}

TEST(RatePid, YawTorqueIsGivenUpBeforeRollTorqueAndCollective) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.set("ki_xy_per_s2", 0.0);
  fx.set("kd_xy", 0.0);
  fx.create();
  fx.reset_all();
  const recoil_setup& s = fx.setup();
  const recoil::test::QuadrotorModel model(s);
  // 1 rad/s roll asks 25 * 0.039 = 0.975 N m; 50 rad/s yaw far more than the rotors have.
  set_command(fx, 0.0, 1.0, 0.0, 50.0);
  fx.step(0.01);
  const recoil::Wrench delivered = model.wrench(rotor_speeds(fx));
  EXPECT_NEAR(delivered.torque_nm[0], s.inertia_kg_m2[0] * 25.0 * 1.0, 1e-9);
  EXPECT_NEAR(delivered.torque_nm[1], 0.0, 1e-9);
  EXPECT_NEAR(delivered.thrust_n, s.mass_kg * s.gravity_m_s2, 1e-9);
  EXPECT_GT(delivered.torque_nm[2], 0.0);                                     // some yaw, right sign
  EXPECT_LT(delivered.torque_nm[2], s.inertia_kg_m2[2] * 15.0 * 50.0 * 0.5);  // but far less than asked
}

TEST(RatePid, CollectiveIsShiftedToKeepRollTorqueNearFullThrust) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.set("ki_xy_per_s2", 0.0);
  fx.create();
  fx.reset_all();
  const recoil_setup& s = fx.setup();
  const recoil::test::QuadrotorModel model(s);
  const double max_total_thrust_n = 4.0 * s.thrust_coefficient * s.max_rotor_speed_rad_s * s.max_rotor_speed_rad_s;
  set_command(fx, 40.0, 2.0, 0.0, 0.0);  // asks 70.4 N of 64 N, plus roll
  fx.step(0.01);
  const recoil::Wrench delivered = model.wrench(rotor_speeds(fx));
  const double roll_torque_nm = s.inertia_kg_m2[0] * 25.0 * 2.0;
  EXPECT_NEAR(delivered.torque_nm[0], roll_torque_nm, 1e-9);
  // The collective drops just enough for rotors 1 and 2 to reach the maximum.
  const double d45_m = s.arm_length_m * std::sqrt(0.5);
  EXPECT_NEAR(delivered.thrust_n, max_total_thrust_n - roll_torque_nm / d45_m, 1e-9);
}

TEST(RatePid, IntegratorIsBoundedAndFrozenWhileRollIsSaturated) {
  PluginFixture fx(rate_pid_library(), 2);
  fx.create();
  fx.reset_all();
  set_command(fx, 0.0, 0.1, 0.0, 0.0, 0);        // small, sustained error: integrates to its limit
  set_command(fx, 0.0, 100.0, 0.0, 0.0, 1);      // roll saturated from the first step: integrator frozen
  for (int k = 0; k < 1000; ++k) fx.step(0.01);  // the body rate input stays 0
  EXPECT_DOUBLE_EQ(fx.state_of(0)[0], 0.5);      // integral_limit_rad
  EXPECT_EQ(fx.state_of(1)[0], 0.0);
  fx.reset_all();
  for (uint32_t env = 0; env < 2; ++env)
    for (uint32_t k = 0; k < fx.state_doubles_per_env(); ++k) EXPECT_EQ(fx.state_of(env)[k], 0.0);
}

TEST(RatePid, DerivativeActsOnTheMeasuredRateNotOnTheReference) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.set("ki_xy_per_s2", 0.0);
  fx.set("kd_xy", 0.5);
  fx.create();
  fx.reset_all();
  const recoil_setup& s = fx.setup();
  const recoil::test::QuadrotorModel model(s);
  // First step after reset, already rolling: no derivative kick (no previous rate).
  fx.body_rate_rad_s[0] = 0.2;
  fx.step(0.01);
  EXPECT_NEAR(model.wrench(rotor_speeds(fx)).torque_nm[0], s.inertia_kg_m2[0] * 25.0 * -0.2, 1e-9);
  // A jump of the reference alone: P only.
  set_command(fx, 0.0, 1.0, 0.0, 0.0);
  fx.step(0.01);
  EXPECT_NEAR(model.wrench(rotor_speeds(fx)).torque_nm[0], s.inertia_kg_m2[0] * 25.0 * 0.8, 1e-9);
  // A change of the measured rate: P plus -Kd dω/dt.
  fx.body_rate_rad_s[0] = 0.3;
  fx.step(0.01);
  EXPECT_NEAR(model.wrench(rotor_speeds(fx)).torque_nm[0], s.inertia_kg_m2[0] * (25.0 * 0.7 - 0.5 * 0.1 / 0.01), 1e-9);
}

TEST(RatePid, GyroscopicTorqueIsCancelled) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.create();
  fx.reset_all();
  const recoil_setup& s = fx.setup();
  const recoil::test::QuadrotorModel model(s);
  const double omega[3] = {1.0, 0.0, 2.0};
  std::copy(omega, omega + 3, fx.body_rate_rad_s.begin());
  std::copy(omega, omega + 3, fx.command.begin() + 1);  // no error: only ω × Jω remains
  fx.step(0.01);
  const double* j = s.inertia_kg_m2;
  const double expected_y_nm = omega[2] * j[0] * omega[0] - omega[0] * j[2] * omega[2];
  const recoil::Wrench delivered = model.wrench(rotor_speeds(fx));
  EXPECT_NEAR(delivered.torque_nm[0], 0.0, 1e-9);
  EXPECT_NEAR(delivered.torque_nm[1], expected_y_nm, 1e-9);
  EXPECT_NEAR(delivered.torque_nm[2], 0.0, 1e-9);
}

TEST(RatePid, StepsOnDisjointRangesMatchOneStepOverAll) {
  PluginFixture whole(rate_pid_library(), 4);
  PluginFixture split(rate_pid_library(), 4);
  for (PluginFixture* fx : {&whole, &split}) {
    fx->create();
    fx->reset_all();
    for (uint32_t env = 0; env < 4; ++env) {
      set_command(*fx, 2.0 * env, 0.3 * env, -0.2 * env, 0.1, env);
      fx->body_rate_rad_s[3 * env] = 0.05 * env;
    }
  }
  for (int k = 0; k < 3; ++k) {
    whole.step(0.01);
    split.step_range(0, 1, 0.01);
    split.step_range(1, 3, 0.01);
  }
  EXPECT_EQ(whole.rotor_speed_cmd_rad_s, split.rotor_speed_cmd_rad_s);
  EXPECT_EQ(whole.state, split.state);
}

TEST(RatePid, GainTooHighForThePhysicsStepFailsCreateNamingTheKey) {
  PluginFixture fx(rate_pid_library(), 1);
  fx.set("kp_xy_per_s", 150.0);  // 150 /s * 10 ms = 1.5
  try {
    fx.create();
    FAIL() << "create() accepted kp_xy_per_s * dt = 1.5";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'kp_xy_per_s'"), std::string::npos) << e.what();
  }
}

}  // namespace
