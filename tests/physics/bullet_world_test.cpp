// BulletWorld against closed-form rigid-body results.
//
// Bullet integrates a floating base with semi-implicit (symplectic) Euler:
// v_{n+1} = v_n + a_n dt, then x_{n+1} = x_n + v_{n+1} dt. For a constant
// acceleration that gives x_n = a dt² n(n+1)/2 exactly, which differs from
// the continuous a t²/2 by a t dt / 2: both facts are checked.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <vector>

#include "recoil/core/airframe_params.hpp"
#include "recoil/core/bullet_world.hpp"

namespace {

using recoil::BulletWorld;
using recoil::RigidBodyState;

const recoil::AirframeParams kAirframe;  // docs/model.md §1: 3.1 kg, J = diag(0.039, 0.039, 0.061)
constexpr double kG = 9.81;

Eigen::Quaterniond attitude(const RigidBodyState& s) {
  return Eigen::Quaterniond(s.attitude_wxyz[0], s.attitude_wxyz[1], s.attitude_wxyz[2], s.attitude_wxyz[3]);
}
Eigen::Vector3d vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }
Eigen::Vector3d inertia() { return vec(kAirframe.inertia_kg_m2); }

TEST(BulletWorld, SetStateReadsBackTheSameStateIncludingBodyRatesInTheBodyFrame) {
  BulletWorld world(2, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  RigidBodyState s;
  s.position_m = {1, -2, 3};
  s.velocity_m_s = {0.5, 0.25, -4};
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  s.attitude_wxyz = {q.w(), q.x(), q.y(), q.z()};
  s.body_rate_rad_s = {0.3, -1.2, 2.0};
  world.set_state(1, s);
  const RigidBodyState r = world.state(1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.position_m[k], s.position_m[k], 1e-15);
    EXPECT_NEAR(r.velocity_m_s[k], s.velocity_m_s[k], 1e-15);
    EXPECT_NEAR(r.body_rate_rad_s[k], s.body_rate_rad_s[k], 1e-14);
  }
  EXPECT_NEAR(std::abs(attitude(r).dot(q)), 1.0, 1e-15);  // q and -q are the same attitude
  // Body 0 is untouched: at rest at the origin.
  const RigidBodyState other = world.state(0);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(other.position_m[k], 0.0);
}

TEST(BulletWorld, FreeFallIsSemiImplicitEulerExactlyAndWithinGtDtOver2OfMinusGtSquaredOver2) {
  constexpr double dt = 0.01;
  constexpr int steps = 300;  // 3 s, 44 m
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  world.set_state(0, RigidBodyState{});
  double worst_discrete = 0;
  for (int n = 1; n <= steps; ++n) {
    world.step(dt);
    const RigidBodyState s = world.state(0);
    const double t = n * dt;
    const double discrete = -kG * dt * dt * n * (n + 1) / 2.0;
    const double closed_form = -kG * t * t / 2.0;
    worst_discrete = std::max(worst_discrete, std::abs(s.position_m[2] - discrete));
    ASSERT_NEAR(s.position_m[2], discrete, 1e-9) << "step " << n;
    ASSERT_NEAR(s.velocity_m_s[2], -kG * t, 1e-11) << "step " << n;
    ASSERT_LE(std::abs(s.position_m[2] - closed_form), kG * t * dt / 2.0 * (1 + 1e-9)) << "step " << n;
    ASSERT_EQ(s.position_m[0], 0.0);
    ASSERT_EQ(s.position_m[1], 0.0);
  }
  std::printf("[ measured ] free fall: |z_n - (-g dt^2 n(n+1)/2)| <= %.3g m over %d steps\n", worst_discrete, steps);
}

TEST(BulletWorld, FreeFallIsNotClampedAt100MetresPerSecond) {
  // btMultiBody clamps base speed to 100 by default (a Bullet trap).
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  world.set_state(0, RigidBodyState{});
  for (int n = 0; n < 1500; ++n) world.step(0.01);  // 15 s: 147 m/s
  EXPECT_NEAR(world.state(0).velocity_m_s[2], -kG * 15.0, 1e-9);
}

TEST(BulletWorld, StepUsesTheGivenDtWithoutHiddenSubsteps) {
  // stepSimulation(dt) with default arguments would substep at 1/60 s and
  // interpolate: a 1 ms step must advance exactly 1 ms.
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, 0.0);
  RigidBodyState s;
  s.velocity_m_s = {2.0, 0, 0};
  world.set_state(0, s);
  world.step(0.001);
  EXPECT_NEAR(world.state(0).position_m[0], 0.002, 1e-15);
}

TEST(BulletWorld, HoverWithThrustEqualToWeightStaysPut) {
  constexpr double dt = 0.01;
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  world.set_state(0, RigidBodyState{});
  double drift = 0;
  for (int n = 0; n < 1000; ++n) {  // 10 s
    world.apply(0, {0, 0, kAirframe.mass_kg * kG}, {0, 0, 0});
    world.step(dt);
    drift = std::max(drift, vec(world.state(0).position_m).norm());
  }
  std::printf("[ measured ] BulletWorld hover (F = m g): max drift %.3g m over 10 s\n", drift);
  EXPECT_LT(drift, 1e-3);
}

TEST(BulletWorld, ForcesAreClearedAfterEveryStep) {
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, 0.0);
  world.set_state(0, RigidBodyState{});
  world.apply(0, {31.0, 0, 0}, {0, 0, 0});  // 10 m/s² for one step
  world.step(0.01);
  world.step(0.01);  // no force: constant velocity
  EXPECT_NEAR(world.state(0).velocity_m_s[0], 0.1, 1e-15);
}

TEST(BulletWorld, ImpulseOf1000NFor10msChangesVelocityByJOverM) {
  constexpr double dt = 0.001;
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  world.set_state(0, RigidBodyState{});
  for (int n = 0; n < 10; ++n) {
    world.apply(0, {1000.0, 0, kAirframe.mass_kg * kG}, {0, 0, 0});
    world.step(dt);
  }
  const RigidBodyState s = world.state(0);
  EXPECT_NEAR(s.velocity_m_s[0], 10.0 / kAirframe.mass_kg, 1e-12);
  EXPECT_NEAR(s.velocity_m_s[2], 0.0, 1e-12);
}

TEST(BulletWorld, ConstantBodyTorqueAboutXGivesOmegaXEqualsTauTOverIxx) {
  constexpr double dt = 0.001, tau = 0.5;
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, 0.0);
  world.set_state(0, RigidBodyState{});
  double angle = 0;  // semi-implicit: angle_n = alpha dt² n(n+1)/2
  for (int n = 1; n <= 1000; ++n) {
    // Rotation about x keeps body x = world x, so the world torque is the body torque.
    world.apply(0, {0, 0, 0}, {tau, 0, 0});
    world.step(dt);
    const RigidBodyState s = world.state(0);
    const double t = n * dt;
    ASSERT_NEAR(s.body_rate_rad_s[0], tau * t / kAirframe.inertia_kg_m2[0], 1e-9 * tau * t / kAirframe.inertia_kg_m2[0]);
    ASSERT_NEAR(s.body_rate_rad_s[1], 0.0, 1e-12);
    ASSERT_NEAR(s.body_rate_rad_s[2], 0.0, 1e-12);
    angle = 2.0 * std::atan2(s.attitude_wxyz[1], s.attitude_wxyz[0]);
  }
  const double alpha = tau / kAirframe.inertia_kg_m2[0];
  // 1 s at 12.8 rad/s²: 6.4 rad in closed form; semi-implicit Euler adds alpha t dt / 2.
  const double expected = alpha * 1e-6 * 1000.0 * 1001.0 / 2.0;
  EXPECT_NEAR(std::remainder(angle - expected, 2 * M_PI), 0.0, 1e-6);
}

// Torque-free rotation of the axisymmetric airframe, ω0 off-axis.
struct TumbleDrift {
  double momentum;  // max over the run of |L(t) - L(0)| / |L(0)|, L = R J ω in the world frame
  double energy;    // max of |E(t) - E(0)| / E(0), E = ½ ωᵀ J ω
};

TumbleDrift tumble(double dt, double duration_s) {
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, 0.0);
  RigidBodyState s;
  s.body_rate_rad_s = {1.0, 0.2, 3.0};
  world.set_state(0, s);
  const Eigen::Vector3d J = inertia();
  auto momentum = [&](const RigidBodyState& st) {
    return Eigen::Vector3d(attitude(st) * J.cwiseProduct(vec(st.body_rate_rad_s)));
  };
  auto energy = [&](const RigidBodyState& st) {
    const Eigen::Vector3d w = vec(st.body_rate_rad_s);
    return 0.5 * w.dot(J.cwiseProduct(w));
  };
  const Eigen::Vector3d L0 = momentum(world.state(0));
  const double E0 = energy(world.state(0));
  TumbleDrift drift{0, 0};
  const int steps = static_cast<int>(std::lround(duration_s / dt));
  for (int n = 0; n < steps; ++n) {
    world.step(dt);
    const RigidBodyState st = world.state(0);
    drift.momentum = std::max(drift.momentum, (momentum(st) - L0).norm() / L0.norm());
    drift.energy = std::max(drift.energy, std::abs(energy(st) - E0) / E0);
  }
  return drift;
}

TEST(BulletWorld, TorqueFreeTumblingConservesWorldAngularMomentumAndEnergy) {
  // Error budget, from the integrator: per step Bullet updates ω with an
  // explicit gyroscopic term, which for Ixx = Iyy rotates (ω_x, ω_y) at
  // λ = (Izz − Ixx) ω_z / Ixx = 1.69 rad/s and scales its length by
  // sqrt(1 + (λ dt)²). Over N steps: (1 + (λ dt)²)^(N/2) ≈ 1 + N (λ dt)² / 2
  // = 1.43 % on the transverse rate at dt = 1 ms, 10 s. The transverse part
  // holds 6.9 % of E and 4.5 % of |L|², so the expected drifts are ~0.2 % on E
  // and ~0.06 % on |L| (plus the attitude integration's share on L's
  // direction). The bounds are those budgets with a 2x margin (measured:
  // 0.08 % and 0.20 %). Measured failure modes, far outside: Bullet's default
  // damping 0.04 loses 89 % of E in 10 s; without the gyroscopic term E stays
  // exact but L precesses, so both quantities must be checked.
  const TumbleDrift d1 = tumble(1e-3, 10.0);
  std::printf("[ measured ] tumbling 10 s at dt = 1 ms: |dL|/|L| = %.3g, |dE|/E = %.3g\n", d1.momentum, d1.energy);
  EXPECT_LT(d1.momentum, 2e-3);
  EXPECT_LT(d1.energy, 4e-3);
}

TEST(BulletWorld, TumblingDriftIsFirstOrderInDt) {
  // The drift must be integration error, not physics: halving dt halves it.
  const TumbleDrift coarse = tumble(2e-3, 10.0);
  const TumbleDrift fine = tumble(1e-3, 10.0);
  std::printf("[ measured ] tumbling drift ratio dt 2 ms / 1 ms: L %.3f, E %.3f\n", coarse.momentum / fine.momentum,
              coarse.energy / fine.energy);
  EXPECT_NEAR(coarse.energy / fine.energy, 2.0, 0.3);
  EXPECT_NEAR(coarse.momentum / fine.momentum, 2.0, 0.3);
}

TEST(BulletWorld, SpinAboutAPrincipalAxisIsSteady) {
  // ω along body z: ω × Jω = 0, so ω stays exactly constant.
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, 0.0);
  RigidBodyState s;
  s.body_rate_rad_s = {0, 0, 5.0};
  world.set_state(0, s);
  for (int n = 0; n < 1000; ++n) world.step(0.001);
  const RigidBodyState r = world.state(0);
  EXPECT_NEAR(r.body_rate_rad_s[2], 5.0, 1e-12);
  EXPECT_NEAR(r.body_rate_rad_s[0], 0.0, 1e-12);
  EXPECT_NEAR(r.body_rate_rad_s[1], 0.0, 1e-12);
  const double yaw = 2.0 * std::atan2(r.attitude_wxyz[3], r.attitude_wxyz[0]);
  EXPECT_NEAR(std::remainder(yaw - 5.0, 2 * M_PI), 0.0, 1e-6);
}

// A tumbling body pushed by changing forces and torques, for `steps` steps of 1 ms.
void drive(BulletWorld& world, int body, int first_step, int steps) {
  for (int n = first_step; n < first_step + steps; ++n) {
    world.apply(body, {3.0 * std::sin(0.1 * n), -2.0, 30.0 + std::cos(0.07 * n)},
                {0.02 * std::cos(0.3 * n), 0.05, -0.01 * std::sin(0.2 * n)});
    world.step(0.001);
  }
}

std::vector<double> saved(const BulletWorld& world, int body) {
  std::vector<double> out(BulletWorld::kBodyStateDoubles);
  world.save_body(body, out.data());
  return out;
}

TEST(BulletWorld, SavedBodyLoadedIntoAnotherWorldContinuesBitIdentically) {
  BulletWorld original(2, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  RigidBodyState s;
  s.velocity_m_s = {0.3, -0.2, 0.1};
  s.body_rate_rad_s = {1.1, -2.3, 0.7};  // off the principal axes: the gyroscopic term acts
  original.set_state(1, s);
  drive(original, 1, 0, 500);
  const std::vector<double> at_500 = saved(original, 1);

  // The target has a past of its own, and the body sits at another index.
  BulletWorld target(3, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  RigidBodyState other;
  other.body_rate_rad_s = {-4, 2, 1};
  target.set_state(0, other);
  drive(target, 0, 100, 37);
  target.load_body(0, at_500.data());
  EXPECT_EQ(saved(target, 0), at_500);

  drive(original, 1, 500, 2000);
  drive(target, 0, 500, 2000);
  EXPECT_EQ(saved(target, 0), saved(original, 1)) << "every stored value, bit for bit";
  const RigidBodyState a = original.state(1), b = target.state(0);
  EXPECT_EQ(a.position_m, b.position_m);
  EXPECT_EQ(a.velocity_m_s, b.velocity_m_s);
  EXPECT_EQ(a.attitude_wxyz, b.attitude_wxyz);
  EXPECT_EQ(a.body_rate_rad_s, b.body_rate_rad_s);
}

TEST(BulletWorld, SavedBodyHoldsBulletsOwnWorldToBodyQuaternionAndWorldFrameRates) {
  // The layout of save_body against what set_state puts in: position, the
  // stored world-to-body rotation (the inverse of the attitude), and the
  // world-frame angular velocity before the linear one.
  BulletWorld world(1, kAirframe.mass_kg, kAirframe.inertia_kg_m2, kG);
  RigidBodyState s;
  s.position_m = {1, 2, 3};
  s.velocity_m_s = {4, 5, 6};
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // yaw 90°
  s.attitude_wxyz = {q.w(), q.x(), q.y(), q.z()};
  s.body_rate_rad_s = {1, 0, 0};  // about body x = world y after the yaw
  world.set_state(0, s);
  const std::vector<double> v = saved(world, 0);
  EXPECT_EQ((std::vector<double>(v.begin(), v.begin() + 3)), (std::vector<double>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(v[5], -q.z());  // x, y, z, w of the inverse
  EXPECT_DOUBLE_EQ(v[6], q.w());
  EXPECT_EQ((std::vector<double>(v.begin() + 7, v.begin() + 10)), (std::vector<double>{1, 2, 3}));  // interpolated copy
  EXPECT_NEAR(v[14], 0.0, 1e-15);  // ω world x
  EXPECT_NEAR(v[15], 1.0, 1e-15);  // ω world y
  EXPECT_NEAR(v[16], 0.0, 1e-15);
  EXPECT_EQ((std::vector<double>(v.begin() + 17, v.begin() + 20)), (std::vector<double>{4, 5, 6}));
}

}  // namespace
