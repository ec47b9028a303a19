// The best mean-action evaluation of a training (train.eval_every) and its
// policy: the higher eval_return is better; on a tie the earlier epoch stays.
//
// Files in the training's folder:
//   policy_best.pt    the best evaluation's policy
//   policy_best.toml  its epoch, eval_return (%.9g) and eval_episodes
// The best score is held as a value; the record is read only once, when a
// training resumes. No libtorch here: the caller writes the policy file.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace recoil::learning {

struct EvaluationScore {
  uint32_t epoch = 0;
  double eval_return = 0;  // mean return of the evaluation's episodes
};

class BestEvaluationPolicy {
 public:
  // Starts from out_dir's record when resuming after epoch `resumed_epoch`
  // (a record of a later epoch, or one without its policy file, is
  // forgotten: the resumed run evaluates again); a fresh training
  // (resumed_epoch 0) forgets any record and its policy.
  BestEvaluationPolicy(std::string out_dir, uint32_t resumed_epoch, uint32_t eval_episodes);

  // Takes an evaluation: when it beats the best so far, `save_policy` writes
  // the epoch's policy to the path it is given (policy_best.pt), the record
  // is rewritten and true is returned.
  bool offer(const EvaluationScore& score, const std::function<void(const std::string& path)>& save_policy);

  const std::optional<EvaluationScore>& best() const { return best_; }

 private:
  std::string out_dir_;
  uint32_t eval_episodes_;
  std::optional<EvaluationScore> best_;
};

// out_dir/policy_best.toml as recorded; nullopt when there is none or it
// cannot be read (it is then written again at the next best evaluation).
std::optional<EvaluationScore> read_best_evaluation_record(const std::string& out_dir);

}  // namespace recoil::learning
