// One episode as a least-squares problem for a controller that knows the
// warning but not where in its jitter the shot lands: the same episode with
// the shot at each of several landing times, one EpisodeProblem per landing,
// all on the same knots. A knot's correction is shared by every landing that
// has not landed by that knot's step (the controller cannot yet tell them
// apart), and each landing has its own corrections after it lands. The
// residuals are every landing's, one after the other: the least-squares cost
// is their sum, so the flight found is the best on average over the landings
// that still acts on what a warned controller could know at each step.
#pragma once

#include <memory>
#include <vector>

#include "episode_problem.hpp"

namespace recoil::bound {

class WarnedEpisodeProblem : public BatchResiduals {
 public:
  // `landings`: one problem per landing time, all with the same window and
  // each with a guess that agrees with the others up to its landing's step.
  explicit WarnedEpisodeProblem(std::vector<std::unique_ptr<EpisodeProblem>> landings);

  size_t parameter_count() const override { return parameters_; }
  size_t landing_count() const { return landings_.size(); }
  std::vector<Eigen::VectorXd> evaluate(const std::vector<Eigen::VectorXd>& parameters) override;
  // Per landing: its own parameters and the shared ones it flies, each
  // landing's block of residuals formed from its own flights only.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& parameters, const Eigen::VectorXd& signed_steps,
                           Eigen::VectorXd& residual) override;

  // Landing k's parameters (its EpisodeProblem's) from the joint ones.
  Eigen::VectorXd landing_parameters(size_t k, const Eigen::VectorXd& parameters) const;
  // How many knots landing k shares: those at or before its landing's step.
  size_t shared_knots(size_t k) const { return shared_knots_[k]; }
  // Every landing's actions for these parameters.
  std::vector<std::vector<Action>> actions(const Eigen::VectorXd& parameters) const;
  Eigen::VectorXd signed_steps(double size) const;
  // The mean over the landings of each landing's objective (m).
  double objective_m(const Eigen::VectorXd& residual) const;

 private:
  std::vector<std::unique_ptr<EpisodeProblem>> landings_;
  std::vector<size_t> shared_knots_;
  std::vector<std::vector<Eigen::Index>> joint_index_;  // [landing][its parameter] → joint parameter
  Eigen::Index rows_ = 0;                               // residuals per landing
  size_t parameters_ = 0;
};

}  // namespace recoil::bound
