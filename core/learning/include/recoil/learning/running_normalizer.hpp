// Running mean and variance of a vector quantity (observations, returns),
// merged batch by batch with the parallel formula of Chan, Golub and LeVeque
// (1979): each batch is reduced exactly in two passes, then combined with the
// totals so far. Double precision throughout; the result does not depend on
// how the data were split into batches beyond rounding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace recoil::learning {

class RunningNormalizer {
 public:
  explicit RunningNormalizer(size_t width = 1);

  // Adds `rows` rows of width() floats, row-major.
  void update(const float* data, size_t rows);

  size_t width() const { return mean_.size(); }
  double count() const { return count_; }
  const std::vector<double>& mean() const { return mean_; }
  // Population variance; 1 before any data (normalising is then the identity).
  std::vector<double> variance() const;
  // Sum of squared deviations from the mean (for checkpoints).
  const std::vector<double>& squared_deviations() const { return squared_deviations_; }

  // Restores a saved state; throws std::invalid_argument on inconsistent sizes.
  void restore(double count, std::vector<double> mean, std::vector<double> squared_deviations);

 private:
  double count_ = 0;
  std::vector<double> mean_, squared_deviations_;
};

}  // namespace recoil::learning
