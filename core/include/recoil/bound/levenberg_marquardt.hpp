// Levenberg–Marquardt for a least-squares problem whose residuals are
// evaluated many parameter vectors at a time (a batch of simulated flights):
// the forward-difference Jacobian is one batch of P + 1 points, and the trial
// steps of several dampings are one more. The problem need not be smooth
// everywhere (saturations); a step is only taken if it lowers the cost, so
// the result is never worse than the start.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Dense>

namespace recoil::bound {

class BatchResiduals;

// Column j = (r(θ + s_j e_j) − r(θ)) / s_j, s_j = signed_steps[j] (its sign
// picks the side, e.g. away from a bound); `residual` gets r(θ).
Eigen::MatrixXd forward_difference_jacobian(BatchResiduals& problem, const Eigen::VectorXd& parameters,
                                            const Eigen::VectorXd& signed_steps, Eigen::VectorXd& residual);

class BatchResiduals {
 public:
  virtual ~BatchResiduals() = default;
  virtual size_t parameter_count() const = 0;
  // The residual vector of each parameter vector (all of one length).
  virtual std::vector<Eigen::VectorXd> evaluate(const std::vector<Eigen::VectorXd>& parameters) = 0;
  // The Jacobian at `parameters` as forward_difference_jacobian defines it;
  // a problem whose residuals fall into blocks that only some parameters
  // move may form it with fewer evaluations.
  virtual Eigen::MatrixXd jacobian(const Eigen::VectorXd& parameters, const Eigen::VectorXd& signed_steps,
                                   Eigen::VectorXd& residual) {
    return forward_difference_jacobian(*this, parameters, signed_steps, residual);
  }
};

struct LmOptions {
  int max_iterations = 10;
  double initial_damping = 1e-3;  // μ: (JᵀJ + μ (diag JᵀJ + ε)) Δ = −Jᵀr
  std::vector<double> damping_factors = {0.1, 1.0, 10.0, 100.0};  // tried together, × μ
  double relative_tolerance = 1e-3;  // stop when an accepted step gains less than this share of the cost
  std::function<void(int iteration, double cost)> progress;
};

struct LmResult {
  Eigen::VectorXd parameters;
  double initial_cost = 0, cost = 0;  // Σ r², at the start and at the end
  int iterations = 0;                 // Jacobians formed
  size_t evaluations = 0;             // residual vectors evaluated
};

LmResult levenberg_marquardt(BatchResiduals& problem, const Eigen::VectorXd& start, const Eigen::VectorXd& signed_steps,
                             const LmOptions& options = {});

}  // namespace recoil::bound
