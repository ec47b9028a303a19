// libFuzzer target: recoil_impulse's tabulated force curve reader (the
// text of a curve_file). An accepted curve must be one the plugin can fly:
// time from 0, increasing, at most 1 s; forces normalised to [-1, 1] with 1
// at the peak; and a finite integral over any part of it. Anything but
// std::invalid_argument (a crash, a sanitizer report, another exception, a
// broken promise) is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "force_curve.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  recoil::plugins::ForceCurve curve;
  try {
    curve = recoil::plugins::parse_force_curve(text, "fuzz.csv");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  if (curve.time_s.size() < 2 || curve.time_s.size() != curve.force.size() || curve.time_s[0] != 0.0 ||
      curve.duration_s() > 1.0)
    std::abort();
  double largest = 0.0;
  for (size_t i = 0; i < curve.force.size(); ++i) {
    if (i > 0 && !(curve.time_s[i] > curve.time_s[i - 1])) std::abort();
    if (!(std::abs(curve.force[i]) <= 1.0)) std::abort();
    largest = std::max(largest, std::abs(curve.force[i]));
  }
  if (largest != 1.0) std::abort();
  // Over the whole curve and over pieces that start and end between its points.
  // |f| <= 1 bounds the integral by the duration, up to the rounding of a sum
  // of n pieces (a flat curve at 0, 1 ms, 10 ms sums to 0.010000000000000002).
  const double whole = curve.integral(0.0, curve.duration_s());
  const double rounding = 4.0 * static_cast<double>(curve.time_s.size()) * std::numeric_limits<double>::epsilon();
  if (!std::isfinite(whole) || std::abs(whole) > curve.duration_s() * (1.0 + rounding)) std::abort();
  for (size_t i = 0; i + 1 < curve.time_s.size() && i < 64; ++i) {
    const double from = curve.time_s[i] + 0.3 * (curve.time_s[i + 1] - curve.time_s[i]);
    if (!std::isfinite(curve.integral(from, curve.duration_s()))) std::abort();
  }
  return 0;
}
