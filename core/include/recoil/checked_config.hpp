// Config and setup checks for plugins, installed with the SDK
// (#include "recoil/checked_config.hpp"); the first-party plugins use them.
//
// The host already checks types and the declared [min, max] of every key, but
// a plugin must not rely on one particular host (a test fixture, a future
// host, a hand-written caller), so each constructor re-checks what it reads
// against its own key table: one source for the ranges, and an
// std::invalid_argument that names the key when a value is out of range.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "recoil/sdk.hpp"

namespace recoil::plugins {

// The declared key `name` in `keys`; std::logic_error if it is not declared
// (a bug in the plugin, not in the user's config).
template <std::size_t KeyCount>
const recoil_config_key& declared_key(const recoil_config_key (&keys)[KeyCount], const char* name) {
  for (const recoil_config_key& key : keys)
    if (std::strcmp(key.name, name) == 0) return key;
  throw std::logic_error(std::string("plugin reads undeclared config key '") + name + "'");
}

// Shortest round-trip-ish text of a number for messages ("0.0001", not "0.000100").
inline std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

// Appends rather than "[" + text: GCC 12 warns falsely (-Wrestrict, PR 105329)
// on a literal prepended to a std::string temporary.
inline std::string range_text(const recoil_config_key& key) {
  std::string text = "[";
  text += number_text(key.min_value);
  text += ", ";
  text += number_text(key.max_value);
  text += "]";
  return text;
}

// A NUMBER key, checked finite and inside its declared range.
template <std::size_t KeyCount>
double checked_number(const sdk::Config& config, const recoil_config_key (&keys)[KeyCount], const char* name) {
  const recoil_config_key& key = declared_key(keys, name);
  const double value = config.number(name);
  if (!std::isfinite(value) || value < key.min_value || value > key.max_value)
    throw std::invalid_argument("config key '" + std::string(name) + "' = " + number_text(value) +
                                " is outside its range " + range_text(key));
  return value;
}

// An INTEGER key, checked integral and inside its declared range.
template <std::size_t KeyCount>
int64_t checked_integer(const sdk::Config& config, const recoil_config_key (&keys)[KeyCount], const char* name) {
  const double value = checked_number(config, keys, name);
  if (value != std::floor(value))
    throw std::invalid_argument("config key '" + std::string(name) + "' = " + number_text(value) +
                                " must be an integer");
  return static_cast<int64_t>(value);
}

// A setup field the plugin divides by or takes a square root of.
inline double positive_setup_value(double value, const char* field) {
  if (!(std::isfinite(value) && value > 0.0))
    throw std::invalid_argument(std::string("setup.") + field + " = " + number_text(value) + " must be > 0");
  return value;
}

}  // namespace recoil::plugins
