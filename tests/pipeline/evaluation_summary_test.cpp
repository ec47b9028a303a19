// The aggregation of an evaluation against a hand computation: three
// episodes with known metrics → mean and sample standard deviation (n − 1),
// recovery over the settled episodes only, lost and not-settled counts, and
// the cells of metrics.csv and of the report's table.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "recoil/pipeline/evaluation_summary.hpp"

namespace {

namespace pipeline = recoil::pipeline;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<recoil::EpisodeMetrics> three_episodes() {
  std::vector<recoil::EpisodeMetrics> e(3);
  const double p_x[] = {0.1, 0.2, 0.6}, effort[] = {100, 150, 200}, recovery[] = {1.0, kInf, 2.0};
  for (int i = 0; i < 3; ++i) {
    e[i].p_x = p_x[i];
    e[i].p_y = 0.5;
    e[i].p_z = 0;
    e[i].p_norm = std::hypot(p_x[i], 0.5);
    e[i].effort = effort[i];
    e[i].peak_m = 1.0 + i;
    e[i].recovery_s = recovery[i];
    e[i].pitch_at_shot_deg = -3.0 * i;
  }
  e[1].crashed = true;
  return e;
}

TEST(EvaluationSummary, MeanAndSampleStdOfThreeEpisodesMatchAHandComputation) {
  const pipeline::PolicySummary s = pipeline::summarize("A", three_episodes());
  EXPECT_EQ(s.episodes, 3u);
  // p_x: mean 0.9 / 3 = 0.3; deviations −0.2, −0.1, 0.3 → Σ² = 0.14, / (3 − 1) → std = √0.07.
  EXPECT_NEAR(s.p_x.mean, 0.3, 1e-15);
  EXPECT_NEAR(s.p_x.std, std::sqrt(0.07), 1e-15);
  EXPECT_DOUBLE_EQ(s.p_y.mean, 0.5);
  EXPECT_DOUBLE_EQ(s.p_y.std, 0.0);
  // effort 100, 150, 200: mean 150, std √((2500 + 0 + 2500) / 2) = 50.
  EXPECT_DOUBLE_EQ(s.effort.mean, 150);
  EXPECT_DOUBLE_EQ(s.effort.std, 50);
  // peak 1, 2, 3: mean 2, std 1. pitch 0, −3, −6: mean −3, std 3.
  EXPECT_DOUBLE_EQ(s.peak_m.mean, 2);
  EXPECT_DOUBLE_EQ(s.peak_m.std, 1);
  EXPECT_DOUBLE_EQ(s.pitch_at_shot_deg.mean, -3);
  EXPECT_DOUBLE_EQ(s.pitch_at_shot_deg.std, 3);
  // Recovery over the two that settled (1 s and 2 s): mean 1.5, std √0.5.
  EXPECT_DOUBLE_EQ(s.recovery_s.mean, 1.5);
  EXPECT_NEAR(s.recovery_s.std, std::sqrt(0.5), 1e-15);
  EXPECT_EQ(s.not_settled, 1);
  EXPECT_EQ(s.lost, 1);
}

TEST(EvaluationSummary, NoSettledEpisodeGivesAnInfiniteRecoveryAndOneEpisodeAZeroStd) {
  std::vector<recoil::EpisodeMetrics> e = three_episodes();
  for (auto& m : e) m.recovery_s = kInf;
  const pipeline::PolicySummary s = pipeline::summarize("A", e);
  EXPECT_TRUE(std::isinf(s.recovery_s.mean));
  EXPECT_EQ(s.not_settled, 3);
  const pipeline::PolicySummary one = pipeline::summarize("B", {e[0]});
  EXPECT_DOUBLE_EQ(one.p_x.mean, 0.1);
  EXPECT_DOUBLE_EQ(one.p_x.std, 0.0);
}

TEST(EvaluationSummary, MetricsCsvAndTheTableShowTheHandComputedCells) {
  const pipeline::PolicySummary s = pipeline::summarize("A", three_episodes());
  std::ostringstream csv;
  pipeline::write_metrics_csv(csv, {s});
  const std::string text = csv.str();
  const std::string header = text.substr(0, text.find('\n'));
  EXPECT_EQ(header.rfind("policy,episodes,p_x,p_x_std,", 0), 0u);
  EXPECT_NE(header.find(",lost,not_settled"), std::string::npos);
  const std::string row = text.substr(text.find('\n') + 1);
  std::vector<std::string> cells;
  for (std::stringstream in(row); std::getline(in, cells.emplace_back(), ',');) {
  }
  ASSERT_GE(cells.size(), 20u) << row;
  EXPECT_EQ(cells[0], "A");
  EXPECT_EQ(cells[1], "3");
  EXPECT_NEAR(std::stod(cells[2]), 0.3, 1e-15);  // 17 digits: the value reads back as written
  EXPECT_NEAR(std::stod(cells[3]), std::sqrt(0.07), 1e-15);
  EXPECT_NE(row.find(",1,1,nan,nan,"), std::string::npos) << row;  // lost, not settled, then the aim (no shot: NaN)
  const std::string table = pipeline::summary_table({s}, 10.0);
  EXPECT_NE(table.find("| A | 0.300 ± 0.265 | 0.500 ± 0.000 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 150 ± 50 | 2.00 ± 1.00 | 1.50 ± 0.71 (1 not settled) | -3.0 ± 3.0 | — | — | 1 of 3 |"),
            std::string::npos)
      << table;
}

TEST(EvaluationSummary, ThePaperTableSectionOnlyForThePapersPolicyNames) {
  EXPECT_EQ(pipeline::paper_table2_section({pipeline::summarize("A", three_episodes())}), "");
  const std::string section = pipeline::paper_table2_section({pipeline::summarize("IT-Policy", three_episodes())});
  EXPECT_NE(section.find("| IT-Policy (paper) | 0.106 | 0.173 | 0.101 | 0.227 | 148 |"), std::string::npos) << section;
  EXPECT_NE(section.find("| IT-Policy (recoil) | 0.300 | 0.500 | 0.000 |"), std::string::npos) << section;
}

TEST(EvaluationSummary, EpisodesWithoutAShotLeavePeakRecoveryAndPitchOutAndAreNotUnsettled) {
  std::vector<recoil::EpisodeMetrics> e = three_episodes();
  e[0].peak_m = e[0].recovery_s = e[0].pitch_at_shot_deg = NAN;  // a false alarm
  const pipeline::PolicySummary s = pipeline::summarize("A", e);
  EXPECT_DOUBLE_EQ(s.peak_m.mean, 2.5);              // (2 + 3) / 2
  EXPECT_DOUBLE_EQ(s.pitch_at_shot_deg.mean, -4.5);  // (−3 − 6) / 2
  EXPECT_DOUBLE_EQ(s.recovery_s.mean, 2.0);          // episode 1 never settled, episode 0 had nothing to settle from
  EXPECT_EQ(s.not_settled, 1);
  for (auto& m : e) m.peak_m = m.recovery_s = m.pitch_at_shot_deg = NAN;  // no shot anywhere
  const pipeline::PolicySummary none = pipeline::summarize("B", e);
  EXPECT_TRUE(std::isnan(none.peak_m.mean));
  EXPECT_TRUE(std::isnan(none.recovery_s.mean));
  EXPECT_TRUE(std::isnan(none.pitch_at_shot_deg.mean));
  EXPECT_EQ(none.not_settled, 0);
  EXPECT_NE(pipeline::summary_table({none}, 10.0).find("| — | — | — | — | — |"), std::string::npos)
      << pipeline::summary_table({none}, 10.0);
}

}  // namespace
