#include "golden_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace recoil::regression {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

std::string key_of(const Table& t, const std::vector<int>& key_index, size_t row) {
  std::string key;
  for (size_t k = 0; k < key_index.size(); ++k) {
    if (k) key += ' ';
    key += t.columns[key_index[k]] + "=" + t.rows[row][key_index[k]];
  }
  return key.empty() ? "row " + std::to_string(row + 1) : key;
}

std::string number_text(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

}  // namespace

int Table::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

Table parse_csv(const std::string& text, const std::string& what) {
  Table table;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(what + ": empty, expected a CSV header line");
  table.columns = split(line);
  size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    table.rows.push_back(split(line));
    if (table.rows.back().size() != table.columns.size())
      throw std::runtime_error(what + ":" + std::to_string(number) + ": " + std::to_string(table.rows.back().size()) +
                               " cells, the header has " + std::to_string(table.columns.size()));
  }
  return table;
}

std::string to_csv(const Table& table) {
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += '\n';
  };
  line(table.columns);
  for (const auto& row : table.rows) line(row);
  return out;
}

const Tolerance& ToleranceRules::operator()(const std::string& column) const {
  const auto it = columns.find(column);
  return it == columns.end() ? fallback : it->second;
}

Comparison compare_tables(const Table& golden, const Table& actual, const std::vector<std::string>& key_columns,
                          const ToleranceRules& rules) {
  Comparison c;
  for (const auto& name : golden.columns)
    if (actual.column(name) < 0 && !rules(name).ignore) c.structural.push_back("column '" + name + "' is gone");
  for (const auto& name : actual.columns)
    if (golden.column(name) < 0) c.structural.push_back("column '" + name + "' is new");

  std::vector<int> golden_keys, actual_keys;
  for (const auto& k : key_columns) {
    if (golden.column(k) < 0 || actual.column(k) < 0) {
      c.structural.push_back("key column '" + k + "' missing");
      return c;
    }
    golden_keys.push_back(golden.column(k));
    actual_keys.push_back(actual.column(k));
  }
  std::map<std::string, size_t> actual_rows;
  for (size_t r = 0; r < actual.rows.size(); ++r) {
    const std::string key = key_of(actual, actual_keys, r);
    if (!actual_rows.emplace(key, r).second) c.structural.push_back("row " + key + " appears twice");
  }
  std::set<std::string> seen;
  for (size_t g = 0; g < golden.rows.size(); ++g) {
    const std::string key = key_of(golden, golden_keys, g);
    seen.insert(key);
    const auto found = actual_rows.find(key);
    if (found == actual_rows.end()) {
      c.structural.push_back("row " + key + " is gone");
      continue;
    }
    const auto& arow = actual.rows[found->second];
    for (size_t col = 0; col < golden.columns.size(); ++col) {
      const std::string& name = golden.columns[col];
      const Tolerance& tol = rules(name);
      const int acol = actual.column(name);
      if (tol.ignore || acol < 0) continue;
      const std::string& gtext = golden.rows[g][col];
      const std::string& atext = arow[acol];
      ++c.cells_compared;
      double gv = 0, av = 0;
      Difference d{key, name, gtext, atext, 0, 0, tol};
      if (parse_number(gtext, gv) && parse_number(atext, av)) {
        if (std::isnan(gv) && std::isnan(av)) continue;
        if (gv == av) continue;  // also equal infinities
        d.abs_diff = std::fabs(av - gv);
        d.rel_diff = gv != 0 ? d.abs_diff / std::fabs(gv) : std::numeric_limits<double>::infinity();
        if (std::isnan(d.abs_diff)) d.abs_diff = d.rel_diff = std::numeric_limits<double>::infinity();
        if (d.abs_diff <= tol.abs + tol.rel * std::fabs(gv)) continue;
      } else {
        if (gtext == atext) continue;
        d.abs_diff = d.rel_diff = std::numeric_limits<double>::infinity();
      }
      c.failures.push_back(d);
    }
  }
  for (size_t r = 0; r < actual.rows.size(); ++r) {
    const std::string key = key_of(actual, actual_keys, r);
    if (!seen.count(key)) c.structural.push_back("row " + key + " is new");
  }
  // Worst first: by how far beyond its tolerance each difference lies.
  auto excess = [](const Difference& d) {
    const double allowed = d.tolerance.abs + d.tolerance.rel * std::fabs(std::strtod(d.golden.c_str(), nullptr));
    return allowed > 0 ? d.abs_diff / allowed : d.abs_diff * 1e300;
  };
  std::stable_sort(c.failures.begin(), c.failures.end(),
                   [&](const Difference& a, const Difference& b) { return excess(a) > excess(b); });
  return c;
}

std::string Comparison::report(const std::string& what, size_t limit) const {
  std::ostringstream r;
  if (ok()) return what + ": matches the golden file (" + std::to_string(cells_compared) + " values)\n";
  r << what << ": differs from the golden file\n";
  for (const auto& s : structural) r << "  " << s << "\n";
  if (!failures.empty()) {
    std::set<std::string> columns;
    for (const auto& f : failures) columns.insert(f.column);
    r << "  " << failures.size() << " of " << cells_compared << " values beyond tolerance, in " << columns.size()
      << " column(s); the worst " << std::min(limit, failures.size()) << ":\n";
    char line[512];
    std::snprintf(line, sizeof line, "  %-34s %-18s %-22s %-22s %-10s %-10s %s\n", "row", "column", "golden", "now",
                  "|diff|", "rel", "tolerance");
    r << line;
    for (size_t i = 0; i < failures.size() && i < limit; ++i) {
      const Difference& f = failures[i];
      const std::string tol = f.tolerance.abs == 0 && f.tolerance.rel == 0
                                  ? "exact"
                                  : "abs " + number_text(f.tolerance.abs) + " + rel " + number_text(f.tolerance.rel);
      std::snprintf(line, sizeof line, "  %-34s %-18s %-22s %-22s %-10s %-10s %s\n", f.row_key.c_str(),
                    f.column.c_str(), f.golden.c_str(), f.actual.c_str(), number_text(f.abs_diff).c_str(),
                    number_text(f.rel_diff).c_str(), tol.c_str());
      r << line;
    }
  }
  return r.str();
}

uint64_t fnv1a64(const std::string& bytes) {
  uint64_t h = 14695981039346656037ull;  // the FNV offset basis
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace recoil::regression
