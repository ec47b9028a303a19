#include "recoil/core/table_reader.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "recoil/core/number_text.hpp"

namespace recoil {

namespace {
std::string format_number(double value) { return number_text(value, NumberFormat::significant(6)); }

// An integer key's bounds are shown whole ("[1, 1048576]", not "1.04858e+06").
std::string format_bound(double value, bool integral) {
  if (integral && std::abs(value) < 9e15) return std::to_string(static_cast<int64_t>(value));
  return format_number(value);
}

std::string describe_range(Range range, bool integral) {
  const bool has_min = std::isfinite(range.min);
  const bool has_max = std::isfinite(range.max);
  if (has_min && has_max)
    return std::string("must be in ") + (range.min_exclusive ? "(" : "[") + format_bound(range.min, integral) + ", " +
           format_bound(range.max, integral) + "]";
  if (has_min)
    return std::string("must be ") + (range.min_exclusive ? "> " : ">= ") + format_bound(range.min, integral);
  return "must be <= " + format_bound(range.max, integral);
}

// A TOML number as a double. toml++'s value<double>() refuses an integer a
// double cannot hold exactly (beyond 2^53), which would let it pass unchecked;
// rounded, it meets the range check like any other number.
std::optional<double> number_value(const toml::node& node) {
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = node.as_floating_point()) return f->get();
  return std::nullopt;
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}
}  // namespace

std::string node_location(const std::string& file, const toml::node& node) {
  const auto line = node.source().begin.line;
  const auto& path = node.source().path;
  // A value given by an option carries the option as its source (labelled_value).
  // A world file's value (its path ends in .toml; an option's label starts with "--"): its own file and line.
  if (line != 0 && path && path->ends_with(".toml") && !path->starts_with("--") && *path != file)
    return *path + ":" + std::to_string(line);
  if (line != 0 && path && !path->empty() && *path != file) return *path;
  if (line == 0) return file;  // a copy, whose line toml++ dropped
  return file + ":" + std::to_string(line);
}

TableReader::TableReader(const toml::table* table, std::string prefix, std::string file, Diagnostics& diagnostics,
                         toml::table& resolved)
    : table_(table), prefix_(std::move(prefix)), file_(std::move(file)), diagnostics_(diagnostics),
      resolved_(resolved) {}

std::string TableReader::dotted(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

std::string TableReader::where(std::string_view key, const toml::node& node) const {
  if (origins_)
    if (const auto it = origins_->find(std::string(key)); it != origins_->end()) return it->second;
  return node_location(file_, node);
}

std::string TableReader::location(std::string_view key) const {
  const toml::node* node = table_ ? table_->get(key) : nullptr;
  if (node) return where(key, *node) + ": " + dotted(key);
  if (table_ && table_->source().begin.line != 0)
    return file_ + ":" + std::to_string(table_->source().begin.line) + ": " + dotted(key);
  return file_ + ": " + dotted(key);
}

const toml::node* TableReader::lookup(std::string_view key) {
  known_keys_.emplace_back(key);
  return table_ ? table_->get(key) : nullptr;
}

bool TableReader::check_range(std::string_view key, double value, Range range, const std::string& shown) {
  const bool below = range.min_exclusive ? !(value > range.min) : !(value >= range.min);
  if (!std::isfinite(value) || below || value > range.max) {
    diagnostics_.error(location(key) + ": " + describe_range(range, !shown.empty()) + ", got " +
                       (shown.empty() ? format_number(value) : shown));
    return false;
  }
  return true;
}

double TableReader::number(std::string_view key, double default_value, Range range) {
  double value = default_value;
  if (const toml::node* node = lookup(key)) {
    if (const auto f = number_value(*node)) {
      value = *f;
      check_range(key, value, range);
    } else {
      diagnostics_.error(location(key) + ": expected a number, got " + type_name(*node));
    }
  }
  resolved_.insert_or_assign(key, value);
  return value;
}

int64_t TableReader::integer(std::string_view key, int64_t default_value, Range range) {
  int64_t value = default_value;
  if (const toml::node* node = lookup(key)) {
    if (node->is_integer()) {
      value = node->as_integer()->get();
      // Checked as a double (exact up to 2^53; beyond, every range here is
      // exceeded) and shown exactly.
      if (!check_range(key, static_cast<double>(value), range, std::to_string(value))) value = default_value;
    } else {
      diagnostics_.error(location(key) + ": expected an integer, got " + type_name(*node));
    }
  }
  resolved_.insert_or_assign(key, value);
  return value;
}

bool TableReader::boolean(std::string_view key, bool default_value) {
  bool value = default_value;
  if (const toml::node* node = lookup(key)) {
    if (node->is_boolean())
      value = node->as_boolean()->get();
    else
      diagnostics_.error(location(key) + ": expected true or false, got " + type_name(*node));
  }
  resolved_.insert_or_assign(key, value);
  return value;
}

std::string TableReader::text(std::string_view key, std::string default_value, const std::vector<std::string>& allowed) {
  std::string value = std::move(default_value);
  if (const toml::node* node = lookup(key)) {
    if (node->is_string()) {
      value = node->as_string()->get();
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
        diagnostics_.error(location(key) + ": \"" + value + "\" is not one of " + list);
      }
    } else {
      diagnostics_.error(location(key) + ": expected a string, got " + type_name(*node));
    }
  }
  resolved_.insert_or_assign(key, value);
  return value;
}

std::array<double, 3> TableReader::vec3(std::string_view key, std::array<double, 3> default_value, Range range) {
  std::array<double, 3> value = default_value;
  if (const toml::node* node = lookup(key)) {
    const toml::array* array = node->as_array();
    bool ok = array && array->size() == 3;
    for (size_t i = 0; ok && i < 3; ++i) ok = (*array)[i].is_number();
    if (!ok) {
      diagnostics_.error(location(key) + ": expected an array of 3 numbers");
    } else {
      for (size_t i = 0; i < 3; ++i) value[i] = *number_value((*array)[i]);
      for (double v : value)
        if (!check_range(key, v, range)) {
          value = default_value;  // an error: callers never see the value out of range
          break;
        }
    }
  }
  resolved_.insert_or_assign(key, toml::array{value[0], value[1], value[2]});
  return value;
}

std::array<double, 2> TableReader::range(std::string_view key, std::array<double, 2> default_value, Range range) {
  std::array<double, 2> value = default_value;
  if (const toml::node* node = lookup(key)) {
    const toml::array* array = node->as_array();
    bool ok = array && array->size() == 2;
    for (size_t i = 0; ok && i < 2; ++i) ok = (*array)[i].is_number();
    if (!ok) {
      diagnostics_.error(location(key) + ": expected a range [min, max] of 2 numbers");
    } else {
      for (size_t i = 0; i < 2; ++i) value[i] = *number_value((*array)[i]);
      if (!check_range(key, value[0], range) || !check_range(key, value[1], range))
        value = default_value;  // an error: callers never see the value out of range
      else if (value[0] > value[1])
        diagnostics_.error(location(key) + ": reversed range: min " + std::to_string(value[0]) + " > max " +
                           std::to_string(value[1]));
    }
  }
  resolved_.insert_or_assign(key, toml::array{value[0], value[1]});
  return value;
}

std::vector<std::string> TableReader::text_list(std::string_view key) {
  std::vector<std::string> values;
  if (const toml::node* node = lookup(key)) {
    const toml::array* array = node->as_array();
    if (!array) {
      diagnostics_.error(location(key) + ": expected an array of strings");
    } else {
      for (const auto& item : *array) {
        if (item.is_string())
          values.push_back(item.as_string()->get());
        else
          diagnostics_.error(location(key) + ": expected an array of strings");
      }
    }
  }
  toml::array out;
  for (const auto& v : values) out.push_back(v);
  resolved_.insert_or_assign(key, std::move(out));
  return values;
}

TableReader TableReader::child(std::string_view key) {
  const toml::node* node = lookup(key);
  const toml::table* table = nullptr;
  if (node) {
    table = node->as_table();
    if (!table) diagnostics_.error(location(key) + ": expected a table, got " + type_name(*node));
  }
  auto [it, inserted] = resolved_.insert_or_assign(key, toml::table{});
  return TableReader(table, dotted(key), file_, diagnostics_, *it->second.as_table());
}

const toml::table* TableReader::take_table(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return nullptr;
  if (!node->is_table()) {
    diagnostics_.error(location(key) + ": expected a table, got " + type_name(*node));
    return nullptr;
  }
  return node->as_table();
}

void TableReader::accept(std::string_view key) {
  if (const toml::node* node = lookup(key)) resolved_.insert_or_assign(key, *node);
}

void TableReader::finish() {
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    const std::string name(key.str());
    if (std::find(known_keys_.begin(), known_keys_.end(), name) != known_keys_.end()) continue;
    std::string message = where(name, node) + ": " + dotted(name) + ": unknown key";
    if (const std::string near = closest_match(name, known_keys_); !near.empty())
      message += " (did you mean '" + near + "'?)";
    diagnostics_.error(message);
  }
}

toml::table parse_toml_document(const std::string& text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ScenarioError({file + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) +
                         ": malformed TOML: " + std::string(e.description())});
  }
}

}  // namespace recoil
