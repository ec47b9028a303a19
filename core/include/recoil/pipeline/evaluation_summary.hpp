// The aggregation of an evaluation: per policy, the mean ± sample standard
// deviation over its episodes of each metric (core/src/pipeline/evaluation.cpp computes
// them per episode), and the tables written from it: metrics.csv,
// episodes.csv, the markdown table and the comparison with the paper's Table II.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "recoil/pipeline/evaluation.hpp"

namespace recoil::pipeline {

struct PolicySummary {
  std::string name;
  size_t episodes = 0;
  Spread p_x, p_y, p_z, p_norm, effort, peak_m;
  Spread recovery_s;  // over the episodes that settled; {inf, 0} if none did
  Spread pitch_at_shot_deg;
  // Aim at the shot, over the episodes with a shot ({NaN, NaN} if none).
  Spread aim_error_deg, aim_elevation_deg, aim_azimuth_deg, miss_m;
  int aim_episodes = 0;  // episodes with a shot that landed
  int lost = 0;         // episodes that left the reward.max_error_m sphere
  int not_settled = 0;  // episodes whose recovery_s is inf
};

PolicySummary summarize(const std::string& name, const std::vector<EpisodeMetrics>& episodes);
inline PolicySummary summarize(const PolicyEvaluation& run) { return summarize(run.name, run.episodes); }

// metrics.csv: a header, then one row per policy, every double to 17 digits.
void write_metrics_csv(std::ostream& out, const std::vector<PolicySummary>& summaries);
// episodes.csv: one row per policy and episode.
void write_episodes_csv(std::ostream& out, const std::vector<PolicyEvaluation>& runs);
// The markdown table of report.md and of the terminal.
// `aim_target_distance_m` names the miss column.
std::string summary_table(const std::vector<PolicySummary>& summaries, double aim_target_distance_m);
// What each column of summary_table is (printed under it).
extern const char* const kSummaryTableLegend;
// "## Beside the paper's Table II" for the policies named as in the paper
// (Nominal, I-Policy, IT-Policy); "" if there are none.
std::string paper_table2_section(const std::vector<PolicySummary>& summaries);

// "0.123", "inf"; the precision of the report's cells.
std::string format_number(double value, int precision = 3);

}  // namespace recoil::pipeline
