// The vector environment (Bullet + plugin host) against closed forms: hover,
// free fall, the recoil impulse (on and off the step grid, level and yawed
// 90°), a constant body torque. Test-only plugins: controller "hover_hold"
// (all rotors at Ω_h = sqrt(m g / 4 c_f), or a level yaw hold), policy
// "zero", disturbance "constant"; first-party: "recoil_impulse", "none".
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <string>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::EpisodeEnd;
using recoil::Scenario;
using recoil::VecEnv;

constexpr double kMass = 3.1;
constexpr double kImpulse = 1000.0 * 0.01;  // 1000 N × 10 ms

// A quiet scenario: no randomisation, no shot, nothing that ends the episode early.
std::string base_scenario(const std::string& extra_sections, int envs = 2, int substeps = 1) {
  return "[scenario]\nenvs = " + std::to_string(envs) + "\nthreads = 1\n" +
         "[timing]\npolicy_dt_s = 0.01\nphysics_substeps = " + std::to_string(substeps) +
         "\nepisode_steps = 5000\n"
         "[reward]\nmax_error_m = 1000.0\n"
         "[trigger]\nplugin = \"none\"\n"
         "[policy]\nplugin = \"zero\"\n" +
         extra_sections;
}

Scenario scenario(const std::string& text) { return recoil::parse_scenario(text, "vec_env_physics.toml"); }

Eigen::Vector3d position(const VecEnv& env, uint32_t e) {
  const double* p = &env.buffers().position_m[3 * e];
  return {p[0], p[1], p[2]};
}
Eigen::Vector3d velocity(const VecEnv& env, uint32_t e) {
  const double* v = &env.buffers().velocity_m_s[3 * e];
  return {v[0], v[1], v[2]};
}

void step(VecEnv& env) {
  env.act();
  env.step();
  ASSERT_TRUE(env.ended_episodes().empty()) << "an episode ended: " << recoil::episode_end_name(env.ended_episodes()[0].end);
}

TEST(VecEnvPhysics, HoverAtOmegaHStaysWithin1mmFor10s) {
  for (int substeps : {1, 4}) {
    auto registry = recoil::test::registry();
    VecEnv env(scenario(base_scenario("[disturbance]\nplugin = \"none\"\n[controller]\nplugin = \"hover_hold\"\n",
                                      2, substeps)),
               registry);
    env.reset_all();
    double drift = 0, speed = 0;
    for (int n = 0; n < 1000; ++n) {  // 10 s at 100 Hz
      step(env);
      for (uint32_t e = 0; e < env.num_envs(); ++e) {
        drift = std::max(drift, position(env, e).norm());
        speed = std::max(speed, velocity(env, e).norm());
      }
    }
    EXPECT_NEAR(env.buffers().time_s[0], 10.0, 1e-12);
    const double omega_h = std::sqrt(kMass * 9.81 / (4 * 2.5e-5));
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(env.buffers().rotor_speed_rad_s[r], omega_h, 1e-9);
    std::printf("[ measured ] VecEnv hover at Omega_h = %.3f rad/s, %d substeps: max drift %.3g m, max speed %.3g m/s over 10 s\n",
                omega_h, substeps, drift, speed);
    EXPECT_LT(drift, 1e-3);
  }
}

TEST(VecEnvPhysics, RotorsOffFallLikeSemiImplicitEuler) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario(base_scenario("[disturbance]\nplugin = \"none\"\n"
                                    "[controller]\nplugin = \"hover_hold\"\n[controller.config]\nspeed_scale = 0.0\n")),
             registry);
  env.reset_all();
  constexpr double g = 9.81, dt = 0.01;
  for (int n = 1; n <= 200; ++n) {
    step(env);
    const double t = n * dt;
    ASSERT_NEAR(position(env, 0).z(), -g * dt * dt * n * (n + 1) / 2.0, 1e-9);
    ASSERT_LE(std::abs(position(env, 0).z() + g * t * t / 2), g * t * dt / 2 * (1 + 1e-9));
  }
}

// The recoil_impulse disturbance with a fixed 1000 N, 10 ms rectangular shot
// along body −x, landing at shot_time_s (fire 0.5 s earlier, no jitter).
std::string impulse_sections(double shot_time_s, const std::string& controller_config = "") {
  char shot[256];
  std::snprintf(shot, sizeof shot,
                "[shot]\nenabled = true\nfire_time_min_s = %.17g\nfire_time_max_s = %.17g\nlead_time_s = 0.5\n"
                "jitter_s = 0.0\n",
                shot_time_s - 0.5, shot_time_s - 0.5);
  return std::string(shot) +
         "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\n"
         "peak_force_min_n = -1000.0\npeak_force_max_n = -1000.0\nduration_s = 0.01\nduration_jitter = 0.0\n"
         "profile = \"rectangular\"\nshots = 1\n"
         "[controller]\nplugin = \"hover_hold\"\n" +
         (controller_config.empty() ? "" : "[controller.config]\n" + controller_config);
}

struct ShotResult {
  Eigen::Vector3d dv;              // velocity change over a window around the shot
  std::vector<double> step_force;  // mean body-x force of each policy step in the window
};

// Steps to `before_s`, then through the shot to `after_s`.
ShotResult fly_through_shot(VecEnv& env, double before_s, double after_s) {
  env.reset_all();
  while (env.buffers().time_s[0] < before_s - 1e-9) step(env);
  const Eigen::Vector3d v0 = velocity(env, 0);
  ShotResult r;
  while (env.buffers().time_s[0] < after_s - 1e-9) {
    step(env);
    r.step_force.push_back(env.buffers().step_force_body_n[0]);
  }
  r.dv = velocity(env, 0) - v0;
  return r;
}

TEST(VecEnvPhysics, ShotOf1000NFor10msOnLevelAirframeChangesVelocityByJOverM) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario(base_scenario(impulse_sections(1.5))), registry);
  const ShotResult r = fly_through_shot(env, 1.4, 1.7);
  const double expected = -kImpulse / kMass;  // -3.2258 m/s along body x = world x
  const double error = std::abs(r.dv.x() - expected) / std::abs(expected);
  std::printf("[ measured ] level shot: dv = (%.9f, %.3g, %.3g) m/s, J/m = %.9f, relative error %.3g\n", r.dv.x(),
              r.dv.y(), r.dv.z(), expected, error);
  EXPECT_LT(error, 0.005);
  EXPECT_LT(std::abs(r.dv.y()), 1e-9);
  EXPECT_LT(std::abs(r.dv.z()), 1e-9);
  // On the grid: the whole shot falls in one policy step.
  int kicked = 0;
  for (double f : r.step_force)
    if (f != 0.0) {
      ++kicked;
      EXPECT_NEAR(f, -1000.0, 1e-9);
    }
  EXPECT_EQ(kicked, 1);
}

TEST(VecEnvPhysics, ShotOnAirframeYawed90DegreesPushesAlongWorldY) {
  auto registry = recoil::test::registry();
  // The fixture controller turns the level airframe to yaw +90° (body x =
  // world y) before the shot at 4 s, holding thrust = weight.
  VecEnv env(scenario(base_scenario(impulse_sections(4.0, "hold_yaw = true\nyaw_target_deg = 90.0\n"))), registry);
  env.reset_all();
  while (env.buffers().time_s[0] < 3.9 - 1e-9) step(env);
  const double* q = &env.buffers().attitude_wxyz[0];
  const double yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
  ASSERT_NEAR(yaw, M_PI / 2, 1e-4) << "the fixture did not settle at 90°";
  ASSERT_LT(position(env, 0).norm(), 1e-6) << "yawing must not move the airframe";
  const Eigen::Vector3d v0 = velocity(env, 0);
  while (env.buffers().time_s[0] < 4.2 - 1e-9) step(env);
  const Eigen::Vector3d dv = velocity(env, 0) - v0;
  const double expected = -kImpulse / kMass;  // along body x = world +y
  std::printf("[ measured ] yawed 90 deg: dv = (%.3g, %.9f, %.3g) m/s, relative error %.3g\n", dv.x(), dv.y(), dv.z(),
              std::abs(dv.y() - expected) / std::abs(expected));
  EXPECT_NEAR(dv.y(), expected, 0.005 * std::abs(expected));
  EXPECT_LT(std::abs(dv.x()), 0.005 * std::abs(expected));
  EXPECT_LT(std::abs(dv.z()), 1e-6);
}

TEST(VecEnvPhysics, ShotStartingOffTheStepGridStillDeliversTheFullImpulse) {
  struct Case {
    double shot_time_s;
    int substeps;
  };
  for (const Case c : {Case{1.505, 1}, Case{1.5037, 1}, Case{1.5037, 3}, Case{1.50001, 7}}) {
    auto registry = recoil::test::registry();
    VecEnv env(scenario(base_scenario(impulse_sections(c.shot_time_s), 2, c.substeps)), registry);
    const ShotResult r = fly_through_shot(env, 1.4, 1.7);
    const double expected = -kImpulse / kMass;
    const double error = std::abs(r.dv.x() - expected) / std::abs(expected);
    std::printf("[ measured ] off-grid shot at %.5f s, %d substeps: dv_x = %.12f, relative error %.3g\n",
                c.shot_time_s, c.substeps, r.dv.x(), error);
    EXPECT_LT(error, 1e-9) << "shot at " << c.shot_time_s << ", " << c.substeps << " substeps";
    // It straddles two policy steps; their mean forces add up to the impulse.
    double impulse = 0;
    int kicked = 0;
    for (double f : r.step_force) {
      impulse += f * 0.01;
      kicked += f != 0.0;
    }
    EXPECT_EQ(kicked, 2);
    EXPECT_NEAR(impulse, -kImpulse, 1e-9);
  }
  // 1.505 s: exactly half of the shot in each step.
  auto registry = recoil::test::registry();
  VecEnv env(scenario(base_scenario(impulse_sections(1.505))), registry);
  const ShotResult r = fly_through_shot(env, 1.4, 1.7);
  std::vector<double> kicked;
  for (double f : r.step_force)
    if (f != 0.0) kicked.push_back(f);
  ASSERT_EQ(kicked.size(), 2u);
  EXPECT_NEAR(kicked[0], -500.0, 1e-6);
  EXPECT_NEAR(kicked[1], -500.0, 1e-6);
}

TEST(VecEnvPhysics, ConstantBodyTorqueAboutXGivesOmegaXEqualsTauTOverIxx) {
  auto registry = recoil::test::registry();
  VecEnv env(scenario(base_scenario("[disturbance]\nplugin = \"constant\"\n[disturbance.config]\ntorque_x_nm = 0.2\n"
                                    "[controller]\nplugin = \"hover_hold\"\n",
                                    1, 2)),
             registry);
  env.reset_all();
  for (int n = 1; n <= 100; ++n) {  // 1 s: 5.1 rad/s, 2.6 rad of roll
    step(env);
    const double t = n * 0.01;
    const double* w = &env.buffers().body_rate_rad_s[0];
    ASSERT_NEAR(w[0], 0.2 * t / 0.039, 1e-9) << "t = " << t;
    ASSERT_NEAR(w[1], 0.0, 1e-12);
    ASSERT_NEAR(w[2], 0.0, 1e-12);
  }
}

TEST(VecEnvPhysics, BodyFrameForceIsRotatedIntoTheWorld) {
  // A level airframe, a constant body-y force: world y acceleration F/m.
  auto registry = recoil::test::registry();
  VecEnv env(scenario(base_scenario("[disturbance]\nplugin = \"constant\"\n[disturbance.config]\nforce_y_n = 6.2\n"
                                    "[controller]\nplugin = \"hover_hold\"\n",
                                    1)),
             registry);
  env.reset_all();
  for (int n = 0; n < 100; ++n) step(env);
  EXPECT_NEAR(velocity(env, 0).y(), 6.2 / kMass * 1.0, 1e-9);
  EXPECT_NEAR(velocity(env, 0).x(), 0.0, 1e-12);
  EXPECT_NEAR(velocity(env, 0).z(), 0.0, 1e-9);
}

}  // namespace
