#include "recoil/learning/best_evaluation_policy.hpp"

#include <filesystem>
#include <limits>

#include <toml++/toml.h>

#include "recoil/core/input_file.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/learning/train_log.hpp"

namespace recoil::learning {

namespace {

namespace fs = std::filesystem;

std::string policy_path(const std::string& out_dir) { return out_dir + "/policy_best.pt"; }
std::string record_path(const std::string& out_dir) { return out_dir + "/policy_best.toml"; }

}  // namespace

std::optional<EvaluationScore> read_best_evaluation_record(const std::string& out_dir) {
  const std::string path = record_path(out_dir);
  if (!fs::exists(path)) return std::nullopt;
  try {
    const toml::table record = toml::parse(read_input_file(path, "best-policy record", kMaxScenarioFileBytes), path);
    const auto epoch = record["epoch"].value<int64_t>();
    const auto eval_return = record["eval_return"].value<double>();
    if (!epoch || !eval_return || *epoch < 1) return std::nullopt;
    return EvaluationScore{static_cast<uint32_t>(*epoch), *eval_return};
  } catch (const toml::parse_error&) {
    return std::nullopt;
  }
}

BestEvaluationPolicy::BestEvaluationPolicy(std::string out_dir, uint32_t resumed_epoch, uint32_t eval_episodes)
    : out_dir_(std::move(out_dir)), eval_episodes_(eval_episodes) {
  if (resumed_epoch > 0) best_ = read_best_evaluation_record(out_dir_);
  if (best_ && (best_->epoch > resumed_epoch || !fs::exists(policy_path(out_dir_)))) best_.reset();
  if (!best_) {
    std::error_code ec;
    fs::remove(policy_path(out_dir_), ec);
    fs::remove(record_path(out_dir_), ec);
  }
}

bool BestEvaluationPolicy::offer(const EvaluationScore& score,
                                 const std::function<void(const std::string& path)>& save_policy) {
  const double best = best_ ? best_->eval_return : -std::numeric_limits<double>::infinity();
  if (!(score.eval_return > best)) return false;  // NaN never is
  save_policy(policy_path(out_dir_));
  OutputFile record(record_path(out_dir_));
  record.stream() << "# The best deterministic evaluation so far: policy_best.pt is this epoch's policy.\n"
                  << "epoch = " << score.epoch << "\neval_return = " << train_log_number(score.eval_return)
                  << "\neval_episodes = " << eval_episodes_ << "\n";
  record.commit();
  best_ = score;
  return true;
}

}  // namespace recoil::learning
