// The oracle's LQ arithmetic (plugins/policy/lq_oracle/preview_lq.hpp) against
// closed forms and against brute force on the linear model: the optimal
// open-loop sequence by least squares over every action of a horizon.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "preview_lq.hpp"

namespace {

namespace lq = recoil::plugins::lq;

TEST(PreviewLq, ScalarIntegratorMatchesTheClosedFormRiccatiSolution) {
  // x⁺ = x + u, cost q x² + r u²: P = (q + sqrt(q² + 4 q r)) / 2, K = P / (r + P).
  const double q = 2.0, r = 0.5;
  const lq::PreviewLq<1> solver({1.0}, {1.0}, {q}, r, 0, 0.0, 0);
  const double p = (q + std::sqrt(q * q + 4 * q * r)) / 2;
  EXPECT_NEAR(solver.steady().p[0], p, 1e-12);
  EXPECT_NEAR(solver.steady().k[0], p / (r + p), 1e-12);
  EXPECT_NEAR(solver.action({3.0}, {}, -1), -3.0 * p / (r + p), 1e-12);
}

TEST(PreviewLq, ZeroOrderHoldOfADoubleIntegratorIsExact) {
  const double dt = 0.01;
  lq::Mat<2> a;
  lq::Vec<2> b;
  lq::discretise<2>({0, 1, 0, 0}, {0, 1}, dt, a, b);
  EXPECT_NEAR(a[0], 1, 1e-15);
  EXPECT_NEAR(a[1], dt, 1e-15);
  EXPECT_NEAR(a[2], 0, 1e-15);
  EXPECT_NEAR(a[3], 1, 1e-15);
  EXPECT_NEAR(b[0], dt * dt / 2, 1e-15);
  EXPECT_NEAR(b[1], dt, 1e-15);
}

// The oracle's horizontal model: p, v, θ, ω with a rate lag τ.
struct Model {
  lq::Mat<4> a;
  lq::Vec<4> b;
  Model(double dt = 0.01, double tau = 0.04, double g = 9.81) {
    lq::discretise<4>({0, 1, 0, 0, 0, 0, g, 0, 0, 0, 0, 1, 0, 0, 0, -1 / tau}, {0, 0, 0, 1 / tau}, dt, a, b);
  }
};

// Gaussian elimination with partial pivoting, for the brute force.
std::vector<double> solve(std::vector<std::vector<double>> m, std::vector<double> y) {
  const size_t n = y.size();
  for (size_t c = 0; c < n; ++c) {
    size_t pivot = c;
    for (size_t r = c + 1; r < n; ++r)
      if (std::abs(m[r][c]) > std::abs(m[pivot][c])) pivot = r;
    std::swap(m[c], m[pivot]);
    std::swap(y[c], y[pivot]);
    for (size_t r = c + 1; r < n; ++r) {
      const double f = m[r][c] / m[c][c];
      for (size_t k = c; k < n; ++k) m[r][k] -= f * m[c][k];
      y[r] -= f * y[c];
    }
  }
  std::vector<double> x(n);
  for (size_t c = n; c-- > 0;) {
    double s = y[c];
    for (size_t k = c + 1; k < n; ++k) s -= m[c][k] * x[k];
    x[c] = s / m[c][c];
  }
  return x;
}

struct Problem {
  Model model;
  lq::Vec<4> q_diag = {1.0, 0.05, 0.0, 0.0};
  double r = 0.01;
  size_t aim_index = 2;
  double aim_weight = 0;
  long aim_step = -1;
  std::vector<lq::Vec<4>> w;  // disturbance by step
  size_t horizon = 120;       // L: the cost is Σ_{k<L} stage + x_Lᵀ P∞ x_L
};

// Cost of an action sequence from x0 on the linear model.
double cost(const Problem& pb, const lq::Mat<4>& p_terminal, lq::Vec<4> x, const std::vector<double>& u) {
  double j = 0;
  for (size_t k = 0; k < pb.horizon; ++k) {
    for (size_t i = 0; i < 4; ++i) j += pb.q_diag[i] * x[i] * x[i];
    if (static_cast<long>(k) == pb.aim_step) j += pb.aim_weight * x[pb.aim_index] * x[pb.aim_index];
    j += pb.r * u[k] * u[k];
    lq::Vec<4> next = lq::mul(pb.model.a, x);
    for (size_t i = 0; i < 4; ++i) next[i] += pb.model.b[i] * u[k] + (k < pb.w.size() ? pb.w[k][i] : 0.0);
    x = next;
  }
  const lq::Vec<4> px = lq::mul(p_terminal, x);
  return j + lq::dot(x, px);
}

// The minimum over every sequence: the cost is quadratic in u, J(u) = uᵀHu + 2gᵀu + c;
// H and g from J at 0, at the unit vectors and at their pairs (exact for a quadratic).
std::vector<double> brute_force(const Problem& pb, const lq::Mat<4>& p_terminal, const lq::Vec<4>& x0) {
  const size_t n = pb.horizon;
  std::vector<double> zero(n, 0.0);
  const double c = cost(pb, p_terminal, x0, zero);
  std::vector<double> single(n);
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> u = zero;
    u[i] = 1;
    single[i] = cost(pb, p_terminal, x0, u);  // H_ii + 2 g_i + c
    u[i] = -1;
    const double minus = cost(pb, p_terminal, x0, u);  // H_ii − 2 g_i + c
    single[i] = (single[i] - minus) / 4;               // g_i
  }
  std::vector<std::vector<double>> h(n, std::vector<double>(n));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i; j < n; ++j) {
      std::vector<double> u = zero;
      u[i] += 1;
      u[j] += 1;
      const double plus = cost(pb, p_terminal, x0, u);
      u[i] -= 2;
      u[j] -= 2;
      const double minus = cost(pb, p_terminal, x0, u);
      // plus + minus = 2 (e_i + e_j)ᵀ H (e_i + e_j) + 2c
      const double quad = (plus + minus - 2 * c) / 2;
      h[i][j] = h[j][i] = quad;  // holds H_ii + 2 H_ij + H_jj for i ≠ j, 4 H_ii for i = j
    }
  std::vector<double> diag(n);
  for (size_t i = 0; i < n; ++i) diag[i] = h[i][i] / 4;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) h[i][j] = i == j ? diag[i] : (h[i][j] - diag[i] - diag[j]) / 2;
  std::vector<double> minus_g(n);
  for (size_t i = 0; i < n; ++i) minus_g[i] = -single[i];
  return solve(h, minus_g);
}

// Flies the LQ law on the linear model (receding: the same law at every step,
// the disturbance and aim step seen from there) and returns its actions.
std::vector<double> lq_actions(const Problem& pb, const lq::PreviewLq<4>& solver, lq::Vec<4> x) {
  std::vector<double> u(pb.horizon);
  for (size_t k = 0; k < pb.horizon; ++k) {
    std::vector<lq::Vec<4>> ahead;
    for (size_t j = k; j < pb.w.size(); ++j) ahead.push_back(pb.w[j]);
    const long aim = pb.aim_step >= static_cast<long>(k) ? pb.aim_step - static_cast<long>(k) : -1;
    u[k] = solver.action(x, ahead, aim);
    lq::Vec<4> next = lq::mul(pb.model.a, x);
    for (size_t i = 0; i < 4; ++i) next[i] += pb.model.b[i] * u[k] + (k < pb.w.size() ? pb.w[k][i] : 0.0);
    x = next;
  }
  return u;
}

void expect_optimal(const Problem& pb, const lq::Vec<4>& x0) {
  const lq::PreviewLq<4> solver(pb.model.a, pb.model.b, pb.q_diag, pb.r, pb.aim_index, pb.aim_weight, 400);
  const std::vector<double> best = brute_force(pb, solver.steady().p, x0);
  const std::vector<double> flown = lq_actions(pb, solver, x0);
  const double best_cost = cost(pb, solver.steady().p, x0, best);
  const double lq_cost = cost(pb, solver.steady().p, x0, flown);
  EXPECT_NEAR(flown[0], best[0], 1e-6 * (1 + std::abs(best[0])));
  EXPECT_NEAR(lq_cost, best_cost, 1e-8 * best_cost);
  // Not vacuous: a nearby sequence costs more.
  std::vector<double> off = flown;
  off[0] += 0.05;
  EXPECT_GT(cost(pb, solver.steady().p, x0, off), best_cost * (1 + 1e-9));
}

TEST(PreviewLq, RegulatorMatchesBruteForceOverTheHorizon) {
  Problem pb;
  expect_optimal(pb, {0.3, -0.2, 0.05, 0.1});
}

TEST(PreviewLq, KnownImpulseFeedForwardMatchesBruteForce) {
  // The shot: −3.2 m/s within steps 40 and 41 (split 30 / 70 %), from hover.
  Problem pb;
  pb.w.assign(42, lq::Vec<4>{});
  pb.w[40] = {-0.96 * 0.0085, -0.96, 0, 0};
  pb.w[41] = {-2.24 * 0.0035, -2.24, 0, 0};
  expect_optimal(pb, {0, 0, 0, 0});
  // The preview acts before the shot: it leans forward from the first step.
  const lq::PreviewLq<4> solver(pb.model.a, pb.model.b, pb.q_diag, pb.r, 2, 0.0, 0);
  EXPECT_GT(solver.action({0, 0, 0, 0}, pb.w, -1), 0.0);
}

TEST(PreviewLq, AimWeightAtTheShotStepMatchesBruteForceAndLevelsTheTilt) {
  Problem pb;
  pb.w.assign(42, lq::Vec<4>{});
  pb.w[40] = {-0.96 * 0.0085, -0.96, 0, 0};
  pb.w[41] = {-2.24 * 0.0035, -2.24, 0, 0};
  pb.aim_weight = 1e5;
  pb.aim_step = 40;
  expect_optimal(pb, {0, 0, 0, 0});
  // The tilt at the aim step is nearly zero; without the weight it is not.
  auto tilt_at_aim = [&](const Problem& p) {
    const lq::PreviewLq<4> solver(p.model.a, p.model.b, p.q_diag, p.r, 2, p.aim_weight, 400);
    const std::vector<double> u = lq_actions(p, solver, {0, 0, 0, 0});
    lq::Vec<4> x{};
    for (long k = 0; k < p.aim_step; ++k) {
      lq::Vec<4> next = lq::mul(p.model.a, x);
      for (size_t i = 0; i < 4; ++i) next[i] += p.model.b[i] * u[k] + p.w[k][i];
      x = next;
    }
    return x[2];
  };
  Problem free = pb;
  free.aim_weight = 0;
  EXPECT_LT(std::abs(tilt_at_aim(pb)), 0.01 * std::abs(tilt_at_aim(free)));
  EXPECT_GT(std::abs(tilt_at_aim(free)), 0.05);  // rad: the aim-free plan does lean into the shot
}

}  // namespace
