// The rotor mixer of docs/model.md §1 for any rotor geometry, header-only so
// that plugins (rate controllers) and the host use the same numbers.
//
// Rotor i at (x_i, y_i, z_i) (body frame) pushes f_i along body z; its yaw
// reaction torque is spin_i c_q f_i. The allocation matrix B (4 × N) maps
// rotor thrusts to the wrench:
//   [f_a]   [   1    ...    1   ] [f_1]
//   [τ_x] = [  y_1   ...   y_N  ] [...]
//   [τ_y]   [ −x_1   ...  −x_N  ] [f_N]
//   [τ_z]   [ s_1c_q ... s_Nc_q ]
// and the inverse is the pseudo-inverse Bᵀ (B Bᵀ)⁻¹ (the exact inverse for 4
// rotors; the least-squares split of the thrust for more).
//
// The X quadrotor (layout "quad_x": rotors 1 (+d45,+d45), 2 (−,+), 3 (−,−),
// 4 (+,−), d45 = d cos 45°, spin +1 on 1 and 3, −1 on 2 and 4) keeps its
// closed form below, so its numbers are the same to the last bit as before
// the general mixer existed.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "recoil/plugin_abi.h"

namespace recoil {

inline constexpr uint32_t kMinRotors = 4;
inline constexpr uint32_t kMaxRotors = RECOIL_MAX_ROTORS;

// Collective thrust along body z and body torques.
struct Wrench {
  double thrust_n = 0;
  std::array<double, 3> torque_nm = {0, 0, 0};
};

// Per-rotor values for up to kMaxRotors rotors (the first rotor_count() used).
using RotorValues = std::array<double, kMaxRotors>;

class Mixer {
 public:
  // The X quadrotor of arm length d (centre to rotor).
  Mixer(double arm_length_m, double yaw_torque_per_thrust_m)
      : rotor_count_(4), quad_x_(true), d45_m_(arm_length_m * std::sqrt(0.5)), c_q_m_(yaw_torque_per_thrust_m) {
    const double x[4] = {d45_m_, -d45_m_, -d45_m_, d45_m_}, y[4] = {d45_m_, d45_m_, -d45_m_, -d45_m_};
    const double spin[4] = {1, -1, 1, -1};
    for (int i = 0; i < 4; ++i) {
      set_column(i, x[i], y[i], spin[i]);
      collective_weight_[i] = 1.0;
    }
  }

  // Any geometry: rotor_position_m [3 n] (x, y, z per rotor), rotor_spin [n]
  // (±1). Throws std::invalid_argument when n is outside [4, kMaxRotors], a
  // spin is not ±1, or B Bᵀ is singular (the rotors cannot make every wrench).
  Mixer(const double* rotor_position_m, const double* rotor_spin, uint32_t n, double yaw_torque_per_thrust_m)
      : rotor_count_(n), c_q_m_(yaw_torque_per_thrust_m) {
    if (n < kMinRotors || n > kMaxRotors)
      throw std::invalid_argument("an airframe needs 4 to " + std::to_string(kMaxRotors) + " rotors, got " +
                                  std::to_string(n));
    if (!rotor_position_m || !rotor_spin) throw std::invalid_argument("no rotor positions or spins");
    for (uint32_t i = 0; i < n; ++i) {
      if (rotor_spin[i] != 1.0 && rotor_spin[i] != -1.0)
        throw std::invalid_argument("rotor " + std::to_string(i + 1) + ": spin must be +1 or -1");
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(rotor_position_m[3 * i + k]))
          throw std::invalid_argument("rotor " + std::to_string(i + 1) + ": position must be finite");
    }
    // The X quadrotor keeps its closed form (bit-identical to the fixed mixer).
    const double a = rotor_position_m[0];
    const double x[4] = {a, -a, -a, a}, y[4] = {a, a, -a, -a}, spin[4] = {1, -1, 1, -1};
    quad_x_ = n == 4 && a > 0;
    for (uint32_t i = 0; quad_x_ && i < 4; ++i)
      quad_x_ = rotor_position_m[3 * i] == x[i] && rotor_position_m[3 * i + 1] == y[i] && rotor_spin[i] == spin[i];
    d45_m_ = quad_x_ ? a : 0.0;
    for (uint32_t i = 0; i < n; ++i) set_column(i, rotor_position_m[3 * i], rotor_position_m[3 * i + 1], rotor_spin[i]);
    if (quad_x_) {
      for (uint32_t i = 0; i < 4; ++i) collective_weight_[i] = 1.0;
      return;
    }
    // G = B Bᵀ (4 × 4, symmetric), inverted by Gauss–Jordan with partial pivoting.
    double g[4][8] = {};
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c)
        for (uint32_t i = 0; i < n; ++i) g[r][c] += b_[r][i] * b_[c][i];
      g[r][4 + r] = 1.0;
    }
    double scale = 0.0;
    for (int r = 0; r < 4; ++r) scale = std::fmax(scale, std::fabs(g[r][r]));
    for (int col = 0; col < 4; ++col) {
      int pivot = col;
      for (int r = col + 1; r < 4; ++r)
        if (std::fabs(g[r][col]) > std::fabs(g[pivot][col])) pivot = r;
      if (!(std::fabs(g[pivot][col]) > 1e-12 * scale))
        throw std::invalid_argument(
            "the rotor geometry is degenerate: its allocation matrix is singular (the rotors cannot make every "
            "combination of thrust, roll, pitch and yaw torque)");
      if (pivot != col)
        for (int c = 0; c < 8; ++c) std::swap(g[col][c], g[pivot][c]);
      const double inv = 1.0 / g[col][col];
      for (int c = 0; c < 8; ++c) g[col][c] *= inv;
      for (int r = 0; r < 4; ++r) {
        if (r == col) continue;
        const double f = g[r][col];
        for (int c = 0; c < 8; ++c) g[r][c] -= f * g[col][c];
      }
    }
    // P = Bᵀ G⁻¹ (N × 4).
    for (uint32_t i = 0; i < n; ++i)
      for (int c = 0; c < 4; ++c) {
        double sum = 0.0;
        for (int r = 0; r < 4; ++r) sum += b_[r][i] * g[r][4 + c];
        p_[i][c] = sum;
      }
    // Per-rotor share of the collective, scaled so that equal shares are 1.
    for (uint32_t i = 0; i < n; ++i) collective_weight_[i] = p_[i][0] * n;
    // Symmetric layouts split the collective equally; keep that exact.
    bool equal = true;
    for (uint32_t i = 0; i < n; ++i) equal = equal && std::fabs(collective_weight_[i] - 1.0) < 1e-12;
    if (equal)
      for (uint32_t i = 0; i < n; ++i) collective_weight_[i] = 1.0;
  }

  uint32_t rotor_count() const { return rotor_count_; }
  bool is_quad_x() const { return quad_x_; }
  // The allocation matrix B, row r (thrust, τ_x, τ_y, τ_z), rotor i.
  double allocation(int row, uint32_t rotor) const { return b_[row][rotor]; }
  // Rotor i's thrust per unit of "per-rotor collective" (thrust_n / N): 1 for
  // every rotor of a symmetric layout; the hover share otherwise.
  double collective_weight(uint32_t rotor) const { return collective_weight_[rotor]; }

  // f: rotor_count() thrusts (N).
  Wrench wrench_from_thrusts(const double* f) const {
    Wrench w;
    if (quad_x_) {
      w.thrust_n = f[0] + f[1] + f[2] + f[3];
      w.torque_nm[0] = d45_m_ * (f[0] + f[1] - f[2] - f[3]);
      w.torque_nm[1] = d45_m_ * (-f[0] + f[1] + f[2] - f[3]);
      w.torque_nm[2] = c_q_m_ * (f[0] - f[1] + f[2] - f[3]);
      return w;
    }
    for (uint32_t i = 0; i < rotor_count_; ++i) {
      w.thrust_n += f[i];
      for (int k = 0; k < 3; ++k) w.torque_nm[k] += b_[k + 1][i] * f[i];
    }
    return w;
  }

  // The rotor thrusts making `w` exactly (B P = I), before any saturation;
  // writes rotor_count() values.
  void thrusts_from_wrench(const Wrench& w, double* f) const {
    if (quad_x_) {
      // B has orthogonal rows, so its inverse is Bᵀ with row i scaled by 1/‖row_i‖².
      const double a = w.thrust_n / 4.0;
      const double x = w.torque_nm[0] / (4.0 * d45_m_);
      const double y = w.torque_nm[1] / (4.0 * d45_m_);
      const double z = w.torque_nm[2] / (4.0 * c_q_m_);
      f[0] = a + x - y + z;
      f[1] = a + x + y - z;
      f[2] = a - x + y + z;
      f[3] = a - x - y - z;
      return;
    }
    const double v[4] = {w.thrust_n, w.torque_nm[0], w.torque_nm[1], w.torque_nm[2]};
    for (uint32_t i = 0; i < rotor_count_; ++i) f[i] = p_[i][0] * v[0] + p_[i][1] * v[1] + p_[i][2] * v[2] + p_[i][3] * v[3];
  }

  RotorValues thrusts_from_wrench_n(const Wrench& w) const {
    RotorValues f{};
    thrusts_from_wrench(w, f.data());
    return f;
  }

  // Four-rotor forms (the ABI 1 interface), for a 4-rotor mixer only.
  Wrench wrench_from_thrusts(const std::array<double, 4>& f) const {
    require_four();
    return wrench_from_thrusts(f.data());
  }
  std::array<double, 4> thrusts_from_wrench(const Wrench& w) const {
    require_four();
    std::array<double, 4> f;
    thrusts_from_wrench(w, f.data());
    return f;
  }

 private:
  void set_column(uint32_t i, double x, double y, double spin) {
    b_[0][i] = 1.0;
    b_[1][i] = y;
    b_[2][i] = -x;
    b_[3][i] = spin * c_q_m_;
  }
  void require_four() const {
    if (rotor_count_ != 4) throw std::logic_error("a four-rotor call on a mixer of " + std::to_string(rotor_count_) + " rotors");
  }

  uint32_t rotor_count_;
  bool quad_x_ = false;
  double d45_m_ = 0;
  double c_q_m_;
  double b_[4][kMaxRotors] = {};
  double p_[kMaxRotors][4] = {};
  RotorValues collective_weight_{};
};

}  // namespace recoil
