// The X mixer of docs/model.md §1, both directions, and the hover point.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "recoil/core/airframe.hpp"
#include "recoil/mixer.hpp"

namespace {

constexpr double kD = 0.28, kCq = 0.02;
const double kD45 = kD * std::cos(M_PI / 4);

// docs/model.md §1, column by column (rotor i's contribution per newton of thrust).
const double kMatrix[4][4] = {
    {1, 1, 1, 1},
    {kD45, kD45, -kD45, -kD45},
    {-kD45, kD45, kD45, -kD45},
    {kCq, -kCq, kCq, -kCq},
};

std::array<double, 4> as_vector(const recoil::Wrench& w) {
  return {w.thrust_n, w.torque_nm[0], w.torque_nm[1], w.torque_nm[2]};
}

TEST(Mixer, ForwardOnUnitRotorThrustsGivesTheColumnsOfTheSpecMatrix) {
  const recoil::Mixer mixer(kD, kCq);
  for (int i = 0; i < 4; ++i) {
    std::array<double, 4> f{0, 0, 0, 0};
    f[i] = 1.0;
    const auto w = as_vector(mixer.wrench_from_thrusts(f));
    for (int row = 0; row < 4; ++row) EXPECT_NEAR(w[row], kMatrix[row][i], 1e-15) << "row " << row << " rotor " << i + 1;
  }
}

TEST(Mixer, TorquesMatchRotorPositionsCrossThrust) {
  // Rotor i at r_i = d45 (±1, ±1, 0) pushing f along body z: τ = r × f ẑ = (y f, −x f, 0).
  const double pos[4][2] = {{kD45, kD45}, {-kD45, kD45}, {-kD45, -kD45}, {kD45, -kD45}};
  const recoil::Mixer mixer(kD, kCq);
  for (int i = 0; i < 4; ++i) {
    std::array<double, 4> f{0, 0, 0, 0};
    f[i] = 2.5;
    const recoil::Wrench w = mixer.wrench_from_thrusts(f);
    EXPECT_NEAR(w.torque_nm[0], pos[i][1] * 2.5, 1e-15);
    EXPECT_NEAR(w.torque_nm[1], -pos[i][0] * 2.5, 1e-15);
    EXPECT_NEAR(w.torque_nm[2], (i % 2 == 0 ? 1 : -1) * kCq * 2.5, 1e-15);  // +c_q f on rotors 1, 3
  }
}

TEST(Mixer, InverseOfForwardIsTheIdentityAndViceVersa) {
  const recoil::Mixer mixer(kD, kCq);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> thrust(0.0, 16.0), torque(-2.0, 2.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const std::array<double, 4> f{thrust(gen), thrust(gen), thrust(gen), thrust(gen)};
    const auto back = mixer.thrusts_from_wrench(mixer.wrench_from_thrusts(f));
    for (int i = 0; i < 4; ++i) ASSERT_NEAR(back[i], f[i], 1e-13);

    recoil::Wrench w;
    w.thrust_n = 4 * thrust(gen);
    w.torque_nm = {torque(gen), torque(gen), 0.1 * torque(gen)};
    const auto again = as_vector(mixer.wrench_from_thrusts(mixer.thrusts_from_wrench(w)));
    const auto want = as_vector(w);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(again[k], want[k], 1e-13);
  }
}

TEST(Mixer, HoverNeedsMgOver4PerRotorThat7Point6NewtonAt551RadPerSecond) {
  const recoil::AirframeParams a;
  const recoil::Mixer mixer = a.mixer();
  recoil::Wrench hover;
  hover.thrust_n = a.mass_kg * a.gravity_m_s2;
  const auto f = mixer.thrusts_from_wrench(hover);
  for (double fi : f) {
    EXPECT_NEAR(fi, 3.1 * 9.81 / 4, 1e-12);
    EXPECT_NEAR(fi, 7.6, 0.01);
  }
  const double omega_h = a.hover_rotor_speed_rad_s();
  EXPECT_NEAR(omega_h, std::sqrt(3.1 * 9.81 / (4 * 2.5e-5)), 1e-9);
  EXPECT_NEAR(omega_h, 551.0, 1.0);  // docs/model.md §1: hover Ω ≈ 551 rad/s
  EXPECT_NEAR(a.thrust_coefficient * omega_h * omega_h, f[0], 1e-12);
  EXPECT_NEAR(a.max_rotor_thrust_n(), 16.0, 1e-12);  // docs/model.md §1: 16 N per rotor
  EXPECT_NEAR(4 * a.max_rotor_thrust_n() / hover.thrust_n, 2.1, 0.01);  // thrust/weight ≈ 2.1
}

}  // namespace
