#include "episode_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "recoil/core/state_snapshot.hpp"
#include "recoil/pipeline/evaluation.hpp"

namespace recoil::bound {

namespace {

template <class T>
T read_at(std::span<const uint8_t> bytes, size_t& at) {
  T value;
  if (bytes.size() - at < sizeof(T)) throw SnapshotError("state snapshot: a record is cut short");
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

std::string model_text(const VecEnv& env) {
  std::string text;
  for (const auto& line : env.model_description()) text += line + "\n";
  return text;
}

}  // namespace

std::vector<uint8_t> replicate_environment(std::span<const uint8_t> snapshot, uint32_t source_envs, uint32_t env,
                                           const VecEnv& target) {
  SnapshotReader check(snapshot);  // header, size and checksum
  (void)check;
  if (env >= source_envs) throw SnapshotError("replicate_environment: environment " + std::to_string(env) + " of " +
                                              std::to_string(source_envs));
  const std::span<const uint8_t> payload = snapshot.subspan(kSnapshotHeaderSize);
  const std::string model = model_text(target);
  SnapshotWriter writer;
  writer.add("model", model.data(), model.size());
  const uint32_t copies = target.num_envs();
  size_t at = 0;
  while (at < payload.size()) {
    const uint32_t name_size = read_at<uint32_t>(payload, at);
    if (payload.size() - at < name_size) throw SnapshotError("state snapshot: a record name is cut short");
    const std::string name(reinterpret_cast<const char*>(payload.data() + at), name_size);
    at += name_size;
    const uint8_t type = read_at<uint8_t>(payload, at);
    const uint8_t element_size = read_at<uint8_t>(payload, at);
    const uint64_t count = read_at<uint64_t>(payload, at);
    const uint64_t bytes = count * element_size;
    if (payload.size() - at < bytes) throw SnapshotError("state snapshot: record '" + name + "' is cut short");
    const uint8_t* data = payload.data() + at;
    at += bytes;
    if (name == "model") continue;
    if (name == "ended_episodes") {  // the last step's ended episodes: none in the copies
      writer.add("ended_episodes", static_cast<const uint8_t*>(nullptr), 0);
      continue;
    }
    if (count % source_envs != 0)
      throw SnapshotError("state snapshot: record '" + name + "' holds " + std::to_string(count) +
                          " values, not a row per each of " + std::to_string(source_envs) + " environments");
    const size_t row_bytes = bytes / source_envs;
    std::vector<uint8_t> rows(row_bytes * copies);
    for (uint32_t k = 0; k < copies; ++k) std::memcpy(rows.data() + k * row_bytes, data + env * row_bytes, row_bytes);
    const size_t n = row_bytes * copies / element_size;
    switch (type) {
      case kSnapshotF64: writer.add(name, reinterpret_cast<const double*>(rows.data()), n); break;
      case kSnapshotF32: writer.add(name, reinterpret_cast<const float*>(rows.data()), n); break;
      case kSnapshotU32: writer.add(name, reinterpret_cast<const uint32_t*>(rows.data()), n); break;
      case kSnapshotU64: writer.add(name, reinterpret_cast<const uint64_t*>(rows.data()), n); break;
      case kSnapshotBytes: writer.add(name, rows.data(), n); break;
      default: throw SnapshotError("state snapshot: record '" + name + "' has an unknown type");
    }
  }
  return writer.finish(fnv1a64(model.data(), model.size()));
}

ActionWindow episode_window(double fire_time_s, double shot_time_s, double lead_time_s, double dt_s,
                            uint32_t episode_steps, double lead_s, double dense_after_s, uint32_t dense_steps,
                            uint32_t sparse_steps) {
  const double inf = std::numeric_limits<double>::infinity();
  const double opens = std::min(std::isfinite(fire_time_s) ? fire_time_s : inf, shot_time_s);
  const double centre = std::isfinite(shot_time_s) ? shot_time_s : fire_time_s + lead_time_s;
  const uint32_t last = episode_steps - 1;
  ActionWindow w;
  w.first_step = std::isfinite(opens)
                     ? static_cast<uint32_t>(std::clamp(std::floor((opens - lead_s) / dt_s), 0.0, double(last)))
                     : 0;
  const double dense_end = std::isfinite(centre) ? (centre + dense_after_s) / dt_s : 0.0;
  for (uint32_t k = w.first_step; k < last;) {
    w.knots.push_back(k);
    k += double(k) < dense_end ? dense_steps : sparse_steps;
  }
  w.knots.push_back(last);
  return w;
}

EpisodeProblem::EpisodeProblem(const Scenario& scenario, PluginRegistry& registry,
                               std::span<const uint8_t> start_snapshot, uint32_t source_envs, uint32_t episode,
                               std::vector<Action> guess, ActionWindow window, const EpisodeProblemSetup& setup)
    : scenario_(scenario), guess_(std::move(guess)), window_(std::move(window)), setup_(setup) {
  const uint32_t steps = scenario_.timing.episode_steps;
  guess_.resize(steps, Action{0, 0, 0});
  scenario_.threads = 1;  // the environments are few and the batches short: one thread is faster here
  scenario_.num_envs = 1;
  VecEnv single(scenario_, registry, false);
  single.restore(replicate_environment(start_snapshot, source_envs, episode, single));
  shot_time_s_ = single.buffers().shot_time_s[0];
  EnvBuffers& b = single.buffers();
  for (uint32_t k = 0; k < window_.first_step; ++k) {
    const double* p = b.position_m.data();
    fixed_cost_ += setup_.objective == Objective::p_x ? p[0] * p[0] : p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    std::copy(guess_[k].begin(), guess_[k].end(), b.action.begin());
    single.step();
  }
  const double* p = b.position_m.data();  // the start of the window's first step: before any correction acts
  fixed_cost_ += setup_.objective == Objective::p_x ? p[0] * p[0] : p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
  window_snapshot_ = single.snapshot();
  const size_t parameters = parameter_count();
  scenario_.num_envs = setup_.batch_capacity ? setup_.batch_capacity : static_cast<uint32_t>(parameters + 1);
  batch_ = std::make_unique<VecEnv>(scenario_, registry, false);
  batch_snapshot_ = replicate_environment(window_snapshot_, 1, 0, *batch_);
  scenario_.num_envs = std::max(1u, setup_.trial_capacity);
  trial_ = std::make_unique<VecEnv>(scenario_, registry, false);
  trial_snapshot_ = replicate_environment(window_snapshot_, 1, 0, *trial_);
}

EpisodeProblem::~EpisodeProblem() = default;

double EpisodeProblem::correction(const Eigen::VectorXd& parameters, uint32_t step, int axis) const {
  const auto& knots = window_.knots;
  if (parameters.size() == 0 || step < knots.front()) return 0;
  const auto upper = std::upper_bound(knots.begin(), knots.end(), step);
  if (upper == knots.end()) return parameters[3 * (knots.size() - 1) + axis];
  const size_t j = static_cast<size_t>(upper - knots.begin()) - 1;
  const double f = double(step - knots[j]) / double(knots[j + 1] - knots[j]);
  return (1 - f) * parameters[3 * j + axis] + f * parameters[3 * (j + 1) + axis];
}

std::vector<Action> EpisodeProblem::actions(const Eigen::VectorXd& parameters) const {
  std::vector<Action> out = guess_;
  for (uint32_t k = window_.first_step; k < out.size(); ++k)
    for (int a = 0; a < 3; ++a)
      out[k][a] = static_cast<float>(std::clamp(double(guess_[k][a]) + correction(parameters, k, a), -1.0, 1.0));
  return out;
}

Eigen::VectorXd EpisodeProblem::signed_steps(double size) const {
  Eigen::VectorXd steps(static_cast<Eigen::Index>(parameter_count()));
  for (size_t j = 0; j < window_.knots.size(); ++j)
    for (int a = 0; a < 3; ++a) steps[static_cast<Eigen::Index>(3 * j + a)] = guess_[window_.knots[j]][a] > 0 ? -size : size;
  return steps;
}

double EpisodeProblem::objective_m(const Eigen::VectorXd& residual) const {
  const uint32_t steps = scenario_.timing.episode_steps;
  double sum = fixed_cost_;
  const Eigen::Index rows = static_cast<Eigen::Index>(steps - 1 - window_.first_step) * 3;
  for (Eigen::Index i = 0; i < rows; ++i)
    if (setup_.objective == Objective::p_norm || i % 3 == 0) sum += residual[i] * residual[i];
  return std::sqrt(sum / steps);
}

std::vector<Eigen::VectorXd> EpisodeProblem::evaluate(const std::vector<Eigen::VectorXd>& parameters) {
  std::vector<Eigen::VectorXd> out(parameters.size());
  const bool small = parameters.size() <= trial_->num_envs();
  VecEnv& env = small ? *trial_ : *batch_;
  const std::vector<uint8_t>& snapshot = small ? trial_snapshot_ : batch_snapshot_;
  for (size_t first = 0; first < parameters.size(); first += env.num_envs()) {
    env.restore(snapshot);
    fly(env, parameters, first, std::min<size_t>(env.num_envs(), parameters.size() - first), out);
  }
  return out;
}

void EpisodeProblem::fly(VecEnv& env, const std::vector<Eigen::VectorXd>& parameters, size_t first, size_t count,
                         std::vector<Eigen::VectorXd>& out) const {
  const uint32_t steps = scenario_.timing.episode_steps;
  const uint32_t axes = 3;
  const double side = setup_.objective == Objective::p_x ? setup_.side_axis_weight : 1.0;
  const bool aim = setup_.aim_limit_deg >= 0;
  const size_t rows = static_cast<size_t>(steps - 1 - window_.first_step) * axes + (aim ? 1 : 0);
  const double lost_m = scenario_.reward.max_error_m;
  const size_t shot_step = std::isfinite(shot_time_s_)
                               ? static_cast<size_t>(std::floor(shot_time_s_ / scenario_.timing.policy_dt_s + 1e-9))
                               : std::numeric_limits<size_t>::max();
  std::vector<uint8_t> lost(count, 0);
  std::vector<Eigen::Quaterniond> attitude_before(count);
  std::vector<Eigen::Vector3d> position_before(count);
  for (size_t i = 0; i < count; ++i) out[first + i] = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows));
  EnvBuffers& b = env.buffers();
  // Unused environments of the batch fly the start's actions.
  for (uint32_t k = window_.first_step; k + 1 < steps; ++k) {
    for (uint32_t e = 0; e < env.num_envs(); ++e)
      for (int a = 0; a < 3; ++a) {
        const double c = e < count ? correction(parameters[first + e], k, a) : 0.0;
        b.action[3 * e + a] = static_cast<float>(std::clamp(double(guess_[k][a]) + c, -1.0, 1.0));
      }
    if (aim && k == shot_step)
      for (size_t i = 0; i < count; ++i) {
        const double* q = &b.attitude_wxyz[4 * i];
        attitude_before[i] = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
        position_before[i] = Eigen::Vector3d(&b.position_m[3 * i]);
      }
    env.step();
    const size_t row = static_cast<size_t>(k - window_.first_step) * axes;
    for (size_t i = 0; i < count; ++i) {
      Eigen::VectorXd& r = out[first + i];
      if (!lost[i] && b.ended[i] != EpisodeEnd::running) lost[i] = 1;
      for (uint32_t j = 0; j < axes; ++j)
        r[static_cast<Eigen::Index>(row + j)] = (j ? side : 1.0) * (lost[i] ? lost_m : b.position_m[3 * i + j]);
      if (aim && k == shot_step) {
        const double f = std::clamp(shot_time_s_ / scenario_.timing.policy_dt_s - double(shot_step), 0.0, 1.0);
        const double* q = &b.attitude_wxyz[4 * i];
        const Eigen::Quaterniond qs =
            attitude_before[i].slerp(f, Eigen::Quaterniond(q[0], q[1], q[2], q[3])).normalized();
        const Eigen::Vector3d p = position_before[i] + f * (Eigen::Vector3d(&b.position_m[3 * i]) - position_before[i]);
        const AimAtShot at = aim_at_shot({qs.w(), qs.x(), qs.y(), qs.z()}, {p.x(), p.y(), p.z()}, scenario_.aim.direction,
                                         scenario_.aim.target_distance_m);
        const double beyond = lost[i] ? 180.0 : std::max(0.0, at.error_deg - setup_.aim_limit_deg);
        r[static_cast<Eigen::Index>(rows - 1)] = setup_.aim_weight_m_per_deg * beyond;
      }
    }
  }
}

}  // namespace recoil::bound
