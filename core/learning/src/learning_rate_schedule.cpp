#include "recoil/learning/learning_rate_schedule.hpp"

#include <algorithm>

namespace recoil::learning {

double AdaptiveLearningRate::next(double learning_rate, double kl) const {
  if (kl > 2.0 * kl_threshold) return std::max(learning_rate / factor, min_learning_rate);
  if (kl < 0.5 * kl_threshold) return std::min(learning_rate * factor, max_learning_rate);
  return learning_rate;
}

double LearningRateAnnealing::factor(uint32_t epoch) const {
  if (from_epoch == 0 || epoch <= from_epoch || epochs <= from_epoch) return 1.0;
  const double progress = std::min(1.0, static_cast<double>(epoch - from_epoch) / (epochs - from_epoch));
  return 1.0 - (1.0 - final_scale) * progress;
}

}  // namespace recoil::learning
