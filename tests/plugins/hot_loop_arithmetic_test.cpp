// The first-party plugins' shortcuts in the hot loop give the same bits as
// the arithmetic they replace: paired divisions and roots against one at a
// time, and the X-quadrotor fast allocation against the mixer's two calls.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "paired_math.hpp"
#include "recoil/mixer.hpp"
#include "thrust_allocation.hpp"

namespace {

using recoil::plugins::DoublePair;

uint64_t bits(double x) { return std::bit_cast<uint64_t>(x); }

// Ordinary values of both signs and many sizes, and the special ones.
std::vector<double> test_values() {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v = {0.0, -0.0, 1.0, -1.0, 3.0, 0.1, 1e-310, -1e-310, 1e300, inf, -inf,
                           std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::max()};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-60, 60);
  for (int i = 0; i < 2000; ++i) v.push_back(std::ldexp(mantissa(rng), exponent(rng)));
  return v;
}

TEST(PairedMath, DivisionsAndRootsInPairsAreTheScalarBits) {
  const std::vector<double> v = test_values();
  for (size_t i = 0; i + 3 < v.size(); i += 2) {
    const DoublePair q = recoil::plugins::divide({v[i], v[i + 1]}, {v[i + 2], v[i + 3]});
    const double first = v[i] / v[i + 2], second = v[i + 1] / v[i + 3];
    if (std::isnan(first)) EXPECT_TRUE(std::isnan(q.first)); else EXPECT_EQ(bits(q.first), bits(first)) << v[i] << " / " << v[i + 2];
    if (std::isnan(second)) EXPECT_TRUE(std::isnan(q.second)); else EXPECT_EQ(bits(q.second), bits(second)) << v[i + 1] << " / " << v[i + 3];
    const DoublePair r = recoil::plugins::square_root({v[i], v[i + 1]});
    for (const auto& [got, x] : {std::pair{r.first, v[i]}, std::pair{r.second, v[i + 1]}}) {
      if (std::isnan(std::sqrt(x))) EXPECT_TRUE(std::isnan(got)) << x;
      else EXPECT_EQ(bits(got), bits(std::sqrt(x))) << "sqrt " << x;
    }
  }
}

// Every width of the array forms (the widest the processor has is what the
// plugins use; the narrower ones run elsewhere), against one at a time, on
// lengths that leave every kind of tail.
TEST(PairedMath, ArrayDivisionsReciprocalsAndRootsAreTheScalarBitsAtEveryWidth) {
  namespace detail = recoil::plugins::paired_math_detail;
  using Form = void (*)(double*, size_t, double);
  struct Width {
    const char* name;
    bool available;
    Form divide, reciprocal, root;
  };
  std::vector<Width> widths = {
      {"pairs", true, [](double* v, size_t n, double d) { detail::divide_from(v, 0, n, d); },
       [](double* v, size_t n, double) { detail::reciprocal_from(v, 0, n); },
       [](double* v, size_t n, double) { detail::square_root_from(v, 0, n); }}};
#if RECOIL_WIDE_DIVIDER
  widths.push_back({"avx2", __builtin_cpu_supports("avx2") != 0, detail::divide_avx2,
                    [](double* v, size_t n, double) { detail::reciprocal_avx2(v, n); },
                    [](double* v, size_t n, double) { detail::square_root_avx2(v, n); }});
  widths.push_back({"avx512", __builtin_cpu_supports("avx512f") != 0, detail::divide_avx512,
                    [](double* v, size_t n, double) { detail::reciprocal_avx512(v, n); },
                    [](double* v, size_t n, double) { detail::square_root_avx512(v, n); }});
#endif
  widths.push_back({"dispatched", true, recoil::plugins::divide_all,
                    [](double* v, size_t n, double) { recoil::plugins::reciprocal_all(v, n); },
                    [](double* v, size_t n, double) { recoil::plugins::square_root_all(v, n); }});
  const std::vector<double> v = test_values();
  int checked = 0;
  for (const Width& width : widths) {
    if (!width.available) continue;
    for (size_t n : {size_t(1), size_t(2), size_t(3), size_t(7), size_t(8), size_t(9), size_t(17), v.size()}) {
      for (double divisor : {3.0, 0.01, -0.0, 1e-310}) {
        std::vector<double> got(v.begin(), v.begin() + n);
        width.divide(got.data(), n, divisor);
        for (size_t i = 0; i < n; ++i) {
          const double want = v[i] / divisor;
          if (std::isnan(want)) ASSERT_TRUE(std::isnan(got[i])) << width.name;
          else ASSERT_EQ(bits(got[i]), bits(want)) << width.name << ": " << v[i] << " / " << divisor;
        }
      }
      std::vector<double> reciprocal(v.begin(), v.begin() + n), root(v.begin(), v.begin() + n);
      width.reciprocal(reciprocal.data(), n, 0.0);
      width.root(root.data(), n, 0.0);
      for (size_t i = 0; i < n; ++i) {
        const double want_reciprocal = 1.0 / v[i], want_root = std::sqrt(v[i]);
        if (std::isnan(want_reciprocal)) ASSERT_TRUE(std::isnan(reciprocal[i])) << width.name;
        else ASSERT_EQ(bits(reciprocal[i]), bits(want_reciprocal)) << width.name << ": 1 / " << v[i];
        if (std::isnan(want_root)) ASSERT_TRUE(std::isnan(root[i])) << width.name;
        else ASSERT_EQ(bits(root[i]), bits(want_root)) << width.name << ": sqrt " << v[i];
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 16);  // the pairs and the dispatched form at least
}

// The allocation as it was computed before the fast path existed: the mixer's
// exact inverse of {0, {τx, τy, 0}} and of {0, {0, 0, τz}}, then c + rp + yaw.
void reference_thrusts(const recoil::Mixer& mixer, const recoil::Wrench& w, double* f) {
  double roll_pitch_n[4], yaw_n[4];
  mixer.thrusts_from_wrench(recoil::Wrench{0.0, {w.torque_nm[0], w.torque_nm[1], 0.0}}, roll_pitch_n);
  mixer.thrusts_from_wrench(recoil::Wrench{0.0, {0.0, 0.0, w.torque_nm[2]}}, yaw_n);
  for (int i = 0; i < 4; ++i) f[i] = w.thrust_n / 4 + roll_pitch_n[i] + yaw_n[i];
}

void expect_fast_path_is_the_mixers(const recoil::Mixer& mixer);

TEST(QuadXAllocation, TheFastPathGivesTheMixersThrustsBitForBitAndFitsOnlyInRange) {
  // The X quadrotor both ways: by arm length, and from its rotor list (SPEC
  // airframe: d = 0.28 m, c_q = 0.02 m).
  const double d45 = 0.28 * std::sqrt(0.5);
  const double position_m[12] = {d45, d45, 0, -d45, d45, 0, -d45, -d45, 0, d45, -d45, 0};
  const double spin[4] = {1, -1, 1, -1};
  for (const recoil::Mixer& mixer : {recoil::Mixer(0.28, 0.02), recoil::Mixer(position_m, spin, 4, 0.02)})
    expect_fast_path_is_the_mixers(mixer);
}

void expect_fast_path_is_the_mixers(const recoil::Mixer& mixer) {
  ASSERT_TRUE(mixer.is_quad_x());
  const double max_rotor_thrust_n = 16.0;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> thrust(-10.0, 80.0), torque(-4.0, 4.0);
  int fitted = 0, refused = 0;
  for (int k = 0; k < 20000; ++k) {
    recoil::Wrench w{thrust(rng), {torque(rng), torque(rng), 0.1 * torque(rng)}};
    if (k % 10 == 0)  // zero torques of either sign (a level hover at rest commands them), in every combination
      for (int axis = 0; axis < 3; ++axis)
        if ((k / 10) % 4 != axis) w.torque_nm[axis] = ((k / 40) >> axis) & 1 ? -0.0 : 0.0;
    if (k % 50 == 0) w.thrust_n = (k % 100 == 0) ? 0.0 : -0.0;  // where a zero's sign reaches the thrusts
    double fast[4], reference[4];
    const bool fits = recoil::plugins::quad_x_thrusts_fit(mixer, w, max_rotor_thrust_n, fast);
    reference_thrusts(mixer, w, reference);
    bool in_range = true;
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(bits(fast[i]), bits(reference[i])) << "rotor " << i << " of wrench " << k;
      in_range = in_range && reference[i] >= 0.0 && reference[i] <= max_rotor_thrust_n;
    }
    EXPECT_EQ(fits, in_range) << k;
    (fits ? fitted : refused) += 1;
    // Where it fits, the whole allocation is the wrench as commanded.
    if (fits) {
      const recoil::plugins::ThrustAllocation a = recoil::plugins::allocate_rotor_thrusts(mixer, w, max_rotor_thrust_n);
      for (int i = 0; i < 4; ++i) EXPECT_EQ(bits(a.rotor_thrust_n[i]), bits(fast[i]));
      EXPECT_EQ(a.yaw_torque_fraction, 1.0);
      EXPECT_FALSE(a.roll_pitch_reduced);
    }
  }
  EXPECT_GT(fitted, 1000);  // both branches were taken
  EXPECT_GT(refused, 1000);
}

}  // namespace
