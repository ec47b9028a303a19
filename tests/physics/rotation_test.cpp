// The hot loop's rotations (recoil/core/rotation.hpp) are Eigen's, bit for bit:
// the step and the observation used Eigen's Quaternion before, and every
// golden result depends on those bits.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

#include <Eigen/Geometry>

#include "recoil/core/rotation.hpp"

namespace {

uint64_t bits(double x) { return std::bit_cast<uint64_t>(x); }
uint32_t bits(float x) { return std::bit_cast<uint32_t>(x); }

TEST(Rotation, QuaternionTimesVectorIsEigensToTheLastBit) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), big(-2000.0, 2000.0);
  for (int k = 0; k < 20000; ++k) {
    // Unit quaternions as the simulation keeps them, and some off unit norm.
    Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
    if (k % 4 != 0) q.normalize();
    const Eigen::Vector3d v(big(rng), big(rng), k % 7 == 0 ? 0.0 : big(rng));
    const Eigen::Vector3d expected = q * v;
    const double q_wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    double got[3];
    recoil::rotate_by_quaternion(q_wxyz, v.data(), got);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(bits(got[i]), bits(expected[i])) << "component " << i << " of case " << k;
  }
}

TEST(Rotation, RowMajorMatrixIsEigensToRotationMatrixToTheLastBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20000; ++k) {
    Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
    if (k % 4 != 0) q.normalize();
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const double q_wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    double r[9];
    float r_float[9];
    recoil::rotation_matrix_row_major(q_wxyz, r);
    recoil::rotation_matrix_row_major(q_wxyz, r_float);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        ASSERT_EQ(bits(r[3 * i + j]), bits(R(i, j))) << "R(" << i << ", " << j << ") of case " << k;
        ASSERT_EQ(bits(r_float[3 * i + j]), bits(static_cast<float>(R(i, j))));
      }
  }
}

TEST(Rotation, AQuarterTurnAboutZTakesXToY) {
  const double s = std::sqrt(0.5);
  const double q_wxyz[4] = {s, 0, 0, s};
  const double x[3] = {1, 0, 0};
  double y[3];
  recoil::rotate_by_quaternion(q_wxyz, x, y);
  EXPECT_NEAR(y[0], 0.0, 1e-15);
  EXPECT_NEAR(y[1], 1.0, 1e-15);
  EXPECT_NEAR(y[2], 0.0, 1e-15);
  double r[9];
  recoil::rotation_matrix_row_major(q_wxyz, r);
  EXPECT_NEAR(r[1], -1.0, 1e-15);  // R(0, 1): body y points along world −x
  EXPECT_NEAR(r[3], 1.0, 1e-15);   // R(1, 0): body x along world y
  EXPECT_NEAR(r[8], 1.0, 1e-15);
}

}  // namespace
