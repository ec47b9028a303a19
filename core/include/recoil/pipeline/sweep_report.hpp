// `recoil report DIR`: a finished sweep's jobs grouped by their labels without
// the seed, each metric as mean ± sample standard deviation over the seeds
// (summary.csv, report.md), a ‖p‖ / Σ_u grid for two axes and the ‖p‖ figure.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/sweep_results.hpp"

namespace recoil::pipeline {

// The metrics averaged over seeds, in table order, and the counts summed.
extern const std::vector<std::string> kSweepMeanMetrics;  // p_x … pitch_at_shot_deg
extern const std::vector<std::string> kSweepCountMetrics;  // episodes, lost

struct SweepGroup {
  std::vector<std::pair<std::string, std::string>> labels;  // axis key → label, the seed left out
  std::map<std::string, std::vector<double>> metrics;      // per metric, one value per seed (job)
  size_t seeds() const { return metrics.empty() ? 0 : metrics.begin()->second.size(); }
  // Over the seeds: recovery_s over the finite ones; {0, 0} for a metric no job has.
  Spread spread_of(const std::string& metric) const;
  long total(const std::string& metric) const;  // a count summed over seeds
};

struct SweepTable {
  std::vector<std::string> axes;  // the group keys, in axis order
  std::vector<SweepGroup> groups;  // in order of first appearance (job order)
};

// Groups the finished jobs by their labels without "seed".
SweepTable group_sweep_results(const std::vector<FinishedJob>& finished);

// The markdown table (and the grid for two axes) and summary.csv of a table.
std::string sweep_markdown(const SweepTable& table);
void write_summary_csv(std::ostream& out, const SweepTable& table);

struct SweepReport {
  std::string table;     // the markdown printed and written
  std::string coverage;  // "4 of 7 jobs"
  std::string figure;    // the p_norm.png written, or ""
  size_t missing = 0, unreadable = 0;
  bool complete = false;
};

// Reads DIR (jobs.csv, each finished job, sweep.toml) and writes
// report.md, summary.csv, columns.md and p_norm.png into out_dir ("" = DIR).
// `warning`: jobs left out; `note`: a figure that could not be drawn.
// require_complete: a sweep with a job not finished or unreadable throws
// (after `warning` has named them) before anything is written.
SweepReport write_sweep_report(const std::string& sweep_dir, const std::string& out_dir,
                               const std::function<void(const std::string&)>& warning,
                               const std::function<void(const std::string&)>& note, bool require_complete = false);

}  // namespace recoil::pipeline
