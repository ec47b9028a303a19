// The mixer of docs/model.md §1, both directions, and the hover point: the X
// quadrotor's closed form, and the general allocation for "quad_plus",
// "hex_x" and degenerate geometries against matrices worked out by hand.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "recoil/core/airframe_params.hpp"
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
  EXPECT_NEAR(a.max_thrust_n(), 64.0, 1e-12);       // 4 rotors × 2.5e-5 × 800²
  EXPECT_NEAR(a.weight_n(), 3.1 * 9.81, 1e-12);     // 30.411 N
}

// --- the general mixer ----------------------------------------------------------

std::array<double, 4> wrench_vector(const recoil::Wrench& w) { return {w.thrust_n, w.torque_nm[0], w.torque_nm[1], w.torque_nm[2]}; }

recoil::Mixer layout_mixer(const std::string& name, double d = kD) {
  std::vector<double> position, spin;
  EXPECT_TRUE(recoil::named_rotor_layout(name, d, position, spin)) << name;
  return recoil::Mixer(position.data(), spin.data(), static_cast<uint32_t>(spin.size()), kCq);
}

TEST(Mixer, QuadXFromItsGeometryIsBitIdenticalToTheClosedForm) {
  const recoil::Mixer closed(kD, kCq);
  const recoil::Mixer general = layout_mixer("quad_x");
  EXPECT_TRUE(general.is_quad_x());
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> thrust(0.0, 16.0), torque(-2.0, 2.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const std::array<double, 4> f{thrust(gen), thrust(gen), thrust(gen), thrust(gen)};
    const auto a = wrench_vector(closed.wrench_from_thrusts(f)), b = wrench_vector(general.wrench_from_thrusts(f.data()));
    for (int k = 0; k < 4; ++k) ASSERT_EQ(a[k], b[k]);  // bit for bit
    const recoil::Wrench w{4 * thrust(gen), {torque(gen), torque(gen), torque(gen)}};
    const auto fa = closed.thrusts_from_wrench(w);
    const recoil::RotorValues fb = general.thrusts_from_wrench_n(w);
    for (int i = 0; i < 4; ++i) ASSERT_EQ(fa[i], fb[i]);
  }
}

TEST(Mixer, QuadPlusMatchesItsHandComputedMatricesBothWays) {
  // Rotors (d,0) +1, (0,d) -1, (-d,0) +1, (0,-d) -1. Forward: τ_x = d (f2 - f4),
  // τ_y = d (f3 - f1), τ_z = c_q (f1 - f2 + f3 - f4). Inverse, by hand:
  //   f1 = T/4 - τ_y/2d + τ_z/4c_q   f2 = T/4 + τ_x/2d - τ_z/4c_q
  //   f3 = T/4 + τ_y/2d + τ_z/4c_q   f4 = T/4 - τ_x/2d - τ_z/4c_q
  const recoil::Mixer mixer = layout_mixer("quad_plus");
  ASSERT_EQ(mixer.rotor_count(), 4u);
  EXPECT_FALSE(mixer.is_quad_x());
  const double forward[4][4] = {{1, 1, 1, 1}, {0, kD, 0, -kD}, {-kD, 0, kD, 0}, {kCq, -kCq, kCq, -kCq}};
  for (int r = 0; r < 4; ++r)
    for (uint32_t i = 0; i < 4; ++i) EXPECT_NEAR(mixer.allocation(r, i), forward[r][i], 1e-15) << r << "," << i;
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> thrust(0.0, 16.0), torque(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const recoil::Wrench w{4 * thrust(gen), {torque(gen), torque(gen), 0.1 * torque(gen)}};
    const double T = w.thrust_n, tx = w.torque_nm[0], ty = w.torque_nm[1], tz = w.torque_nm[2];
    const double want[4] = {T / 4 - ty / (2 * kD) + tz / (4 * kCq), T / 4 + tx / (2 * kD) - tz / (4 * kCq),
                            T / 4 + ty / (2 * kD) + tz / (4 * kCq), T / 4 - tx / (2 * kD) - tz / (4 * kCq)};
    const recoil::RotorValues f = mixer.thrusts_from_wrench_n(w);
    for (int i = 0; i < 4; ++i) ASSERT_NEAR(f[i], want[i], 1e-12);
    const auto back = wrench_vector(mixer.wrench_from_thrusts(f.data())), given = wrench_vector(w);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(back[k], given[k], 1e-12);
    // And thrusts -> wrench -> thrusts (4 rotors: B is square, so exactly invertible).
    const std::array<double, 4> g{thrust(gen), thrust(gen), thrust(gen), thrust(gen)};
    const recoil::RotorValues again = mixer.thrusts_from_wrench_n(mixer.wrench_from_thrusts(g.data()));
    for (int i = 0; i < 4; ++i) ASSERT_NEAR(again[i], g[i], 1e-12);
  }
}

TEST(Mixer, HexXMatchesItsHandComputedMatricesBothWays) {
  // Rotor k (0-based) at angle 30° + 60° k, spin +1 on even k. The rows of B
  // are orthogonal with squared norms 6, 3 d², 3 d², 6 c_q², so
  //   f_k = T/6 + τ_x sin θ_k / 3d - τ_y cos θ_k / 3d + s_k τ_z / 6 c_q.
  const recoil::Mixer mixer = layout_mixer("hex_x");
  ASSERT_EQ(mixer.rotor_count(), 6u);
  const double h = std::sqrt(3.0) / 2;
  const double sin_k[6] = {0.5, 1, 0.5, -0.5, -1, -0.5}, cos_k[6] = {h, 0, -h, -h, 0, h};
  const double spin[6] = {1, -1, 1, -1, 1, -1};
  for (uint32_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(mixer.allocation(0, k), 1.0, 1e-15);
    EXPECT_NEAR(mixer.allocation(1, k), kD * sin_k[k], 1e-15) << k;
    EXPECT_NEAR(mixer.allocation(2, k), -kD * cos_k[k], 1e-15) << k;
    EXPECT_NEAR(mixer.allocation(3, k), spin[k] * kCq, 1e-15) << k;
    EXPECT_EQ(mixer.collective_weight(k), 1.0);  // the thrust splits equally
  }
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> thrust(0.0, 60.0), torque(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const recoil::Wrench w{thrust(gen), {torque(gen), torque(gen), 0.1 * torque(gen)}};
    const recoil::RotorValues f = mixer.thrusts_from_wrench_n(w);
    for (uint32_t k = 0; k < 6; ++k) {
      const double want = w.thrust_n / 6 + w.torque_nm[0] * sin_k[k] / (3 * kD) - w.torque_nm[1] * cos_k[k] / (3 * kD) +
                          spin[k] * w.torque_nm[2] / (6 * kCq);
      ASSERT_NEAR(f[k], want, 1e-12) << k;
    }
    const auto back = wrench_vector(mixer.wrench_from_thrusts(f.data())), given = wrench_vector(w);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(back[k], given[k], 1e-12);
  }
  // Thrusts -> wrench -> thrusts gives the least-squares thrusts of the same
  // wrench: equal thrusts come back equal.
  const double equal[6] = {5, 5, 5, 5, 5, 5};
  const recoil::RotorValues again = mixer.thrusts_from_wrench_n(mixer.wrench_from_thrusts(equal));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(again[k], 5.0, 1e-12);
}

TEST(Mixer, DegenerateGeometriesAreRefused) {
  // All rotors on the x axis: no roll torque. All spins alike: no yaw torque apart from thrust.
  const double on_a_line[12] = {0.2, 0, 0, -0.2, 0, 0, 0.1, 0, 0, -0.1, 0, 0};
  const double spins[4] = {1, -1, 1, -1}, same_spins[4] = {1, 1, 1, 1};
  const double quad_x[12] = {0.2, 0.2, 0, -0.2, 0.2, 0, -0.2, -0.2, 0, 0.2, -0.2, 0};
  EXPECT_THROW(recoil::Mixer(on_a_line, spins, 4, kCq), std::invalid_argument);
  EXPECT_THROW(recoil::Mixer(quad_x, same_spins, 4, kCq), std::invalid_argument);
  EXPECT_THROW(recoil::Mixer(quad_x, spins, 3, kCq), std::invalid_argument);
  const double half_spin[4] = {1, -1, 0.5, -1};
  EXPECT_THROW(recoil::Mixer(quad_x, half_spin, 4, kCq), std::invalid_argument);
  EXPECT_NO_THROW(recoil::Mixer(quad_x, spins, 4, kCq));
}

}  // namespace
