// Every file recoil reads goes through here: it must be a regular file (not a
// folder, a device such as /dev/zero, a pipe or a socket) of at most a limit
// for its kind, so that a wrong path is one clear error naming the file rather
// than a read that never ends, a run of the defaults or a raw stream error.
// The limits (docs/scenarios.md, "Files recoil reads") are far beyond any real
// file of the kind.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace recoil {

// Scenarios, sweeps, robustness suites, policy .toml files and the small TOML
// records of a run folder (scenario.toml, job.toml, sweep.toml): a few kB each.
inline constexpr uint64_t kMaxScenarioFileBytes = uint64_t{1} << 20;  // 1 MiB
// A tabulated force curve (time_s,force_n rows): ~600 000 rows.
inline constexpr uint64_t kMaxCurveFileBytes = uint64_t{16} << 20;  // 16 MiB
// A policy file (.pt): the shipped ones are 27 kB.
inline constexpr uint64_t kMaxPolicyFileBytes = uint64_t{256} << 20;  // 256 MiB
// A training checkpoint (.pt): the network, Adam's moments and the environments' snapshot.
inline constexpr uint64_t kMaxCheckpointBytes = uint64_t{1} << 30;  // 1 GiB
// Tables of a run folder read whole or by line: train_log.csv, jobs.csv, metrics.csv, episodes.csv.
inline constexpr uint64_t kMaxRunTableBytes = uint64_t{256} << 20;  // 256 MiB
// A run's timeseries.csv, read by line (`recoil replay`).
inline constexpr uint64_t kMaxTimeseriesBytes = uint64_t{64} << 30;  // 64 GiB

// Throws std::runtime_error "PATH: why" unless `path` is a regular file of at
// most max_bytes (`what` names the kind of file in messages: "scenario file").
void check_input_file(const std::string& path, const std::string& what, uint64_t max_bytes);

// The file's bytes, after check_input_file; the read stops past max_bytes too
// (a file that grows while read). An empty (or all-blank) file is an error
// unless allow_empty.
std::string read_input_file(const std::string& path, const std::string& what, uint64_t max_bytes = kMaxScenarioFileBytes,
                            bool allow_empty = false);

// The file opened for reading line by line, after check_input_file.
std::ifstream open_input_file(const std::string& path, const std::string& what, uint64_t max_bytes);

// The cells of one line of the CSV tables recoil writes (no quoting): split
// at each comma, an empty last cell kept ("a,,b," has four cells).
std::vector<std::string> csv_cells(const std::string& line);

}  // namespace recoil
