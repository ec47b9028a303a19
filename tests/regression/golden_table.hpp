// Golden-file comparison for the regression suite: a CSV result against the
// committed one, column by column with a stated tolerance, and a report of
// what moved (the worst differences first) rather than a bare "mismatch".
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace recoil::regression {

// A CSV file with a header line; cells kept as text (numbers are compared
// as numbers, anything else as text).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // -1 if absent
};
Table parse_csv(const std::string& text, const std::string& what);
std::string to_csv(const Table& table);

// |actual − golden| ≤ abs + rel·|golden| passes; {0, 0} is bit-exact (the
// shortest round-trip text of the same double). `ignore` skips the column
// (wall-clock timings).
struct Tolerance {
  double abs = 0, rel = 0;
  bool ignore = false;
  std::string why;  // printed in the report: why this column has this tolerance
};
struct ToleranceRules {
  Tolerance fallback;                        // every column not named below
  std::map<std::string, Tolerance> columns;  // by column name
  const Tolerance& operator()(const std::string& column) const;
};

struct Difference {
  std::string row_key, column, golden, actual;
  double abs_diff = 0, rel_diff = 0;  // inf for text or a missing row
  Tolerance tolerance;
};

struct Comparison {
  std::vector<Difference> failures;  // beyond tolerance, worst first
  std::vector<std::string> structural;  // columns or rows missing / extra
  size_t cells_compared = 0;
  bool ok() const { return failures.empty() && structural.empty(); }
  // A readable report: what differs, where, by how much (at most `limit` rows).
  std::string report(const std::string& what, size_t limit = 15) const;
};

// Rows are matched by the values of `key_columns` (e.g. policy, or env +
// episode + step), so a reordering is reported as such and not as noise.
Comparison compare_tables(const Table& golden, const Table& actual, const std::vector<std::string>& key_columns,
                          const ToleranceRules& rules);

// FNV-1a, 64 bit: a digest of a whole output file.
uint64_t fnv1a64(const std::string& bytes);

}  // namespace recoil::regression
