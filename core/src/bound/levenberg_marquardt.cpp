#include "recoil/bound/levenberg_marquardt.hpp"

#include <stdexcept>

namespace recoil::bound {

Eigen::MatrixXd forward_difference_jacobian(BatchResiduals& problem, const Eigen::VectorXd& parameters,
                                            const Eigen::VectorXd& signed_steps, Eigen::VectorXd& residual) {
  const Eigen::Index n = parameters.size();
  if (signed_steps.size() != n) throw std::invalid_argument("forward_difference_jacobian: one step per parameter");
  std::vector<Eigen::VectorXd> points(static_cast<size_t>(n) + 1, parameters);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (signed_steps[j] == 0) throw std::invalid_argument("forward_difference_jacobian: a step of 0");
    points[static_cast<size_t>(j) + 1][j] += signed_steps[j];
  }
  const std::vector<Eigen::VectorXd> r = problem.evaluate(points);
  residual = r[0];
  Eigen::MatrixXd jacobian(residual.size(), n);
  for (Eigen::Index j = 0; j < n; ++j) jacobian.col(j) = (r[static_cast<size_t>(j) + 1] - residual) / signed_steps[j];
  return jacobian;
}

LmResult levenberg_marquardt(BatchResiduals& problem, const Eigen::VectorXd& start, const Eigen::VectorXd& signed_steps,
                             const LmOptions& options) {
  LmResult result;
  result.parameters = start;
  double damping = options.initial_damping;
  if (options.max_iterations < 1) throw std::invalid_argument("levenberg_marquardt: max_iterations must be at least 1");
  Eigen::VectorXd residual, gradient;
  Eigen::MatrixXd normal;
  double cost = 0;
  bool moved = true;  // a new point: form its Jacobian
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (moved) {
      const Eigen::MatrixXd jacobian = problem.jacobian(result.parameters, signed_steps, residual);
      result.evaluations += static_cast<size_t>(result.parameters.size()) + 1;
      ++result.iterations;
      cost = residual.squaredNorm();
      if (result.iterations == 1) result.initial_cost = result.cost = cost;
      if (options.progress) options.progress(iteration, cost);
      normal = jacobian.transpose() * jacobian;
      gradient = jacobian.transpose() * residual;
    }
    // ε keeps a parameter the flight does not feel (an action held at its
    // bound) from making the system singular.
    const Eigen::VectorXd scale = normal.diagonal().array() + 1e-9 * (normal.diagonal().maxCoeff() + 1e-12);
    std::vector<Eigen::VectorXd> trials;
    for (double factor : options.damping_factors) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += damping * factor * scale;
      trials.push_back(result.parameters + damped.ldlt().solve(-gradient));
    }
    const std::vector<Eigen::VectorXd> trial_residuals = problem.evaluate(trials);
    result.evaluations += trials.size();
    size_t best = 0;
    for (size_t i = 1; i < trials.size(); ++i)
      if (trial_residuals[i].squaredNorm() < trial_residuals[best].squaredNorm()) best = i;
    const double trial_cost = trial_residuals[best].squaredNorm();
    if (!(trial_cost < cost)) {  // no damping helped: more of it, or stop
      moved = false;
      damping *= 1000.0;
      if (damping > 1e6) break;
      continue;
    }
    moved = true;
    result.parameters = trials[best];
    result.cost = trial_cost;
    damping *= options.damping_factors[best] * 0.3;
    if (cost - trial_cost < options.relative_tolerance * cost) break;
  }
  return result;
}

}  // namespace recoil::bound
