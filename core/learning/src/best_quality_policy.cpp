#include "recoil/learning/best_quality_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <toml++/toml.h>

#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"

namespace recoil::learning {

namespace {

namespace fs = std::filesystem;

std::string policy_path(const std::string& out_dir) { return out_dir + "/policy_quality_best.pt"; }
std::string record_path(const std::string& out_dir) { return out_dir + "/policy_quality_best.toml"; }

void forget(const std::string& out_dir) {
  std::error_code ec;
  fs::remove(policy_path(out_dir), ec);
  fs::remove(record_path(out_dir), ec);
}

// A record's number: exact (%.17g) so that a resumed training compares as the
// unbroken one did, or nan (TOML's own spelling) when unknown.
std::string record_number(double value) {
  return std::isnan(value) ? "nan" : number_text(value, NumberFormat::significant(17));
}

}  // namespace

bool is_off_aim(double mean_aim_deg, double worst_aim_deg, const AimLimits& limits) {
  return (limits.max_mean_deg > 0 && mean_aim_deg > limits.max_mean_deg) ||
         (limits.max_worst_deg > 0 && worst_aim_deg > limits.max_worst_deg);
}

bool QualityTargets::any() const {
  if (p_x_m > 0 || p_norm_m > 0 || aim_error_deg > 0 || worst_aim_error_deg > 0) return true;
  for (double target : condition_p_norm_m)
    if (target > 0) return true;
  return false;
}

TargetRatio target_ratio(const QualityScore& check, const std::vector<double>& condition_p_norm_m,
                         const QualityTargets& targets, const std::vector<std::string>& condition_names) {
  TargetRatio worst;
  double ratio = -1;
  bool unknown = false;
  const auto against = [&](const std::string& name, double measured, double target) {
    if (!(target > 0)) return;
    if (std::isnan(measured)) {
      unknown = true;
    } else if (measured / target > ratio) {
      ratio = measured / target;
      worst.binding = name;
    }
  };
  against("p_x", check.p_x_m, targets.p_x_m);
  against("p_norm", check.p_norm_m, targets.p_norm_m);
  against("aim", check.aim_error_deg, targets.aim_error_deg);
  against("worst aim", check.worst_aim_error_deg, targets.worst_aim_error_deg);
  for (size_t i = 0; i < targets.condition_p_norm_m.size(); ++i)
    against(i < condition_names.size() ? condition_names[i] : "condition " + std::to_string(i + 1),
            i < condition_p_norm_m.size() ? condition_p_norm_m[i] : NAN, targets.condition_p_norm_m[i]);
  if (unknown || ratio < 0) return {};
  worst.ratio = ratio;
  return worst;
}

bool better_quality(const QualityScore& candidate, const QualityScore& best, QualityMetric metric) {
  if (candidate.lost != best.lost) return candidate.lost < best.lost;
  if (candidate.off_aim != best.off_aim) return best.off_aim;
  const auto value = [metric](const QualityScore& s) {
    switch (metric) {
      case QualityMetric::p_norm: return s.p_norm_m;
      case QualityMetric::target_ratio: return s.target_ratio;
      case QualityMetric::p_x: break;
    }
    return s.p_x_m;
  };
  if (std::isnan(value(candidate))) return false;
  if (std::isnan(value(best))) return true;
  return value(candidate) < value(best);
}

std::optional<QualityScore> read_best_quality_record(const std::string& out_dir) {
  const std::string path = record_path(out_dir);
  if (!fs::exists(path)) return std::nullopt;
  try {
    const toml::table record = toml::parse_file(path);
    const auto epoch = record["epoch"].value<int64_t>();
    const auto p_x = record["quality_p_x_m"].value<double>();
    const auto lost = record["quality_lost"].value<int64_t>();
    if (!epoch || !p_x || !lost || *epoch < 1 || *lost < 0)
      throw std::runtime_error(path + ": needs epoch, quality_p_x_m and quality_lost");
    QualityScore score{static_cast<uint32_t>(*epoch), *p_x, static_cast<uint32_t>(*lost)};
    score.aim_error_deg = record["quality_aim_error_deg"].value_or(score.aim_error_deg);
    score.off_aim = record["quality_off_aim"].value_or(false);
    score.p_norm_m = record["quality_p_norm_m"].value_or(score.p_norm_m);
    score.worst_aim_error_deg = record["quality_worst_aim_error_deg"].value_or(score.worst_aim_error_deg);
    score.target_ratio = record["quality_target_ratio"].value_or(score.target_ratio);
    return score;
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
}

BestQualityPolicy::BestQualityPolicy(std::string out_dir, uint32_t resumed_epoch, QualityMetric metric)
    : out_dir_(std::move(out_dir)), metric_(metric) {
  if (resumed_epoch > 0) best_ = read_best_quality_record(out_dir_);
  if (best_ && (best_->epoch > resumed_epoch || !fs::exists(policy_path(out_dir_)))) best_.reset();
  if (!best_) forget(out_dir_);
}

bool BestQualityPolicy::offer(const QualityScore& score, const std::string& checked_policy_file) {
  if (best_ && !better_quality(score, *best_, metric_)) {
    std::error_code ec;
    fs::remove(checked_policy_file, ec);
    return false;
  }
  fs::rename(checked_policy_file, policy_path(out_dir_));
  OutputFile record(record_path(out_dir_));
  record.stream() << "# The best quality check so far: policy_quality_best.pt is this epoch's policy, and\n"
                  << "# policy.pt is it once the training is done (fewest lost episodes, then on aim, then lowest train.quality_metric).\n"
                  << "epoch = " << score.epoch << "\nquality_p_x_m = " << record_number(score.p_x_m)
                  << "\nquality_lost = " << score.lost << "\nquality_aim_error_deg = " << record_number(score.aim_error_deg)
                  << "\nquality_off_aim = " << (score.off_aim ? "true" : "false")
                  << "\nquality_p_norm_m = " << record_number(score.p_norm_m)
                  << "\nquality_worst_aim_error_deg = " << record_number(score.worst_aim_error_deg)
                  << "\nquality_target_ratio = " << record_number(score.target_ratio) << "\n";
  record.commit();
  best_ = score;
  return true;
}

bool BestQualityPolicy::ship(const std::string& policy_file) const {
  if (!best_) return false;
  const std::string partial = policy_file + ".partial";
  fs::copy_file(policy_path(out_dir_), partial, fs::copy_options::overwrite_existing);
  fs::rename(partial, policy_file);
  return true;
}

}  // namespace recoil::learning
