// Rotations by a quaternion (w, x, y, z; body to world) for the hot loop.
//
// Each function does the same floating-point operations in the same order as
// Eigen's Quaternion (q * v and toRotationMatrix() of Eigen 3.4), so its
// results are the same to the last bit (rotation_test.cpp checks it); written
// out in scalars because Eigen's mix of scalar stores and two-wide loads of
// the same temporaries stalled store-to-load forwarding in the step (about a
// third of VecEnv::step_chunk's samples in a profile of `recoil bench`).
// The quaternion need not be of unit norm: nothing here normalises it.
#pragma once

namespace recoil {

// out = q * v (the Eigen formula: uv = 2 (q_vec × v); v + w uv + q_vec × uv).
inline void rotate_by_quaternion(const double* q_wxyz, const double* v, double* out) {
  const double w = q_wxyz[0], x = q_wxyz[1], y = q_wxyz[2], z = q_wxyz[3];
  double u0 = y * v[2] - z * v[1];
  double u1 = z * v[0] - x * v[2];
  double u2 = x * v[1] - y * v[0];
  u0 += u0;
  u1 += u1;
  u2 += u2;
  out[0] = (v[0] + w * u0) + (y * u2 - z * u1);
  out[1] = (v[1] + w * u1) + (z * u0 - x * u2);
  out[2] = (v[2] + w * u2) + (x * u1 - y * u0);
}

// Two vectors by the same quaternion: out_a = q * a, out_b = q * b.
inline void rotate_by_quaternion(const double* q_wxyz, const double* a, double* out_a, const double* b, double* out_b) {
  const double q[4] = {q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]};
  rotate_by_quaternion(q, a, out_a);
  rotate_by_quaternion(q, b, out_b);
}

// R (body to world) row-major: r[3 i + j] = R(i, j).
template <typename T>
inline void rotation_matrix_row_major(const double* q_wxyz, T* r) {
  const double w = q_wxyz[0], x = q_wxyz[1], y = q_wxyz[2], z = q_wxyz[3];
  const double tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const double twx = tx * w, twy = ty * w, twz = tz * w;
  const double txx = tx * x, txy = ty * x, txz = tz * x;
  const double tyy = ty * y, tyz = tz * y, tzz = tz * z;
  r[0] = static_cast<T>(1.0 - (tyy + tzz));
  r[1] = static_cast<T>(txy - twz);
  r[2] = static_cast<T>(txz + twy);
  r[3] = static_cast<T>(txy + twz);
  r[4] = static_cast<T>(1.0 - (txx + tzz));
  r[5] = static_cast<T>(tyz - twx);
  r[6] = static_cast<T>(txz - twy);
  r[7] = static_cast<T>(tyz + twx);
  r[8] = static_cast<T>(1.0 - (txx + tyy));
}

}  // namespace recoil
