// One episode as a least-squares problem over the policy's actions, flown in
// the real simulator (VecEnv: Bullet, the disturbances, the rate controller,
// the rotors, this episode's airframe, wind and faults), many variants at once.
//
// The actions before the window are the start's (a controller's flight,
// replayed); from the window's first step to the episode's end each action is
// the start's plus a piecewise-linear correction between knots (dense around
// the shot, sparse after), clamped to [−1, 1]. The residuals are the position
// errors the evaluation scores (e_x, e_y, e_z; for p_x the y and z ones
// weighted by side_axis_weight) at the start of every
// step after the window opens, 20 m (the lost sphere's radius) for every step
// after an airframe is lost, and, with an aim limit, one residual for the aim
// error at the shot beyond the limit.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "recoil/bound/levenberg_marquardt.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil::bound {

enum class Objective { p_x, p_norm };

using Action = std::array<float, 3>;

// A snapshot for `target` (the same scenario, any number of environments) in
// which every environment is environment `env` of `snapshot`, which was taken
// of `source_envs` environments. Throws SnapshotError for a record that is
// not one row per environment.
std::vector<uint8_t> replicate_environment(std::span<const uint8_t> snapshot, uint32_t source_envs, uint32_t env,
                                           const VecEnv& target);

// Where the corrections act: knots (policy steps) from the window's first step
// to the episode's last; knot spacing dense_steps until dense_end_step, then sparse_steps.
struct ActionWindow {
  uint32_t first_step = 0;
  std::vector<uint32_t> knots;
};
// The window of an episode: from `lead_s` before the warning (or the shot, if
// earlier) to the end; dense until `dense_after_s` after the shot (after the
// expected shot if none lands).
ActionWindow episode_window(double fire_time_s, double shot_time_s, double lead_time_s, double dt_s,
                            uint32_t episode_steps, double lead_s = 0.3, double dense_after_s = 1.5,
                            uint32_t dense_steps = 5, uint32_t sparse_steps = 25);

struct EpisodeProblemSetup {
  Objective objective = Objective::p_norm;
  double aim_limit_deg = -1;     // < 0: no aim constraint
  // With the p_x objective the y and z errors still count, this much per
  // metre, so that a flight does not wander off on the axes p_x ignores.
  double side_axis_weight = 0.1;
  double aim_weight_m_per_deg = 1.0;  // the aim residual per degree beyond the limit
  uint32_t batch_capacity = 0;  // environments of the Jacobian's batch (0: parameters + 1)
  uint32_t trial_capacity = 4;  // environments of the trial steps' batch
};

class EpisodeProblem : public BatchResiduals {
 public:
  // `scenario`: the bound's (its action scaling); `start_snapshot` the
  // environments at the episode's start, of `source_envs` environments;
  // `guess` the start's actions of every step (shorter: zero after).
  EpisodeProblem(const Scenario& scenario, PluginRegistry& registry, std::span<const uint8_t> start_snapshot,
                 uint32_t source_envs, uint32_t episode, std::vector<Action> guess, ActionWindow window,
                 const EpisodeProblemSetup& setup);
  ~EpisodeProblem() override;

  size_t parameter_count() const override { return 3 * window_.knots.size(); }
  std::vector<Eigen::VectorXd> evaluate(const std::vector<Eigen::VectorXd>& parameters) override;

  // Every step's action for these parameters (0: the start's own flight).
  std::vector<Action> actions(const Eigen::VectorXd& parameters) const;
  // A step per parameter away from the action bound its knot is nearer.
  Eigen::VectorXd signed_steps(double size) const;
  // Σ e² (the objective's axes) over the steps before the window: the part of
  // the cost no parameter changes.
  double fixed_cost() const { return fixed_cost_; }
  // The episode's objective (p_x or ‖p‖, m) of a flight's residuals: the
  // objective's axes only, the steps before the window included.
  double objective_m(const Eigen::VectorXd& residual) const;
  const ActionWindow& window() const { return window_; }
  double shot_time_s() const { return shot_time_s_; }  // the episode's first shot (+inf: none)
  double policy_dt_s() const { return scenario_.timing.policy_dt_s; }

 private:
  void fly(VecEnv& env, const std::vector<Eigen::VectorXd>& parameters, size_t first, size_t count,
           std::vector<Eigen::VectorXd>& out) const;
  double correction(const Eigen::VectorXd& parameters, uint32_t step, int axis) const;

  Scenario scenario_;
  std::vector<Action> guess_;
  ActionWindow window_;
  EpisodeProblemSetup setup_;
  std::vector<uint8_t> window_snapshot_;  // one environment at the window's first step
  std::unique_ptr<VecEnv> batch_, trial_;
  std::vector<uint8_t> batch_snapshot_, trial_snapshot_;
  double fixed_cost_ = 0;
  double shot_time_s_ = 0;
};

}  // namespace recoil::bound
