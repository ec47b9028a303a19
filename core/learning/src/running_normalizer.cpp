#include "recoil/learning/running_normalizer.hpp"

#include <stdexcept>

namespace recoil::learning {

RunningNormalizer::RunningNormalizer(size_t width) : mean_(width, 0.0), squared_deviations_(width, 0.0) {}

void RunningNormalizer::update(const float* data, size_t rows) {
  if (rows == 0) return;
  const size_t w = width();
  std::vector<double> batch_mean(w, 0.0), batch_m2(w, 0.0);
  for (size_t r = 0; r < rows; ++r)
    for (size_t k = 0; k < w; ++k) batch_mean[k] += data[r * w + k];
  for (size_t k = 0; k < w; ++k) batch_mean[k] /= static_cast<double>(rows);
  for (size_t r = 0; r < rows; ++r)
    for (size_t k = 0; k < w; ++k) {
      const double d = data[r * w + k] - batch_mean[k];
      batch_m2[k] += d * d;
    }
  const double n_a = count_, n_b = static_cast<double>(rows), n = n_a + n_b;
  for (size_t k = 0; k < w; ++k) {
    const double delta = batch_mean[k] - mean_[k];
    mean_[k] += delta * n_b / n;
    squared_deviations_[k] += batch_m2[k] + delta * delta * n_a * n_b / n;
  }
  count_ = n;
}

std::vector<double> RunningNormalizer::variance() const {
  std::vector<double> v(width(), 1.0);
  if (count_ > 0)
    for (size_t k = 0; k < width(); ++k) v[k] = squared_deviations_[k] / count_;
  return v;
}

void RunningNormalizer::restore(double count, std::vector<double> mean, std::vector<double> squared_deviations) {
  if (mean.size() != width() || squared_deviations.size() != width() || !(count >= 0))
    throw std::invalid_argument("running normaliser: saved statistics have width " + std::to_string(mean.size()) +
                                ", expected " + std::to_string(width()));
  count_ = count;
  mean_ = std::move(mean);
  squared_deviations_ = std::move(squared_deviations);
}

}  // namespace recoil::learning
