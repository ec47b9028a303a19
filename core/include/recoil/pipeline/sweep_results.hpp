// What `recoil report` reads from a sweep folder: the jobs the sweep has
// (DIR/jobs.csv, written by `recoil sweep`), and for each finished one
// (DONE) its labels (job.toml) and its evaluation (eval/metrics.csv). Every
// job of jobs.csv is accounted for: finished, missing (not run, or not
// finished) or unreadable (finished, but its files cannot be read).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace recoil::pipeline {

struct FinishedJob {
  uint32_t index = 0;
  std::string id;
  std::vector<std::pair<std::string, std::string>> labels;  // axis key → label, in axis order
  std::map<std::string, double> metrics;                    // metrics.csv's numeric columns
};

struct SweepResults {
  size_t jobs = 0;                                             // rows of jobs.csv
  std::vector<FinishedJob> finished;                           // in job order
  std::vector<std::string> missing;                            // ids: not run, or not finished
  std::vector<std::pair<std::string, std::string>> unreadable;  // id, why
  bool complete() const { return missing.empty() && unreadable.empty(); }
};

// Throws std::runtime_error if DIR/jobs.csv is absent or malformed.
SweepResults collect_sweep_results(const std::string& sweep_dir);

// A sweep job's metrics.csv: a header and exactly one row of as many cells,
// every column but `policy` a number ("inf" allowed), with at least the
// columns p_x, p_y, p_z, p_norm, effort. Throws std::runtime_error saying
// what is wrong.
std::map<std::string, double> read_job_metrics(const std::string& metrics_csv);

}  // namespace recoil::pipeline
