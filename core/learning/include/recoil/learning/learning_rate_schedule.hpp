// The rl_games "adaptive" learning-rate rule: after each mini-epoch, shrink
// the step when the policy moved too far (KL above twice the threshold) and
// grow it when it barely moved (KL below half the threshold).
#pragma once

namespace recoil::learning {

struct AdaptiveLearningRate {
  double kl_threshold = 0.016;
  double min_learning_rate = 1e-6;
  double max_learning_rate = 1e-2;
  double factor = 1.5;

  // kl > 2 threshold → max(lr / factor, min); kl < threshold / 2 → min(lr · factor, max); else lr.
  double next(double learning_rate, double kl) const;
};

}  // namespace recoil::learning
