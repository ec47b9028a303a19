#include "force_curve.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "recoil/core/input_file.hpp"

namespace recoil::plugins {

ForceCurve parse_force_curve(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  ForceCurve curve;
  std::string line;
  int number = 0;
  bool header = false;
  double peak = 0.0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    if (!header) {
      if (line != "time_s,force_n") throw std::invalid_argument(where + "expected the header 'time_s,force_n'");
      header = true;
      continue;
    }
    std::istringstream cells(line);
    double t = 0, f = 0;
    char comma = 0;
    std::string rest;
    if (!(cells >> t >> comma >> f) || comma != ',' || (cells >> rest))
      throw std::invalid_argument(where + "expected two numbers 'time_s,force_n', got '" +
                                  (line.size() > 80 ? line.substr(0, 80) + "..." : line) + "'");
    if (!std::isfinite(t) || !std::isfinite(f)) throw std::invalid_argument(where + "values must be finite");
    if (curve.time_s.empty() ? t != 0.0 : t <= curve.time_s.back())
      throw std::invalid_argument(where + (curve.time_s.empty() ? "the curve must start at time_s = 0"
                                                                : "time_s must increase strictly"));
    // A shorter step makes the slope between the points overflow (a NaN force).
    if (!curve.time_s.empty() && t - curve.time_s.back() < kMinCurveStepS)
      throw std::invalid_argument(where + "time_s must increase by at least 1e-9 s from the row before");
    curve.time_s.push_back(t);
    curve.force.push_back(f);
    if (std::abs(f) > std::abs(peak)) peak = f;
  }
  if (curve.time_s.size() < 2) throw std::invalid_argument(name + ": a force curve needs at least two points");
  if (curve.time_s.back() > 1.0) throw std::invalid_argument(name + ": a shot longer than 1 s is not a recoil");
  if (peak == 0.0) throw std::invalid_argument(name + ": the force is zero throughout");
  // 1 at the peak: the drawn peak (negative, a push backwards) then sets sign
  // and size, and a rebound of the other sign keeps its share.
  for (double& f : curve.force) f /= peak;
  return curve;
}

ForceCurve read_force_curve(const std::string& file, const std::string& base_dir) {
  if (file.empty())
    throw std::invalid_argument("config key 'curve_file' must name a CSV file of time_s,force_n for profile \"tabulated\"");
  std::filesystem::path path(file);
  if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
  const std::string name = path.lexically_normal().string();
  std::string text;
  try {
    text = read_input_file(name, "force curve file", kMaxCurveFileBytes, /*allow_empty=*/true);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(std::string("config key 'curve_file': ") + e.what());
  }
  return parse_force_curve(text, name);
}

}  // namespace recoil::plugins
