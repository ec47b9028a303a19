// Typed, checked reading of one TOML table: every key read is range-checked,
// copied into a resolved table (defaults included), and any key nobody read is
// an error with a did-you-mean. Locations are "file:line: dotted.key".
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"

namespace recoil {

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;  // "must be > min" rather than ">="
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Range between(double lo, double hi) { return {lo, hi, false}; }
};

class TableReader {
 public:
  // `table` may be null (an absent section reads as empty). `prefix` is the
  // dotted path of the table ("airframe"), "" for the root.
  TableReader(const toml::table* table, std::string prefix, std::string file, Diagnostics& diagnostics,
              toml::table& resolved);

  double number(std::string_view key, double default_value, Range range = {});
  int64_t integer(std::string_view key, int64_t default_value, Range range = {});
  bool boolean(std::string_view key, bool default_value);
  std::string text(std::string_view key, std::string default_value, const std::vector<std::string>& allowed = {});
  std::array<double, 3> vec3(std::string_view key, std::array<double, 3> default_value, Range range = {});
  // [min, max]: two numbers, each in `range`, min <= max (a reversed range is an error).
  std::array<double, 2> range(std::string_view key, std::array<double, 2> default_value, Range range = {});
  std::vector<std::string> text_list(std::string_view key);
  // A sub-table read by its own reader; absent → empty.
  TableReader child(std::string_view key);
  // A sub-table taken whole (plugin configuration), checked elsewhere.
  const toml::table* take_table(std::string_view key);
  // A key taken as it is (opaque sections owned by other commands).
  void accept(std::string_view key);
  // A key the caller parses itself (null if absent); it records the meaning with resolve().
  const toml::node* take(std::string_view key) { return lookup(key); }
  template <class T>
  void resolve(std::string_view key, T&& value) {
    resolved_.insert_or_assign(key, std::forward<T>(value));
  }
  const std::string& file() const { return file_; }

  // Reports every key that no call above asked for.
  void finish();

  std::string location(std::string_view key) const;  // "file:line: prefix.key"
  // Where each key came from ("file:line", "--set"), recorded when the table
  // was read: for a table that was copied since, which drops its lines.
  void use_origins(const std::map<std::string, std::string>* origins) { origins_ = origins; }
  const std::string& prefix() const { return prefix_; }

 private:
  const toml::node* lookup(std::string_view key);
  std::string dotted(std::string_view key) const;
  std::string where(std::string_view key, const toml::node& node) const;
  // `shown`: an integer as the message prints it, its bounds then whole too ("": a number).
  bool check_range(std::string_view key, double value, Range range, const std::string& shown = "");

  const toml::table* table_;
  std::string prefix_;
  std::string file_;
  Diagnostics& diagnostics_;
  toml::table& resolved_;
  std::vector<std::string> known_keys_;
  const std::map<std::string, std::string>* origins_ = nullptr;
};

// "file:line" of a node; the option (\"--set\") for a value an option gave;
// the file alone for a copied node (toml++ drops the line of a copy).
std::string node_location(const std::string& file, const toml::node& node);

// `text` (the contents of `file`) as a TOML document; a ScenarioError
// "file:line:column: malformed TOML: why" if it is none.
toml::table parse_toml_document(const std::string& text, const std::string& file);

}  // namespace recoil
