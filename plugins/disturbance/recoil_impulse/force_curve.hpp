// The tabulated force curve of recoil_impulse's profile "tabulated": a CSV
// file of time_s,force_n rows (docs/scenarios.md), read once per plugin
// instance. Split from the plugin so that the fuzz tests drive the parser.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace recoil::plugins {

// A force curve, linear between its points and 0 outside them, divided by its
// force of largest magnitude (so 1 there): scaled by each shot's drawn peak.
struct ForceCurve {
  std::vector<double> time_s, force;  // force: normalised

  double duration_s() const { return time_s.empty() ? 0.0 : time_s.back(); }

  // Exact integral of the normalised curve over [from_s, to_s].
  double integral(double from_s, double to_s) const {
    double sum = 0.0;
    for (size_t i = 0; i + 1 < time_s.size(); ++i) {
      const double a = std::max(from_s, time_s[i]), b = std::min(to_s, time_s[i + 1]);
      if (b <= a) continue;
      const double slope = (force[i + 1] - force[i]) / (time_s[i + 1] - time_s[i]);
      const double fa = force[i] + slope * (a - time_s[i]), fb = force[i] + slope * (b - time_s[i]);
      sum += 0.5 * (fa + fb) * (b - a);  // the trapezoid is exact for a linear piece
    }
    return sum;
  }
};

// The shortest step between two points of a curve (s).
inline constexpr double kMinCurveStepS = 1e-9;

// The curve from the file's text; `name` is the file in messages
// ("NAME:LINE: what is wrong"). Throws std::invalid_argument.
ForceCurve parse_force_curve(const std::string& text, const std::string& name);

// The curve from `file` (relative to base_dir unless absolute), a regular file
// of at most kMaxCurveFileBytes (recoil/core/input_file.hpp).
ForceCurve read_force_curve(const std::string& file, const std::string& base_dir);

}  // namespace recoil::plugins
