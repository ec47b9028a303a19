// Text helpers shared by the C writers (c_export.cpp, c_header.cpp,
// px4_module.cpp): numbers as C literals, comment-safe text, network facts.
#pragma once

#include <algorithm>
#include <charconv>
#include <ostream>
#include <string>

#include "recoil/core/number_text.hpp"
#include "recoil/deploy/c_export.hpp"
#include "recoil/deploy/dense_policy.hpp"

namespace recoil::deploy::c_text {

inline std::string number(double value) { return number_text(value); }

// A double as a C constant: always with a '.' or an exponent ("30.0", "0.01").
inline std::string c_double_literal(double value) {
  std::string text = number(value);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

// Comment text must not close the comment.
inline std::string comment_safe(std::string text) {
  for (size_t at = text.find("*/"); at != std::string::npos; at = text.find("*/", at)) text.replace(at, 2, "* /");
  return text;
}

inline std::string network_shape(const DensePolicy& p) {
  std::string shape = std::to_string(p.observation_size);
  for (const DenseLayer& layer : p.layers) shape += " -> " + std::to_string(layer.outputs);
  return shape;
}

inline int64_t parameter_count(const DensePolicy& p) {
  int64_t count = 0;
  for (const DenseLayer& layer : p.layers) count += layer.outputs * (layer.inputs + 1);
  return count;
}

inline int64_t widest_layer(const DensePolicy& p) {
  int64_t widest = 0;
  for (const DenseLayer& layer : p.layers) widest = std::max(widest, layer.outputs);
  return widest;
}

inline std::string file_name_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

inline void write_floats(std::ostream& out, const float* values, int64_t count, const char* indent) {
  for (int64_t k = 0; k < count; ++k) {
    if (k % 8 == 0) out << (k ? ",\n" : "") << indent;
    else out << ", ";
    out << c_float_literal(values[k]);
  }
}

}  // namespace recoil::deploy::c_text
