// The best quality check of a training (train.quality_scenario) and its
// policy: what `recoil train` ships as policy.pt when quality checks are on.
//
// The order of checks: fewer lost episodes first, then a check on aim
// before one off aim (train.quality_max_aim_error_deg), then the lower mean
// p_x, or ‖p‖ with train.quality_metric = "p_norm", or the target ratio with
// "target_ratio" (train.quality_targets; a NaN counts as the worst); on a tie the earlier epoch stays. So a
// check with nothing lost beats every check that lost episodes, and when
// every check lost some, the one that lost the fewest (then the lowest p_x)
// is the best. Off aim ranks after p_x would: a field policy that holds the
// shot but points the jet 20° off is no field policy. The check that meets train.stop_at_p_x_m is always the best
// so far: every earlier check with nothing lost had a p_x above the target.
//
// Files in the training's folder:
//   policy_quality_best.pt    the best check's policy, as that check flew it
//   policy_quality_best.toml  its epoch, p_x (exact, %.17g), lost episodes, aim
//                             error, whether it was off aim, ‖p‖, the worst
//                             episode's aim and the target ratio (a record
//                             without the later ones: NaN, on aim, NaN, ...)
// No libtorch here: the policy file is moved and copied as a file.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace recoil::learning {

struct QualityScore {
  uint32_t epoch = 0;
  double p_x_m = 0;   // mean over the check's episodes
  uint32_t lost = 0;  // episodes that left the error bound (with train.quality_conditions: theirs too)
  double aim_error_deg = std::numeric_limits<double>::quiet_NaN();  // mean over the protocol's episodes with a shot
  bool off_aim = false;  // above an aim limit (is_off_aim)
  double p_norm_m = std::numeric_limits<double>::quiet_NaN();  // mean ‖p‖ over the protocol's episodes
  double worst_aim_error_deg = std::numeric_limits<double>::quiet_NaN();  // largest over the protocol's episodes
  double target_ratio = std::numeric_limits<double>::quiet_NaN();  // target_ratio(); NaN without targets
  std::string binding_target{};  // the target it misses by most (TargetRatio::binding); not recorded
};

// train.quality_targets: what a check should reach, each 0 = no target.
// The check's target ratio is the largest measured / target over the targets
// set: at most 1 when it meets every one, and ranked on it a check that
// misses its worst target by 10 % beats one that meets all but one and
// misses that by 30 %. So a user states the acceptance bar once and the
// selection picks the check nearest to all of it, not the best on one number.
struct QualityTargets {
  double p_x_m = 0;                // mean p_x over the protocol's episodes
  double p_norm_m = 0;             // mean ‖p‖ over them
  double aim_error_deg = 0;        // mean aim error at the shot
  double worst_aim_error_deg = 0;  // the worst episode's
  // One per train.quality_conditions, in its order: that condition's mean ‖p‖ (0: none).
  std::vector<double> condition_p_norm_m;
  bool any() const;
};

// The largest measured / target over the targets set (condition_p_norm_m: each
// condition's mean ‖p‖, condition_names its text, both in
// train.quality_conditions' order), and which target it is: the one to work
// on. ratio NaN (binding "") when no target is set or a targeted value is
// unknown (NaN), e.g. an aim without shots; on a tie the first in the order
// p_x, ‖p‖, aim, worst aim, conditions.
struct TargetRatio {
  double ratio = std::numeric_limits<double>::quiet_NaN();
  std::string binding;  // "p_x", "p_norm", "aim", "worst aim" or the condition's text
};
TargetRatio target_ratio(const QualityScore& check, const std::vector<double>& condition_p_norm_m,
                         const QualityTargets& targets, const std::vector<std::string>& condition_names = {});

// The aim limits of train.quality_max_aim_error_deg (the mean over the
// protocol's episodes) and train.quality_max_worst_aim_error_deg (the worst
// episode); 0: no limit.
struct AimLimits {
  double max_mean_deg = 0;
  double max_worst_deg = 0;
};

// Whether a check is off aim: above either limit. An unknown aim (NaN) is above none.
bool is_off_aim(double mean_aim_deg, double worst_aim_deg, const AimLimits& limits);

// What ranks checks with as few lost and the same aim: train.quality_metric.
// p_norm cannot trade one axis for another (a policy that climbs after the
// shot to hold x ranks by its height error too).
enum class QualityMetric { p_x, p_norm, target_ratio };

// True when `candidate` is a better check than `best` (the order above).
bool better_quality(const QualityScore& candidate, const QualityScore& best,
                    QualityMetric metric = QualityMetric::p_x);

class BestQualityPolicy {
 public:
  // Starts from out_dir's record, if any, when resuming after epoch
  // `resumed_epoch` (a record of a later epoch, written by a run that did not
  // reach its next checkpoint, is forgotten: the resumed run checks again);
  // a fresh training (resumed_epoch 0) forgets any record.
  BestQualityPolicy(std::string out_dir, uint32_t resumed_epoch, QualityMetric metric = QualityMetric::p_x);

  // Takes a check and the policy file it flew: kept as the best when it is
  // better than the best so far (true), else removed.
  bool offer(const QualityScore& score, const std::string& checked_policy_file);

  const std::optional<QualityScore>& best() const { return best_; }

  // Copies the best check's policy to `policy_file`; false (nothing written) when no check yet.
  bool ship(const std::string& policy_file) const;

 private:
  std::string out_dir_;
  QualityMetric metric_;
  std::optional<QualityScore> best_;
};

// out_dir/policy_quality_best.toml as recorded; nullopt when there is none.
// Throws std::runtime_error naming the file when it cannot be read.
std::optional<QualityScore> read_best_quality_record(const std::string& out_dir);

}  // namespace recoil::learning
