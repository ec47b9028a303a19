// Discrete finite-/infinite-horizon LQ with a known disturbance (preview
// control), the arithmetic of the lq_oracle policy, kept apart so that tests
// can check it against brute force on the linear model.
//
// Model:  x_{k+1} = A x_k + B u_k + w_k   (u scalar, w_k known in advance)
// Cost:   Σ_k x_kᵀ Q_k x_k + r u_k²,  Q_k = Q except at one "aim" step s,
//         where Q_s = Q + aim_weight e_i e_iᵀ (a heavy weight on one state there).
// Cost-to-go V_k(x) = xᵀ P_k x + 2 q_kᵀ x + const. Backwards (P = P_{k+1}):
//   K_k = (r + BᵀPB)⁻¹ BᵀPA,   P_k = Q_k + Aᵀ P (A − B K_k)
//   u_k = −K_k x_k − (r + BᵀPB)⁻¹ Bᵀ (P w_k + q_{k+1})
//   q_k = (A − B K_k)ᵀ (P w_k + q_{k+1})          (the disturbance feed-forward)
// After the aim step P_k = P∞, the stationary solution (the discrete Riccati
// equation, iterated to convergence); before it P_{s−m}, m = 0 … M, tabulated
// once; further back P∞ again (the table converges back to it).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace recoil::plugins::lq {

template <std::size_t N>
using Vec = std::array<double, N>;
template <std::size_t N>
using Mat = std::array<double, N * N>;  // row-major

template <std::size_t N>
Vec<N> mul(const Mat<N>& a, const Vec<N>& x) {
  Vec<N> y{};
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j) y[i] += a[i * N + j] * x[j];
  return y;
}

template <std::size_t N>
Vec<N> mul_transposed(const Mat<N>& a, const Vec<N>& x) {  // aᵀ x
  Vec<N> y{};
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j) y[j] += a[i * N + j] * x[i];
  return y;
}

template <std::size_t N>
double dot(const Vec<N>& a, const Vec<N>& b) {
  double s = 0;
  for (std::size_t i = 0; i < N; ++i) s += a[i] * b[i];
  return s;
}

// Zero-order-hold discretisation of ẋ = A x + B u over dt: exp of the
// augmented matrix [[A, B], [0, 0]] dt by its Taylor series (‖A dt‖ stays
// well below 1 for the models here, so 30 terms are exact to rounding).
template <std::size_t N>
void discretise(const Mat<N>& a_c, const Vec<N>& b_c, double dt_s, Mat<N>& a_d, Vec<N>& b_d) {
  constexpr std::size_t M = N + 1;
  std::array<double, M * M> aug{}, term{}, sum{};
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = 0; j < N; ++j) aug[i * M + j] = a_c[i * N + j] * dt_s;
    aug[i * M + N] = b_c[i] * dt_s;
  }
  for (std::size_t i = 0; i < M; ++i) term[i * M + i] = sum[i * M + i] = 1.0;
  for (int n = 1; n <= 30; ++n) {
    std::array<double, M * M> next{};
    for (std::size_t i = 0; i < M; ++i)
      for (std::size_t k = 0; k < M; ++k)
        for (std::size_t j = 0; j < M; ++j) next[i * M + j] += term[i * M + k] * aug[k * M + j] / n;
    term = next;
    for (std::size_t i = 0; i < M * M; ++i) sum[i] += term[i];
  }
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = 0; j < N; ++j) a_d[i * N + j] = sum[i * M + j];
    b_d[i] = sum[i * M + N];
  }
}

template <std::size_t N>
class PreviewLq {
 public:
  struct Stage {
    Mat<N> p;          // P_{k+1}, the cost-to-go the stage's action looks at
    Vec<N> k;          // K_k
    Vec<N> g;          // (r + BᵀPB)⁻¹ Bᵀ
    Mat<N> a_closed;   // A − B K_k
  };

  // q_diag: the diagonal of Q. aim_index/aim_weight: the extra weight at the
  // aim step (aim_weight 0: none). table_steps: M, the stages tabulated before it.
  PreviewLq(const Mat<N>& a, const Vec<N>& b, const Vec<N>& q_diag, double r, std::size_t aim_index,
            double aim_weight, std::size_t table_steps)
      : a_(a), b_(b), q_diag_(q_diag), r_(r) {
    if (!(r > 0)) throw std::invalid_argument("the input weight must be > 0");
    Mat<N> p{};
    for (std::size_t i = 0; i < N; ++i) p[i * N + i] = q_diag[i];
    bool converged = false;
    for (int it = 0; it < 200000 && !converged; ++it) {
      const Mat<N> next = riccati_step(p, nullptr);
      double change = 0, size = 0;
      for (std::size_t i = 0; i < N * N; ++i) {
        change = std::max(change, std::abs(next[i] - p[i]));
        size = std::max(size, std::abs(next[i]));
      }
      p = next;
      converged = change <= 1e-13 * size;
    }
    if (!converged) throw std::invalid_argument("the Riccati recursion did not converge (weights too small?)");
    steady_ = stage(p);
    if (aim_weight > 0) {
      // P_s = Q + aim e_i e_iᵀ + Aᵀ P∞ (A − B K∞); then backwards.
      Mat<N> ps = riccati_step(p, nullptr);
      ps[aim_index * N + aim_index] += aim_weight;
      table_.reserve(table_steps + 1);
      Mat<N> current = ps;  // P_{s−m}
      for (std::size_t m = 0; m <= table_steps; ++m) {
        table_.push_back(stage(current));  // the stage at step s−m−1 looks at P_{s−m}
        current = riccati_step(current, nullptr);
      }
    }
  }

  // The stage of step k+j when the aim step is `aim_step` steps from now (< 0: none).
  const Stage& stage_at(long j, long aim_step) const {
    const long m = aim_step - j - 1;  // P_{k+j+1} = P_{s−m}
    if (aim_step < 0 || m < 0 || m >= static_cast<long>(table_.size())) return steady_;
    return table_[static_cast<std::size_t>(m)];
  }

  // The optimal first action for state x, given the disturbance w_j of the
  // next steps j = 0 … w.size()−1 (zero after) and the aim step (< 0: none).
  double action(const Vec<N>& x, const std::vector<Vec<N>>& w, long aim_step) const {
    Vec<N> q{};  // q_{j+1}
    Vec<N> c{};
    for (long j = static_cast<long>(w.size()) - 1; j >= 0; --j) {
      const Stage& s = stage_at(j, aim_step);
      const Vec<N> pw = mul(s.p, w[static_cast<std::size_t>(j)]);
      for (std::size_t i = 0; i < N; ++i) c[i] = pw[i] + q[i];
      if (j > 0) q = mul_transposed(s.a_closed, c);
    }
    const Stage& s0 = stage_at(0, aim_step);
    double u = -dot(s0.k, x);
    if (!w.empty()) u -= dot(s0.g, c);
    return u;
  }

  const Mat<N>& a() const { return a_; }
  const Vec<N>& b() const { return b_; }
  const Stage& steady() const { return steady_; }

 private:
  Mat<N> riccati_step(const Mat<N>& p, Vec<N>* gain) const {
    const Stage s = stage(p);
    if (gain) *gain = s.k;
    Mat<N> next{};
    // Q + Aᵀ P (A − B K)
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j) {
        double v = 0;
        for (std::size_t k = 0; k < N; ++k)
          for (std::size_t l = 0; l < N; ++l) v += a_[k * N + i] * p[k * N + l] * s.a_closed[l * N + j];
        next[i * N + j] = v + (i == j ? q_diag_[i] : 0.0);
      }
    // Keep it symmetric against rounding.
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = i + 1; j < N; ++j) next[i * N + j] = next[j * N + i] = 0.5 * (next[i * N + j] + next[j * N + i]);
    return next;
  }

  Stage stage(const Mat<N>& p) const {
    Stage s;
    s.p = p;
    const Vec<N> pb = mul(p, b_);                   // P B (P symmetric)
    const double denominator = r_ + dot(b_, pb);    // r + Bᵀ P B
    const Vec<N> bp_a = mul_transposed(a_, pb);     // Aᵀ P B = (Bᵀ P A)ᵀ
    for (std::size_t i = 0; i < N; ++i) {
      s.k[i] = bp_a[i] / denominator;
      s.g[i] = b_[i] / denominator;
    }
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j) s.a_closed[i * N + j] = a_[i * N + j] - b_[i] * s.k[j];
    return s;
  }

  Mat<N> a_;
  Vec<N> b_;
  Vec<N> q_diag_;
  double r_;
  Stage steady_;
  std::vector<Stage> table_;  // table_[m]: the stage whose P is P_{s−m}
};

}  // namespace recoil::plugins::lq
