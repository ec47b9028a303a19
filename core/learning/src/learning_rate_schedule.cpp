#include "recoil/learning/learning_rate_schedule.hpp"

#include <algorithm>

namespace recoil::learning {

double AdaptiveLearningRate::next(double learning_rate, double kl) const {
  if (kl > 2.0 * kl_threshold) return std::max(learning_rate / factor, min_learning_rate);
  if (kl < 0.5 * kl_threshold) return std::min(learning_rate * factor, max_learning_rate);
  return learning_rate;
}

}  // namespace recoil::learning
