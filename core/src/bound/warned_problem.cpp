#include "warned_problem.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace recoil::bound {

WarnedEpisodeProblem::WarnedEpisodeProblem(std::vector<std::unique_ptr<EpisodeProblem>> landings)
    : landings_(std::move(landings)) {
  if (landings_.empty()) throw std::invalid_argument("WarnedEpisodeProblem: no landing");
  const std::vector<uint32_t>& knots = landings_.front()->window().knots;
  for (const auto& landing : landings_)
    if (landing->window().knots != knots) throw std::invalid_argument("WarnedEpisodeProblem: the landings' knots differ");
  size_t most_shared = 0;
  for (const auto& landing : landings_) {
    // The action of the step the shot lands in is chosen before it lands: shared.
    const double shot = landing->shot_time_s() / landing->policy_dt_s();
    const double landing_step = std::isfinite(shot) ? std::floor(shot + 1e-9) : std::numeric_limits<double>::infinity();
    size_t shared = 0;
    while (shared < knots.size() && double(knots[shared]) <= landing_step) ++shared;
    shared_knots_.push_back(shared);
    most_shared = std::max(most_shared, shared);
  }
  Eigen::Index next = static_cast<Eigen::Index>(3 * most_shared);
  for (size_t k = 0; k < landings_.size(); ++k) {
    std::vector<Eigen::Index> index(3 * knots.size());
    for (size_t j = 0; j < knots.size(); ++j)
      for (size_t a = 0; a < 3; ++a) index[3 * j + a] = j < shared_knots_[k] ? static_cast<Eigen::Index>(3 * j + a) : next++;
    joint_index_.push_back(std::move(index));
  }
  parameters_ = static_cast<size_t>(next);
  rows_ = landings_.front()->evaluate({Eigen::VectorXd::Zero(landings_.front()->parameter_count())})[0].size();
}

Eigen::VectorXd WarnedEpisodeProblem::landing_parameters(size_t k, const Eigen::VectorXd& parameters) const {
  const auto& index = joint_index_[k];
  Eigen::VectorXd out(static_cast<Eigen::Index>(index.size()));
  for (size_t i = 0; i < index.size(); ++i) out[static_cast<Eigen::Index>(i)] = parameters[index[i]];
  return out;
}

std::vector<Eigen::VectorXd> WarnedEpisodeProblem::evaluate(const std::vector<Eigen::VectorXd>& parameters) {
  const Eigen::Index K = static_cast<Eigen::Index>(landings_.size());
  std::vector<Eigen::VectorXd> out(parameters.size(), Eigen::VectorXd(K * rows_));
  for (size_t k = 0; k < landings_.size(); ++k) {
    std::vector<Eigen::VectorXd> own;
    for (const auto& p : parameters) own.push_back(landing_parameters(k, p));
    const auto r = landings_[k]->evaluate(own);
    for (size_t i = 0; i < parameters.size(); ++i) out[i].segment(static_cast<Eigen::Index>(k) * rows_, rows_) = r[i];
  }
  return out;
}

Eigen::MatrixXd WarnedEpisodeProblem::jacobian(const Eigen::VectorXd& parameters, const Eigen::VectorXd& signed_steps,
                                               Eigen::VectorXd& residual) {
  const Eigen::Index K = static_cast<Eigen::Index>(landings_.size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(K * rows_, parameters.size());
  residual.resize(K * rows_);
  for (size_t k = 0; k < landings_.size(); ++k) {
    Eigen::VectorXd landing_residual;
    const Eigen::MatrixXd block = forward_difference_jacobian(*landings_[k], landing_parameters(k, parameters),
                                                              landing_parameters(k, signed_steps), landing_residual);
    const Eigen::Index row = static_cast<Eigen::Index>(k) * rows_;
    residual.segment(row, rows_) = landing_residual;
    for (size_t i = 0; i < joint_index_[k].size(); ++i)
      out.block(row, joint_index_[k][i], rows_, 1) = block.col(static_cast<Eigen::Index>(i));
  }
  return out;
}

std::vector<std::vector<Action>> WarnedEpisodeProblem::actions(const Eigen::VectorXd& parameters) const {
  std::vector<std::vector<Action>> out;
  for (size_t k = 0; k < landings_.size(); ++k) out.push_back(landings_[k]->actions(landing_parameters(k, parameters)));
  return out;
}

Eigen::VectorXd WarnedEpisodeProblem::signed_steps(double size) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(parameters_));
  for (size_t k = 0; k < landings_.size(); ++k) {
    const Eigen::VectorXd own = landings_[k]->signed_steps(size);
    for (size_t i = 0; i < joint_index_[k].size(); ++i)
      if (out[joint_index_[k][i]] == 0) out[joint_index_[k][i]] = own[static_cast<Eigen::Index>(i)];
  }
  return out;
}

double WarnedEpisodeProblem::objective_m(const Eigen::VectorXd& residual) const {
  double sum = 0;
  for (size_t k = 0; k < landings_.size(); ++k)
    sum += landings_[k]->objective_m(residual.segment(static_cast<Eigen::Index>(k) * rows_, rows_));
  return sum / double(landings_.size());
}

}  // namespace recoil::bound
