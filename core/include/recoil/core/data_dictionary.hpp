// What every column of recoil's CSV files means, with its unit: written as
// columns.md beside the files (write_data_dictionary) so that an output
// folder explains itself.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace recoil {

struct ColumnDefinition {
  std::string column, unit, meaning;
};

// The columns of a CSV file recoil writes, by its file name: "timeseries.csv",
// "metrics.csv", "episodes.csv", "train_log.csv", "summary.csv". Throws
// std::invalid_argument for another name.
const std::vector<ColumnDefinition>& csv_columns(const std::string& file_name);

// DIR/columns.md: a table per file, in the order given; timeseries.csv with
// rotor_1..rotor_N, N = `rotor_count` (csv_columns lists a quadrotor's four).
void write_data_dictionary(const std::string& out_dir, const std::vector<std::string>& file_names,
                           uint32_t rotor_count = 4);

}  // namespace recoil
