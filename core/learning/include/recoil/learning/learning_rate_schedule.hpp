// The rl_games "adaptive" learning-rate rule: after each mini-epoch, shrink
// the step when the policy moved too far (KL above twice the threshold) and
// grow it when it barely moved (KL below half the threshold).
#pragma once

#include <cstdint>

namespace recoil::learning {

struct AdaptiveLearningRate {
  double kl_threshold = 0.016;
  double min_learning_rate = 1e-6;
  double max_learning_rate = 1e-2;
  double factor = 1.5;

  // kl > 2 threshold → max(lr / factor, min); kl < threshold / 2 → min(lr · factor, max); else lr.
  double next(double learning_rate, double kl) const;
};

// The learning-rate annealing of the last epochs (train.learning_rate_anneal_from_epoch):
// the factor on the ceiling (adaptive schedule) or on the rate (constant) for
// the update of epoch `epoch` (1-based, the epoch being trained). 1 up to
// from_epoch, then falling linearly to final_scale at the last epoch, so the
// last update is the smallest; from_epoch 0 means no annealing (always 1).
// Why: late in a training the checks' error moves 20-40 % from one check to
// the next at a ceiling the KL rule never leaves; smaller steps let the policy
// settle near its best instead of stepping across it.
struct LearningRateAnnealing {
  uint32_t from_epoch = 0;
  uint32_t epochs = 1;
  double final_scale = 0.1;

  double factor(uint32_t epoch) const;
};

}  // namespace recoil::learning
